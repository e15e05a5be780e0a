//! Fitting one cluster's c and W (DESIGN.md §4): project, lay out the triangulation's
//! vertices at a spacing tied to the reach, fit c and W by regularized least squares with the
//! coefficients far from the samples fixed, and adjust W's targets until the samples are inside
//! and W ≤ 0 at every lattice node beyond the reach; then find the pieces.
//!
//! **Lengths from the reach R** (prism units): knot spacing h = R/[`super::layout::REACH_PER_SPACING`] (wider
//! only where [`SampleSolidOptions::max_knots`] caps the knots), margin δ = R/4 by default
//! ([`super::MARGIN_PER_REACH`]), so h = 2δ: a lone sample's W falls from δ² at the sample
//! to −δ² over a spacing or two and its blob stays within R. Vertices: the samples thinned at h,
//! fill ("rim knots") on a hexagonal lattice at h wherever a sample lies within R + h, a
//! coarser fill in holes, and two ghost rings outside.
//!
//! **Unknowns.** Functions with equal blossom arguments share one unknown
//! ([`super::continuity`]). A triangle none of whose knot clouds comes within R + h/2 of a
//! sample has its W coefficients fixed at −δ² and its c coefficients at the centre estimate
//! ([`CentreEstimate`]); they are not unknowns. The basis is non-negative and sums to at most one, so W < 0
//! for certain wherever only fixed functions live: beyond R + h plus a triangle's reach there
//! is nothing to fit, nothing to ring, and no quadrature node. Between R and that, W's negative
//! targets hold at every quadrature node (spacing h/[`super::layout::NODES_PER_SPACING`]), and a round that
//! finds W > 0 at one lowers its target, as a sample outside (or less than half a margin
//! deep) raises its own. Nodes within R of a sample in the plane whose centre estimate is
//! farther than R in 3-D get the same target, not enforced (a sample near may need W > 0).

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::cluster::ClusterSolid;
use super::layout::{
    cell_bounds, layout, node_lattice, triangle_is_near, unknowns_of, FREE_BEYOND_REACH,
    NODES_PER_SPACING,
};
use super::pieces::{self, DomainSamples, NodeField};
use super::system::{basis_positions, basis_rows, dot, prepare, Fixing, Rows, FIXED};
use super::{DomainFrame, SampleSolidError};
use crate::spline::dms::BasisSample;

/// Thin-plate smoothing length as a fraction of the knot spacing.
const SMOOTHING_LENGTH: f64 = 0.5;

/// Empty-region targets (W = −δ²) at quadrature nodes farther than R from every sample,
/// weighted this many times the data's density per node area.
const EMPTY_WEIGHT: f64 = 16.0;

/// A weak membrane term (relative to thin-plate, per h²) removes the thin-plate null space
/// (linear functions) where data cannot fix it, e.g. for one or collinear samples.
const MEMBRANE: f64 = 1e-3;

/// Every sample must lie this many margins deep inside (along s) before the coverage rounds
/// stop raising its target: a lone sample's blob is then about a margin thick, not a sliver
/// that barely holds it.
const DEPTH_PER_MARGIN: f64 = 0.5;

/// Most fits of W in the coverage and reach iteration.
const MAX_ROUNDS: usize = 40;

/// A target's push doubles each round its row is found wrong again, up to 2^this times the
/// first (where a sample and a node beyond the reach pull against each other, the pushes
/// would otherwise grow without bound).
const MAX_DOUBLINGS: i32 = 8;

/// What one cluster's fit needs: lengths in prism units.
#[derive(Debug, Clone, Copy)]
pub(super) struct FitParams {
    pub reach: f64,
    pub margin: f64,
    pub degree: usize,
    pub max_knots: usize,
    pub coverage: f64,
}

/// Figures of one cluster's fit.
#[derive(Debug, Clone, Default)]
pub(super) struct FitStats {
    pub knots: usize,
    pub ghost_knots: usize,
    pub spacing: f64,
    pub triangles: usize,
    pub basis_functions: usize,
    pub unknowns: usize,
    pub rounds: usize,
    pub inside: usize,
    /// Quadrature nodes beyond the reach where W > 0 after the last round.
    pub positive_beyond_reach: usize,
    pub pieces: usize,
    pub dropped_pieces: usize,
    pub factor_nonzeros: [usize; 2],
    pub warnings: Vec<String>,
}

