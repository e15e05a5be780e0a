//! How far a sample solid may reach from its samples, and which samples belong together
//! (DESIGN.md §4, "Reach, empty pieces, the prism" and "One plane per cluster").
//!
//! - [`distinct`]: the samples without exact duplicates (a repeated analysis adds nothing to
//!   an envelope, so duplicates never change, let alone shrink, a solid).
//! - [`default_reach`]: R from the data, a few times the median nearest-neighbour distance.
//! - [`clusters`]: single linkage in 3-D at a given distance.
//! - [`Grid3`]: a uniform hash grid for fixed-radius queries in 3-D.

use std::collections::HashMap;

use glam::DVec3;

/// The default reach is this many median nearest-neighbour distances … In a dense region
/// of n samples the largest gap (the largest empty circle of a random scatter) is about
/// 2√(ln n / π) ≈ 2.6 median distances for a few hundred samples, so at 3.5 the solid does
/// not fall apart into holes where the analyses are dense, while an isolated analysis (many
/// median distances from the rest) gets its own blob.
pub const REACH_PER_NEIGHBOUR: f64 = 3.5;
/// … clamped to these bounds, prism units. Below the lower one a solid is thinner than the
/// analytical scatter of a microprobe analysis in the prism (about 0.01); above the upper one
/// the envelope would bridge trends that a mineralogist tells apart.
pub const MIN_DEFAULT_REACH: f64 = 0.02;
pub const MAX_DEFAULT_REACH: f64 = 0.05;

/// The default reach's median nearest-neighbour distance is taken over at most this many
/// samples (an even stride through them, each against all): its error is a few per cent.
const MEDIAN_SAMPLES: usize = 5000;

/// Points bucketed in cubes of side `cell`, for "every point within r ≤ cell" queries.
#[derive(Debug, Clone)]
pub struct Grid3 {
    cell: f64,
    buckets: HashMap<(i64, i64, i64), Vec<u32>, foldhash::fast::FixedState>,
}

impl Grid3 {
    /// The grid of `points` (finite) with cubes of side `cell` (> 0).
    pub fn new(points: &[DVec3], cell: f64) -> Grid3 {
        let mut g = Grid3 {
            cell,
            buckets: HashMap::default(),
        };
        for (k, p) in points.iter().enumerate() {
            g.buckets.entry(g.key(*p)).or_default().push(k as u32);
        }
        g
    }

    fn key(&self, p: DVec3) -> (i64, i64, i64) {
        let q = (p / self.cell).floor();
        (q.x as i64, q.y as i64, q.z as i64)
    }

    /// Calls `f(k)` for every point index k in the 27 cubes around `p`: a superset of the
    /// points within `cell` of `p`.
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(usize)) {
        let (i, j, l) = self.key(p);
        for dl in -1..=1 {
            for dj in -1..=1 {
                for di in -1..=1 {
                    if let Some(b) = self.buckets.get(&(i + di, j + dj, l + dl)) {
                        b.iter().for_each(|&k| f(k as usize));
                    }
                }
            }
        }
    }
}

/// The distinct points of `points` (bit-identical coordinates merged), in order of first
/// appearance, and for each input point the index of its distinct point.
pub fn distinct(points: &[DVec3]) -> (Vec<DVec3>, Vec<usize>) {
    let mut index: HashMap<[u64; 3], usize, foldhash::fast::FixedState> = HashMap::default();
    let mut out = Vec::new();
    let map = points
        .iter()
        .map(|p| {
            // −0.0 and 0.0 are the same composition.
            let key = (*p + DVec3::ZERO).to_array().map(f64::to_bits);
            *index.entry(key).or_insert_with(|| {
                out.push(*p);
                out.len() - 1
            })
        })
        .collect();
    (out, map)
}

/// The default reach R for distinct points `points` (prism units): [`REACH_PER_NEIGHBOUR`]
/// times the median distance from a point to its nearest other point, clamped to
/// [[`MIN_DEFAULT_REACH`], [`MAX_DEFAULT_REACH`]]; the lower bound for a single point.
///
/// The median follows the data's density where most samples are, and ignores the isolated
/// analyses (which get a blob of this reach each) and the densest clumps. Only distances up
/// to the upper bound over the factor matter to the clamped result, so the search is a
/// fixed-radius one, over at most [`MEDIAN_SAMPLES`] of the points.
pub fn default_reach(points: &[DVec3]) -> f64 {
    if points.len() < 2 {
        return MIN_DEFAULT_REACH;
    }
    let cap = MAX_DEFAULT_REACH / REACH_PER_NEIGHBOUR;
    let grid = Grid3::new(points, cap);
    // The median of an even stride of at most MEDIAN_SAMPLES points (against all of them).
    let stride = points.len().div_ceil(MEDIAN_SAMPLES).max(1);
    let mut nearest: Vec<f64> = points
        .iter()
        .enumerate()
        .step_by(stride)
        .map(|(k, p)| {
            let mut best = cap;
            grid.for_each_near(*p, |j| {
                if j != k {
                    best = best.min(p.distance(points[j]));
                }
            });
            best
        })
        .collect();
    let mid = nearest.len() / 2;
    let (_, median, _) = nearest.select_nth_unstable_by(mid, f64::total_cmp);
    (REACH_PER_NEIGHBOUR * *median).clamp(MIN_DEFAULT_REACH, MAX_DEFAULT_REACH)
}

