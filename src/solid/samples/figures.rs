//! Figures of a sample solid for `describe` (DESIGN.md §4): its pieces and the samples in
//! each, its volume, the share of the volume farther than the reach from every sample, and
//! the same inside a convex region (the prism) — by quadrature over fibres.
//!
//! Over each cluster's domain plane the solid is a union of fibres: at domain point u, the
//! segment {u} × [c − √W̃, c + √W̃] along the plane's normal. A fibre's part within R of a
//! sample is exact (each sample's ball cuts the fibre's line in an interval), and so is its
//! part inside a convex region (half-spaces cut the line in an interval); only the sum over u
//! is a quadrature (the midpoint rule on a square lattice over the active support cells). Its
//! error is estimated by comparing two lattices, at steps R/[`STEPS_PER_REACH`] and half
//! that: the figure given is the finer one, the error the difference. The fibre length
//! 2√W̃ has a square-root edge at the rim, where the rule converges as O(step^1.5), so the
//! difference overstates the finer figure's error by about 1.8× once both resolve the rim.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::cluster::ClusterSolid;
use super::pieces::DomainSamples;
use super::SampleSolid;
use crate::solid::clip::ConvexPolyhedron;

/// The coarser quadrature lattice has this many steps per reach.
pub const STEPS_PER_REACH: f64 = 12.0;

/// A figure and an estimate of its error (the same unit).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    pub value: f64,
    pub error: f64,
}

/// What `describe` reports of a sample solid (volumes in cubic prism units).
#[derive(Debug, Clone, PartialEq)]
pub struct SolidFigures {
    /// Reach R, prism units.
    pub reach: f64,
    /// Pieces kept, the samples inside each (duplicates counted; clusters in order, pieces
    /// in lattice order), and pieces dropped for holding no sample within R.
    pub components: usize,
    pub samples_per_component: Vec<usize>,
    pub dropped_pieces: usize,
    /// Share of the set's samples inside the solid.
    pub inside: f64,
    pub volume: Estimate,
    /// Share of the volume farther than R from every sample.
    pub far_share: Estimate,
    /// Volume inside the clip region, its far share, and the share of the volume the region
    /// cuts away (the whole solid's figures when no region is given).
    pub clipped_volume: Estimate,
    pub clipped_far_share: Estimate,
    pub clipped_share: Estimate,
    /// Steps of the two quadrature lattices, prism units (the figures are the finer's).
    pub steps: [f64; 2],
}

/// Volume sums of one quadrature.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    volume: f64,
    far: f64,
    clipped: f64,
    clipped_far: f64,
}

impl std::ops::Add for Sums {
    type Output = Sums;
    fn add(self, o: Sums) -> Sums {
        Sums {
            volume: self.volume + o.volume,
            far: self.far + o.far,
            clipped: self.clipped + o.clipped,
            clipped_far: self.clipped_far + o.clipped_far,
        }
    }
}

impl SampleSolid {
    /// The figures of this solid, clipped to `clip` where given (for the spinel prism,
    /// [`ConvexPolyhedron::prism`]).
    pub fn figures(&self, clip: Option<&ConvexPolyhedron>) -> SolidFigures {
        let reach = self.report.reach;
        let step = reach / STEPS_PER_REACH;
        let steps = [step, 0.5 * step];
        let [coarse, fine] = steps.map(|g| {
            self.clusters
                .iter()
                .map(|c| quadrature(c, &self.points, reach, g, clip))
                .fold(Sums::default(), |a, b| a + b)
        });
        let estimate = |f: fn(&Sums) -> f64| Estimate {
            value: f(&fine),
            error: (f(&fine) - f(&coarse)).abs(),
        };
        let share = |num: fn(&Sums) -> f64, den: fn(&Sums) -> f64| {
            let ratio = |s: &Sums| if den(s) > 0.0 { num(s) / den(s) } else { 0.0 };
            Estimate {
                value: ratio(&fine),
                error: (ratio(&fine) - ratio(&coarse)).abs(),
            }
        };
        let mut samples_per_component = Vec::new();
        let mut inside = 0;
        for c in &self.clusters {
            let base = samples_per_component.len();
            samples_per_component.extend(std::iter::repeat_n(0, c.pieces.kept));
            for &k in &c.members {
                let p = self.points[k];
                if !c.contains(p) {
                    continue;
                }
                inside += self.multiplicity[k];
                if let Some(piece) = c.pieces.piece_at(c.frame.to_domain(p).0) {
                    samples_per_component[base + piece as usize] += self.multiplicity[k];
                }
            }
        }
        SolidFigures {
            reach,
            components: samples_per_component.len(),
            samples_per_component,
            dropped_pieces: self.report.dropped_pieces,
            inside: inside as f64 / self.report.samples as f64,
            volume: estimate(|s| s.volume),
            far_share: share(|s| s.far, |s| s.volume),
            clipped_volume: estimate(|s| s.clipped),
            clipped_far_share: share(|s| s.clipped_far, |s| s.clipped),
            clipped_share: share(|s| s.volume - s.clipped, |s| s.volume),
            steps,
        }
    }
}