/// A smooth estimate of the centre offset from the samples alone: the Gaussian-weighted
/// mean of the offsets s of the samples within two reaches (in u), at a width of half a
/// reach; the samples' mean where none is that near. It tells which quadrature nodes are
/// beyond the reach in 3-D (the point (u, ĉ(u)) farther than R from every sample), and what
/// c tends to there: the level of the nearest samples, not an extrapolated slope (over the
/// base plane, a trend steep in s would otherwise carry the rim away from the samples).
struct CentreEstimate<'a> {
    samples: &'a DomainSamples,
    /// At most [`ESTIMATE_SAMPLES`] of them, evenly strided, for the weighted mean.
    subset: DomainSamples,
    reach: f64,
    mean: f64,
}

/// The centre estimate averages at most this many samples of a cluster (a stride through
/// them): a smooth estimate needs no more, and 10⁵ samples would cost seconds.
const ESTIMATE_SAMPLES: usize = 4000;

impl<'a> CentreEstimate<'a> {
    fn new(samples: &'a DomainSamples, reach: f64) -> CentreEstimate<'a> {
        let n = samples.us.len();
        let stride = n.div_ceil(ESTIMATE_SAMPLES).max(1);
        let (us, ss): (Vec<DVec2>, Vec<f64>) = (0..n)
            .step_by(stride)
            .map(|k| (samples.us[k], samples.ss[k]))
            .unzip();
        CentreEstimate {
            samples,
            subset: DomainSamples::new(us, ss, 2.0 * reach),
            reach,
            mean: samples.ss.iter().sum::<f64>() / n as f64,
        }
    }

    fn at(&self, u: DVec2) -> f64 {
        let (mut sum, mut weight) = (0.0, 0.0);
        let r = 2.0 * self.reach;
        let inv = 2.0 / (self.reach * self.reach);
        let near = &self.subset;
        near.any_near_box(u, u, r, |k| {
            let d2 = near.us[k].distance_squared(u);
            if d2 <= r * r {
                let w = (-d2 * inv).exp();
                sum += w * near.ss[k];
                weight += w;
            }
            false
        });
        if weight > 1e-300 {
            sum / weight
        } else {
            self.mean
        }
    }

    /// Where u stands to the reach: [`Beyond::Plane`] when no sample's u is within R of u,
    /// [`Beyond::Offset`] when the point (u, ĉ(u)) is farther than R from every sample and
    /// no sample's u is within `keep` of u (where samples at different offsets overlap in
    /// the plane, the solid must span them, whatever ĉ says), else `None`.
    fn beyond_reach(&self, u: DVec2, keep: f64) -> Option<Beyond> {
        let kept = self.samples.any_near_box(u, u, keep, |k| {
            self.samples.us[k].distance_squared(u) <= keep * keep
        });
        if kept {
            return None;
        }
        let c = self.at(u);
        let r2 = self.reach * self.reach;
        let mut planar = true;
        let near = self.samples.any_near_box(u, u, self.reach, |k| {
            let d2 = self.samples.us[k].distance_squared(u);
            planar &= d2 > r2;
            d2 <= keep * keep || d2 + (self.samples.ss[k] - c).powi(2) <= r2
        });
        match (near, planar) {
            (true, _) => None,
            (false, true) => Some(Beyond::Plane),
            (false, false) => Some(Beyond::Offset),
        }
    }
}

/// How a quadrature node lies beyond the reach ([`CentreEstimate::beyond_reach`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Beyond {
    /// Farther than R from every sample in the plane already: W ≤ 0 is enforced there
    /// (a round that finds W > 0 lowers the node's target).
    Plane,
    /// Within R in the plane, but the centre estimate's point is farther than R: W's target
    /// is −δ², not enforced (a sample nearby may need W > 0 there).
    Offset,
}

