//! Where the vertices of a DMS triangulation go for scattered data (DESIGN.md §4): the data
//! thinned to what it supports (Poisson-disk), plus rings of ghost vertices around its convex
//! hull so that the partition of unity holds over the whole data region.

use std::collections::HashMap;

use glam::DVec2;

use super::simplex::orient;

/// Points bucketed in square cells for "anything within r?" queries (r ≤ cell).
#[derive(Debug, Clone)]
pub struct PointGrid {
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<DVec2>>,
}

impl PointGrid {
    /// An empty grid with cells of `cell` (> 0) units.
    pub fn new(cell: f64) -> Self {
        PointGrid {
            cell,
            buckets: HashMap::new(),
        }
    }

    fn key(&self, p: DVec2) -> (i64, i64) {
        let q = (p / self.cell).floor();
        (q.x as i64, q.y as i64)
    }

    pub fn insert(&mut self, p: DVec2) {
        let k = self.key(p);
        self.buckets.entry(k).or_default().push(p);
    }

    /// Distance from `p` to the nearest point within `radius` (≤ cell), if any.
    pub fn nearest_within(&self, p: DVec2, radius: f64) -> Option<f64> {
        let (i, j) = self.key(p);
        let mut best: Option<f64> = None;
        for dj in -1..=1 {
            for di in -1..=1 {
                for q in self.buckets.get(&(i + di, j + dj)).into_iter().flatten() {
                    let d = q.distance(p);
                    if d <= radius && best.is_none_or(|b| d < b) {
                        best = Some(d);
                    }
                }
            }
        }
        best
    }
}

/// Poisson-disk thinning in input order: a point becomes a knot unless a knot already lies
/// within `spacing`. Returns the knots.
///
/// # Guarantees
/// Knots are input points, pairwise farther apart than `spacing`, and every input point is
/// within `spacing` of a knot.
pub fn thin(points: &[DVec2], spacing: f64) -> Vec<DVec2> {
    let mut grid = PointGrid::new(spacing);
    let mut knots = Vec::new();
    for &p in points {
        if grid.nearest_within(p, spacing).is_none() {
            grid.insert(p);
            knots.push(p);
        }
    }
    knots
}

/// [`thin`] at `min_spacing`, widened by 15 % steps until at most `cap` knots remain.
/// Returns the knots and the spacing used.
pub fn thin_to_cap(points: &[DVec2], min_spacing: f64, cap: usize) -> (Vec<DVec2>, f64) {
    let mut spacing = min_spacing;
    loop {
        let knots = thin(points, spacing);
        if knots.len() <= cap.max(1) {
            return (knots, spacing);
        }
        spacing *= 1.15;
    }
}

/// Convex hull, counter-clockwise, without collinear points (monotone chain on exact
/// predicates). One point for coincident input, two for collinear input.
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut p: Vec<DVec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// How much further out (relative to the offset) every other ghost vertex sits.
pub const ZIGZAG: f64 = 0.1;

/// Ghost vertices on the boundary of the hull of `points` grown by `offset`: its edges moved
/// out by `offset` joined by circular arcs, sampled about every `step` units (at least 8
/// points), starting `phase` (0..1) of a step along; every other one is moved out by a further
/// [`ZIGZAG`]·offset. A single point gives a circle, two or collinear points a stadium.
pub fn ghost_ring(points: &[DVec2], offset: f64, step: f64, phase: f64) -> Vec<DVec2> {
    let hull = convex_hull(points);
    if hull.is_empty() {
        return vec![];
    }
    // Pieces of the grown boundary: (arc centre, start angle, sweep) or a segment.
    enum Piece {
        Arc(DVec2, f64, f64),
        Segment(DVec2, DVec2),
    }
    let m = hull.len();
    let normal = |k: usize| {
        let e = hull[(k + 1) % m] - hull[k];
        DVec2::new(e.y, -e.x).normalize()
    };
    let mut pieces = Vec::new();
    if m == 1 {
        pieces.push(Piece::Arc(hull[0], 0.0, std::f64::consts::TAU));
    } else {
        for k in 0..m {
            let (n_prev, n) = (normal((k + m - 1) % m), normal(k));
            let start = n_prev.y.atan2(n_prev.x);
            let sweep = n_prev
                .perp_dot(n)
                .atan2(n_prev.dot(n))
                .rem_euclid(std::f64::consts::TAU);
            let sweep = if m == 2 { std::f64::consts::PI } else { sweep };
            pieces.push(Piece::Arc(hull[k], start, sweep));
            pieces.push(Piece::Segment(
                hull[k] + offset * n,
                hull[(k + 1) % m] + offset * n,
            ));
        }
    }
    let length = |p: &Piece| match p {
        Piece::Arc(_, _, sweep) => offset * sweep,
        Piece::Segment(a, b) => a.distance(*b),
    };
    let total: f64 = pieces.iter().map(length).sum();
    let count = ((total / step).ceil() as usize).max(8);
    let spacing = total / count as f64;
    let mut out = Vec::with_capacity(count);
    let mut along = phase.rem_euclid(1.0) * spacing;
    let mut passed = 0.0;
    for p in &pieces {
        let len = length(p);
        while along < passed + len && out.len() < count {
            let f = (along - passed) / len;
            // Every other point sits ZIGZAG further out, so that no three consecutive
            // ghosts are (nearly) collinear: a straight run would give the triangulation
            // slivers with no room for knot clouds.
            let out_by = if out.len() % 2 == 1 {
                ZIGZAG * offset
            } else {
                0.0
            };
            out.push(match p {
                Piece::Arc(c, start, sweep) => {
                    let a = start + f * sweep;
                    *c + (offset + out_by) * DVec2::new(a.cos(), a.sin())
                }
                Piece::Segment(a, b) => {
                    let n = (*b - *a).perp().normalize();
                    a.lerp(*b, f) - n * out_by
                }
            });
            along += spacing;
        }
        passed += len;
    }
    out
}