/// Single-linkage clusters of `points` at distance `link` (> 0): two points are in one
/// cluster when a chain of points each within `link` of the next joins them. Clusters are
/// lists of point indices, each in ascending order, ordered by their first point.
///
/// Points are bucketed in cubes whose diagonal is `link`, so the points of one cube are
/// joined without a test; two cubes up to two apart are compared point by point only while
/// they are not joined yet, and only until a pair within `link` is found — dense data (10⁵
/// samples) costs about a pass over the cubes.
pub fn clusters(points: &[DVec3], link: f64) -> Vec<Vec<usize>> {
    let cell = link / 3f64.sqrt();
    let key = |p: DVec3| {
        let q = (p / cell).floor();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut cubes: HashMap<(i64, i64, i64), Vec<u32>, foldhash::fast::FixedState> =
        HashMap::default();
    for (k, p) in points.iter().enumerate() {
        cubes.entry(key(*p)).or_default().push(k as u32);
    }
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    fn union(parent: &mut [usize], a: usize, b: usize) {
        let (a, b) = (find(parent, a), find(parent, b));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    }
    for members in cubes.values() {
        for &k in &members[1..] {
            union(&mut parent, members[0] as usize, k as usize);
        }
    }
    let mut keys: Vec<(i64, i64, i64)> = cubes.keys().copied().collect();
    keys.sort_unstable();
    for &(i, j, l) in &keys {
        let own = &cubes[&(i, j, l)];
        for (di, dj, dl) in (-2..=2i64)
            .flat_map(|a| (-2..=2i64).flat_map(move |b| (-2..=2i64).map(move |c| (a, b, c))))
            .filter(|&o| o > (0, 0, 0))
        {
            let Some(other) = cubes.get(&(i + di, j + dj, l + dl)) else {
                continue;
            };
            if find(&mut parent, own[0] as usize) == find(&mut parent, other[0] as usize) {
                continue;
            }
            let near = own.iter().any(|&a| {
                other
                    .iter()
                    .any(|&b| points[a as usize].distance(points[b as usize]) <= link)
            });
            if near {
                union(&mut parent, own[0] as usize, other[0] as usize);
            }
        }
    }
    let mut first: HashMap<usize, usize> = HashMap::new();
    let mut out: Vec<Vec<usize>> = Vec::new();
    for k in 0..points.len() {
        let root = find(&mut parent, k);
        let c = *first.entry(root).or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[c].push(k);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_merge_and_map_back() {
        let a = DVec3::new(0.1, 0.2, 0.3);
        let b = DVec3::new(0.1, 0.2, 0.30000000000000004);
        let (d, map) = distinct(&[a, b, a, DVec3::new(0.0, -0.0, 0.0), DVec3::ZERO]);
        assert_eq!(d.len(), 3);
        assert_eq!(map, vec![0, 1, 0, 2, 2]);
    }

    #[test]
    fn reach_follows_the_density_within_its_bounds() {
        // A line of points 0.01 apart: R = 0.035.
        let line: Vec<DVec3> = (0..50)
            .map(|i| DVec3::new(0.2 + 0.01 * i as f64, 0.3, 0.5))
            .collect();
        assert!((default_reach(&line) - 0.035).abs() < 1e-12);
        // Dense or sparse sets stop at the bounds; one point takes the lower one.
        let dense: Vec<DVec3> = line.iter().map(|p| *p * 0.1).collect();
        assert_eq!(default_reach(&dense), MIN_DEFAULT_REACH);
        let sparse: Vec<DVec3> = line.iter().map(|p| *p * 3.0).collect();
        assert_eq!(default_reach(&sparse), MAX_DEFAULT_REACH);
        assert_eq!(default_reach(&line[..1]), MIN_DEFAULT_REACH);
    }

    #[test]
    fn single_linkage_chains_and_splits() {
        let mut pts: Vec<DVec3> = (0..10)
            .map(|i| DVec3::new(0.03 * i as f64, 0.0, 0.0))
            .collect();
        pts.push(DVec3::new(0.5, 0.5, 0.5));
        pts.push(DVec3::new(0.27 + 0.049, 0.0, 0.0));
        let c = clusters(&pts, 0.05);
        assert_eq!(c, vec![(0..10).chain([11]).collect::<Vec<_>>(), vec![10]]);
    }
}