pub(super) fn fit_cluster(
    points: &[DVec3],
    members: Vec<usize>,
    frame: DomainFrame,
    p: &FitParams,
) -> Result<(ClusterSolid, FitStats), SampleSolidError> {
    let (reach, delta) = (p.reach, p.margin);
    let (us, ss): (Vec<DVec2>, Vec<f64>) = points.iter().map(|q| frame.to_domain(*q)).unzip();
    let (space, knots, ghosts, h) = layout(&us, reach, p)?;
    let m = space.len();
    let mut stats = FitStats {
        knots,
        ghost_knots: ghosts,
        spacing: h,
        triangles: space.triangles().len(),
        basis_functions: m,
        ..Default::default()
    };
    for mk in space.moved_knots() {
        stats.warnings.push(format!(
            "moved the knot cloud of vertex {}: {}",
            mk.vertex, mk.reason
        ));
    }
    let samples = DomainSamples::new(
        us.clone(),
        ss.clone(),
        reach + (FREE_BEYOND_REACH + 1.0) * h,
    );

    // Free basis functions: those of triangles whose clouds come near a sample.
    let near = reach + FREE_BEYOND_REACH * h;
    let free_triangles: Vec<bool> = (0..space.triangles().len())
        .into_par_iter()
        .map(|t| triangle_is_near(&space, t, &samples, near))
        .collect();
    let free = unknowns_of(&space, &free_triangles);
    let unknowns = free
        .iter()
        .filter(|&&i| i != FIXED)
        .fold(0, |a, &i| a.max(i + 1));
    let n_free = unknowns as usize;
    stats.unknowns = n_free;
    let estimate = CentreEstimate::new(&samples, reach);
    let fix = Fixing {
        free,
        centre: (0..m)
            .into_par_iter()
            .map(|k| {
                let args = space.blossom_arguments(k);
                estimate.at(args.iter().copied().sum::<DVec2>() / args.len() as f64)
            })
            .collect(),
        width: -delta * delta,
    };

    // Quadrature nodes: a lattice over the free triangles' supports.
    let g = h / NODES_PER_SPACING;
    let (lattice, nodes) = node_lattice(&space, &free_triangles, g);
    let node_rows = basis_rows(&space, &nodes.iter().map(|n| n.1).collect::<Vec<_>>(), true);
    let sample_rows = basis_rows(&space, &us, false);
    let has_free = |row: &[BasisSample]| row.iter().any(|b| fix.free[b.index as usize] != FIXED);
    let (empty_nodes, beyond): (Vec<usize>, Vec<Beyond>) = (0..nodes.len())
        .filter(|&k| has_free(&node_rows[k]))
        .collect::<Vec<_>>()
        .into_par_iter()
        .filter_map(|k| estimate.beyond_reach(nodes[k].1, h).map(|b| (k, b)))
        .unzip();

    // Weights: samples 1 each; smoothing for a length ζh at the data's density ρ.
    let density = points.len() as f64 / (knots as f64 * h * h);
    let lambda = density * (SMOOTHING_LENGTH * h).powi(4);
    let smooth = lambda * g * g;
    let membrane = smooth * MEMBRANE / (h * h);
    let empty_weight = EMPTY_WEIGHT * (density * g * g).max(1.0);

    // Rows, each with its target for c and for W: samples (s; (|s − c| + δ)², set below),
    // nodes beyond the reach (the centre estimate; −δ²) and smoothing (0).
    let mut rows = Rows::new(n_free);
    let (mut centre_targets, mut width_targets) = (Vec::new(), Vec::new());
    let values = |row: &[BasisSample]| row.iter().map(|b| (b.index, b.value)).collect::<Vec<_>>();
    for (row, s) in sample_rows.iter().zip(&ss) {
        rows.add(values(row).into_iter(), &fix, 1.0);
        centre_targets.push(*s);
    }
    for &k in &empty_nodes {
        rows.add(values(&node_rows[k]).into_iter(), &fix, empty_weight);
        centre_targets.push(estimate.at(nodes[k].1));
        width_targets.push(-delta * delta);
    }
    for row in node_rows.iter().filter(|r| has_free(r)) {
        let r = std::f64::consts::SQRT_2;
        let at = |f: &dyn Fn(&BasisSample) -> f64| -> Vec<(u32, f64)> {
            row.iter().map(|b| (b.index, f(b))).collect()
        };
        rows.add(at(&|b| b.hessian.x_axis.x).into_iter(), &fix, smooth);
        rows.add(at(&|b| r * b.hessian.y_axis.x).into_iter(), &fix, smooth);
        rows.add(at(&|b| b.hessian.y_axis.y).into_iter(), &fix, smooth);
        rows.add(at(&|b| b.gradient.x).into_iter(), &fix, membrane);
        rows.add(at(&|b| b.gradient.y).into_iter(), &fix, membrane);
    }
    centre_targets.resize(rows.len(), 0.0);
    let positions = basis_positions(&space, &fix.free, n_free);
    let solver = prepare(&rows.ls, &positions)?;
    stats.factor_nonzeros = [solver.factor_nonzeros(); 2];

    // c: fitted to the samples' offsets s, tending to the centre estimate beyond the reach.
    let mut centre_reference = vec![0.0; n_free];
    for (k, &i) in fix.free.iter().enumerate() {
        if i != FIXED {
            centre_reference[i as usize] = fix.centre[k];
        }
    }
    let centre_free = solver.solve(
        &rows.ls,
        &centre_targets,
        &rows.fixed_centre,
        1.0,
        &centre_reference,
    );
    let centre = fix.expand(&centre_free, |k| fix.centre[k]);
    let residual: Vec<f64> = sample_rows
        .iter()
        .zip(&ss)
        .map(|(row, s)| s - dot(row, &centre))
        .collect();

    // W: fitted to (|s − c| + δ)² at the samples and −δ² beyond the reach; samples outside
    // raise their targets, nodes beyond the reach with W > 0 lower theirs.
    let mut targets: Vec<f64> = residual.iter().map(|r| (r.abs() + delta).powi(2)).collect();
    targets.extend(width_targets);
    targets.resize(rows.len(), 0.0);
    let width_reference = vec![fix.width; n_free];
    // The largest sample target: W above it at a node counts as that much.
    let top = targets[..points.len()]
        .iter()
        .fold(delta * delta, |a, &b| a.max(b));
    let needed = ((p.coverage * points.len() as f64) - 1e-9).ceil() as usize;
    let depth = |i: usize| (residual[i].abs() + DEPTH_PER_MARGIN * delta).powi(2);
    let mut width = vec![fix.width; m];
    let mut pushes = vec![0i32; points.len() + empty_nodes.len()];
    for round in 1..=MAX_ROUNDS {
        let w_free = solver.solve(
            &rows.ls,
            &targets,
            &rows.fixed_width,
            fix.width,
            &width_reference,
        );
        width = fix.expand(&w_free, |_| fix.width);
        stats.rounds = round;
        let outside: Vec<(usize, f64)> = sample_rows
            .iter()
            .enumerate()
            .map(|(i, row)| (i, dot(row, &width)))
            .filter(|&(i, wi)| !(wi > 0.0 && wi - depth(i) >= 0.0))
            .collect();
        let positive: Vec<(usize, f64)> = empty_nodes
            .iter()
            .enumerate()
            .filter(|&(e, _)| beyond[e] == Beyond::Plane)
            .map(|(e, &k)| (points.len() + e, dot(&node_rows[k], &width)))
            .filter(|&(_, w)| w > 0.0)
            .collect();
        stats.inside = points.len() - outside.len();
        stats.positive_beyond_reach = positive.len();
        if stats.inside >= needed && positive.is_empty() {
            break;
        }
        // Each push doubles when the same row is found wrong again (its neighbours hold it).
        if stats.inside < needed {
            for (i, wi) in outside {
                // W far below −δ² (pulled down by nodes beyond the reach) counts as −δ².
                let push = 2.0 * (depth(i) - wi.max(-delta * delta)).max(0.0) + delta * delta;
                targets[i] += push * f64::powi(2.0, pushes[i]);
                pushes[i] = (pushes[i] + 1).min(MAX_DOUBLINGS);
            }
        }
        for (r, w) in positive {
            targets[r] -= (2.0 * w.min(top) + delta * delta) * f64::powi(2.0, pushes[r]);
            pushes[r] = (pushes[r] + 1).min(MAX_DOUBLINGS);
        }
    }
    if stats.inside < needed {
        stats.warnings.push(format!(
            "after {MAX_ROUNDS} rounds {} of {} samples are inside ({needed} requested)",
            stats.inside,
            points.len()
        ));
    }

    // Pieces, from W and c at every lattice node (nodes off the free supports: W < 0).
    let mut fields = vec![NodeField { w: -1.0, c: 0.0 }; lattice.nx * lattice.ny];
    for ((k, _), row) in nodes.iter().zip(&node_rows) {
        fields[*k] = NodeField {
            w: dot(row, &width),
            c: dot(row, &centre),
        };
    }
    let pieces = pieces::find(lattice, &fields, &samples, reach);
    stats.pieces = pieces.kept;
    stats.dropped_pieces = pieces.dropped;

    let cells = cell_bounds(&space, &centre, &width);
    let mut solid = ClusterSolid {
        frame,
        space,
        centre,
        width,
        pieces,
        cells,
        seeds: Vec::new(),
        members,
    };
    // Seeds and the count inside, on the masked solid.
    solid.seeds = points
        .iter()
        .zip(&us)
        .filter(|(q, _)| solid.contains(**q))
        .map(|(_, u)| *u)
        .collect();
    stats.inside = solid.seeds.len();
    Ok((solid, stats))
}