/// Ghost vertices filling the gaps between `points` (the knots) inside the convex hull of `boundary` (a ghost
/// ring): a hexagonal lattice at `spacing`, each point jittered by up to a tenth of it (a
/// fixed hash, so no three are collinear by construction), kept where no point or earlier
/// fill point lies within `spacing`. Without them the triangles between sparse knots are
/// long, and a spline on them cannot fall from the samples' width to empty within a
/// spacing, so the solid fills the gaps (DESIGN.md §4).
pub fn fill_gaps(points: &[DVec2], boundary: &[DVec2], spacing: f64) -> Vec<DVec2> {
    let hull = convex_hull(boundary);
    if hull.len() < 3 || spacing.is_nan() || spacing <= 0.0 {
        return vec![];
    }
    let (min, max) = bounds(&hull);
    let inside =
        |p: DVec2| (0..hull.len()).all(|k| orient(hull[k], hull[(k + 1) % hull.len()], p) > 0.0);
    let mut grid = PointGrid::new(spacing);
    points.iter().for_each(|k| grid.insert(*k));
    let mut out = Vec::new();
    for p in jittered_lattice(min, max, spacing) {
        if inside(p) && grid.nearest_within(p, spacing).is_none() {
            grid.insert(p);
            out.push(p);
        }
    }
    out
}

/// Vertices filling the band within `within` of `near` (the samples) where `taken` (the
/// knots) leaves room: the jittered hexagonal lattice of [`fill_gaps`] at `spacing`, kept
/// where a point of `near` lies within `within` and no point of `taken` or earlier fill
/// point within `spacing`. These are the triangulation's vertices between the samples and
/// just beyond the reach ("rim knots"), so that the spline can turn from a sample's width to
/// empty within a spacing wherever the envelope ends (DESIGN.md §4).
pub fn fill_near(near: &[DVec2], taken: &[DVec2], spacing: f64, within: f64) -> Vec<DVec2> {
    if near.is_empty() || !(spacing > 0.0 && within > 0.0) {
        return vec![];
    }
    let (min, max) = bounds(near);
    let mut samples = PointGrid::new(within);
    near.iter().for_each(|p| samples.insert(*p));
    let mut grid = PointGrid::new(spacing);
    taken.iter().for_each(|k| grid.insert(*k));
    let mut out = Vec::new();
    let grow = DVec2::splat(within);
    for p in jittered_lattice(min - grow, max + grow, spacing) {
        if samples.nearest_within(p, within).is_some() && grid.nearest_within(p, spacing).is_none()
        {
            grid.insert(p);
            out.push(p);
        }
    }
    out
}

fn bounds(points: &[DVec2]) -> (DVec2, DVec2) {
    points.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), v| (a.min(*v), b.max(*v)),
    )
}