/// The midpoint rule at step `g` over one cluster's active support cells.
fn quadrature(
    cluster: &ClusterSolid,
    points: &[DVec3],
    reach: f64,
    g: f64,
    clip: Option<&ConvexPolyhedron>,
) -> Sums {
    let frame = cluster.frame;
    let (us, ss): (Vec<DVec2>, Vec<f64>) = points.iter().map(|p| frame.to_domain(*p)).unzip();
    let near = DomainSamples::new(us, ss, reach);
    let grid = cluster.space.grid();
    let per_cell = (grid.cell / g).ceil() as usize;
    let step = grid.cell / per_cell as f64;
    let area = step * step;
    let cells: Vec<(usize, usize)> = (0..grid.ny)
        .flat_map(|j| (0..grid.nx).map(move |i| (i, j)))
        .filter(|&(i, j)| cluster.cell_bound(i, j).is_some_and(|b| b.active()))
        .collect();
    cells
        .par_iter()
        .map(|&(i, j)| {
            let corner = grid.cell_min(i, j);
            let mut sums = Sums::default();
            let mut intervals = Vec::new();
            for b in 0..per_cell {
                for a in 0..per_cell {
                    let u = corner + DVec2::new(a as f64 + 0.5, b as f64 + 0.5) * step;
                    let f = cluster.field(u);
                    if f.w <= 0.0 {
                        continue;
                    }
                    let half = f.w.sqrt();
                    let (lo, hi) = (f.c - half, f.c + half);
                    intervals.clear();
                    near.any_near_box(u, u, reach, |k| {
                        let d2 = near.us[k].distance_squared(u);
                        if d2 <= reach * reach {
                            let t = (reach * reach - d2).sqrt();
                            intervals.push((near.ss[k] - t, near.ss[k] + t));
                        }
                        false
                    });
                    intervals.sort_by(|x, y| x.0.total_cmp(&y.0));
                    let (clo, chi) = match clip {
                        Some(region) => region
                            .line_interval(frame.to_prism(u, 0.0), frame.axes[2], lo, hi)
                            .unwrap_or((lo, lo)),
                        None => (lo, hi),
                    };
                    sums.volume += (hi - lo) * area;
                    sums.far += (hi - lo - covered(&intervals, lo, hi)) * area;
                    sums.clipped += (chi - clo) * area;
                    sums.clipped_far += (chi - clo - covered(&intervals, clo, chi)) * area;
                }
            }
            sums
        })
        .reduce(Sums::default, |a, b| a + b)
}

/// Length of [lo, hi] covered by the union of `intervals` (sorted by start).
fn covered(intervals: &[(f64, f64)], lo: f64, hi: f64) -> f64 {
    let mut total = 0.0;
    let mut reached = lo;
    for &(a, b) in intervals {
        let (a, b) = (a.max(reached), b.min(hi));
        if b > a {
            total += b - a;
            reached = b;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covered_length_of_overlapping_intervals() {
        let iv = [(-1.0, 0.2), (0.1, 0.3), (0.5, 0.6), (0.55, 2.0)];
        assert!((covered(&iv, 0.0, 1.0) - 0.8).abs() < 1e-15);
        assert_eq!(covered(&[], 0.0, 1.0), 0.0);
    }
}