/// A hexagonal lattice at `spacing` over [min, max], rows from the bottom, each point jittered
/// by up to a tenth of the spacing with a hash of its lattice position.
fn jittered_lattice(min: DVec2, max: DVec2, spacing: f64) -> impl Iterator<Item = DVec2> {
    let row = spacing * 0.75f64.sqrt();
    let (nx, ny) = (
        ((max.x - min.x) / spacing).ceil() as i64,
        ((max.y - min.y) / row).ceil() as i64,
    );
    (0..=ny).flat_map(move |j| {
        (0..=nx).map(move |i| {
            let shift = if j % 2 == 1 { 0.5 } else { 0.0 };
            let jitter = DVec2::new(unit_hash(i, j, 1), unit_hash(i, j, 2)) * (0.1 * spacing);
            min + DVec2::new((i as f64 + shift) * spacing, j as f64 * row) + jitter
        })
    })
}

/// A deterministic number in [−1, 1) from a lattice point and a stream (SplitMix64 mixing).
fn unit_hash(i: i64, j: i64, stream: u64) -> f64 {
    let mut z = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)
        ^ stream.wrapping_mul(0x94D0_49BB_1331_11EB);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_spacing_and_covers() {
        let pts: Vec<DVec2> = (0..400)
            .map(|i| DVec2::new((i % 20) as f64 * 0.01, (i / 20) as f64 * 0.01))
            .collect();
        let k = thin(&pts, 0.035);
        for (i, a) in k.iter().enumerate() {
            for b in &k[i + 1..] {
                assert!(a.distance(*b) > 0.035);
            }
        }
        for p in &pts {
            assert!(k.iter().any(|q| q.distance(*p) <= 0.035));
        }
        let (capped, s) = thin_to_cap(&pts, 0.01, 30);
        assert!(capped.len() <= 30 && s > 0.01);
    }

    #[test]
    fn hulls_of_degenerate_sets() {
        let a = DVec2::new(1.0, 2.0);
        assert_eq!(convex_hull(&[a, a]), vec![a]);
        let line: Vec<DVec2> = (0..5)
            .map(|i| DVec2::new(i as f64, 2.0 * i as f64))
            .collect();
        assert_eq!(convex_hull(&line).len(), 2);
        let sq = [
            DVec2::ZERO,
            DVec2::X,
            DVec2::ONE,
            DVec2::Y,
            DVec2::splat(0.5),
        ];
        assert_eq!(convex_hull(&sq).len(), 4);
    }

    #[test]
    fn gap_fill_keeps_its_spacing_inside_the_ring() {
        // Two clusters with an empty band between them.
        let pts: Vec<DVec2> = (0..40)
            .map(|k| {
                let x = (k % 5) as f64 * 0.05 + if k < 20 { 0.0 } else { 0.6 };
                DVec2::new(x, (k / 5 % 4) as f64 * 0.05)
            })
            .collect();
        let ring = ghost_ring(&pts, 0.1, 0.1, 0.0);
        let fill = fill_gaps(&pts, &ring, 0.05);
        let hull = convex_hull(&ring);
        // The band between x = 0.2 and 0.6 gets vertices.
        assert!(fill.iter().filter(|p| p.x > 0.25 && p.x < 0.55).count() >= 10);
        for (k, p) in fill.iter().enumerate() {
            assert!((0..hull.len()).all(|i| orient(hull[i], hull[(i + 1) % hull.len()], *p) > 0.0));
            assert!(pts.iter().chain(&fill[..k]).all(|q| q.distance(*p) > 0.05));
        }
        assert_eq!(fill, fill_gaps(&pts, &ring, 0.05), "deterministic");
    }

    #[test]
    fn rings_keep_their_offset() {
        for pts in [
            vec![DVec2::ZERO],
            vec![DVec2::ZERO, DVec2::new(1.0, 0.0)],
            vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y],
        ] {
            let hull = convex_hull(&pts);
            let ring = ghost_ring(&pts, 0.3, 0.1, 0.5);
            assert!(ring.len() >= 8);
            for (k, g) in ring.into_iter().enumerate() {
                // Distance to the hull (a point, a segment or a square) is the offset.
                let d = distance_to_hull(&hull, g);
                let want = 0.3 * if k % 2 == 1 { 1.0 + ZIGZAG } else { 1.0 };
                assert!((d - want).abs() < 1e-12, "{d}");
            }
        }
    }

    fn distance_to_hull(hull: &[DVec2], p: DVec2) -> f64 {
        if hull.len() == 1 {
            return hull[0].distance(p);
        }
        (0..hull.len())
            .map(|k| {
                let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                a.lerp(b, t).distance(p)
            })
            .fold(f64::INFINITY, f64::min)
    }
}
