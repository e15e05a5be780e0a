//! Fitting one cluster's c and W (DESIGN.md §4): project, lay out the triangulation's
//! vertices at a spacing tied to the reach, fit c and W by regularized least squares with the
//! coefficients far from the samples fixed, and adjust W's targets until the samples are inside
//! and W ≤ 0 at every lattice node beyond the reach; then find the pieces.
//!
//! **Lengths from the reach R** (prism units): knot spacing h = R/[`REACH_PER_SPACING`] (wider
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
//! targets hold at every quadrature node (spacing h/[`NODES_PER_SPACING`]), and a round that
//! finds W > 0 at one lowers its target, as a sample outside (or less than half a margin
//! deep) raises its own. Nodes within R of a sample in the plane whose centre estimate is
//! farther than R in 3-D get the same target, not enforced (a sample near may need W > 0).

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::cluster::ClusterSolid;
use super::continuity::continuity_pairs;
use super::pieces::{self, DomainSamples, Lattice, NodeField};
use super::{CellBound, DomainFrame, SampleSolidError};
use crate::spline::dms::{BasisSample, DmsSpace};
use crate::spline::lsq::{LeastSquares, SpdSolver};
use crate::spline::placement::{fill_gaps, fill_near, ghost_ring, thin_to_cap, PointGrid};
use crate::spline::simplex::SimplexScratch;

/// The knot spacing is the reach over this (at least).
pub const REACH_PER_SPACING: f64 = 2.0;
/// Rim knots: the fine fill reaches this many spacings beyond the reach.
const RIM_BAND: f64 = 1.0;
/// Holes farther than the rim band from every sample get fill vertices this many spacings
/// apart (their basis functions are fixed: only the triangles' shapes matter there).
const HOLE_SPACING: f64 = 2.5;
/// Ghost rings outside the fine vertices' hull: (offset, step along the ring, phase),
/// offsets and steps in knot spacings.
const GHOST_RINGS: [(f64, f64, f64); 2] = [(1.0, 2.0, 0.0), (4.0, 3.5, 0.5)];
/// Triangles whose clouds come within R + this many spacings of a sample are fitted.
const FREE_BEYOND_REACH: f64 = 0.5;
/// Thin-plate smoothing length as a fraction of the knot spacing.
const SMOOTHING_LENGTH: f64 = 0.5;
/// Support-grid cells (and so tessellation roots) per knot spacing.
const CELLS_PER_SPACING: f64 = 2.0;
/// Smoothing quadrature nodes per knot spacing. The knot clouds are small (a quarter of an
/// edge at most), so the knot lines of a DMS basis come in narrow bundles along the
/// triangulation's edges where the Hessian is large; a coarse grid misses them and leaves
/// creases in c and W along the edges.
pub const NODES_PER_SPACING: f64 = 4.0;
/// Empty-region targets (W = −δ²) at quadrature nodes farther than R from every sample,
/// weighted this many times the data's density per node area.
const EMPTY_WEIGHT: f64 = 16.0;
/// A weak membrane term (relative to thin-plate, per h²) removes the thin-plate null space
/// (linear functions) where data cannot fix it, e.g. for one or collinear samples.
const MEMBRANE: f64 = 1e-3;
/// Tikhonov weight towards a reference value, relative to the mean diagonal.
const RIDGE: f64 = 1e-9;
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

/// The least squares over the free coefficients, shared by c and W (one normal matrix, one
/// factorization), with each row's part on fixed coefficients kept for each: Σ aₖ·Lₖ over
/// the fixed k for c (fixed at the centre estimate, see [`CentreEstimate`]) and Σ aₖ for W (fixed at
/// −δ², a constant), moved to the targets' side when solving.
struct Rows {
    ls: LeastSquares,
    fixed_centre: Vec<f64>,
    fixed_width: Vec<f64>,
}

impl Rows {
    fn new(unknowns: usize) -> Rows {
        Rows {
            ls: LeastSquares::new(unknowns),
            fixed_centre: Vec::new(),
            fixed_width: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.fixed_width.len()
    }

    /// Adds the row Σ aₖ xₖ (`entries` (k, aₖ) over every basis function) with `weight`.
    fn add(&mut self, entries: impl Iterator<Item = (u32, f64)>, fix: &Fixing, weight: f64) {
        let (mut centre, mut width) = (0.0, 0.0);
        let row: Vec<(u32, f64)> = entries
            .filter_map(|(k, v)| match fix.free[k as usize] {
                FIXED => {
                    centre += v * fix.centre[k as usize];
                    width += v;
                    None
                }
                i => Some((i, v)),
            })
            .collect();
        self.ls.add_row(row, weight);
        self.fixed_centre.push(centre);
        self.fixed_width.push(width);
    }
}

/// Which coefficients are fitted, and the values of the others.
struct Fixing {
    /// Per basis function: its unknown's index, or [`FIXED`].
    free: Vec<u32>,
    /// c's fixed values: the centre estimate at each function's blossom arguments' mean.
    centre: Vec<f64>,
    /// W's fixed value, −δ².
    width: f64,
}

impl Fixing {
    /// Every coefficient: the free ones solved, the others fixed.
    fn expand(&self, solved: &[f64], fixed: impl Fn(usize) -> f64) -> Vec<f64> {
        self.free
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                if i == FIXED {
                    fixed(k)
                } else {
                    solved[i as usize]
                }
            })
            .collect()
    }
}

/// A smooth estimate of the centre offset from the samples alone: the Gaussian-weighted
/// mean of the offsets s of the samples within two reaches (in u), at a width of half a
/// reach; the samples' mean where none is that near. It tells which quadrature nodes are
/// beyond the reach in 3-D (the point (u, ĉ(u)) farther than R from every sample), and what
/// c tends to there: the level of the nearest samples, not an extrapolated slope (over the
/// base plane, a trend steep in s would otherwise carry the rim away from the samples).
struct CentreEstimate<'a> {
    samples: &'a DomainSamples,
    reach: f64,
    mean: f64,
}

impl CentreEstimate<'_> {
    fn at(&self, u: DVec2) -> f64 {
        let (mut sum, mut weight) = (0.0, 0.0);
        let r = 2.0 * self.reach;
        let inv = 2.0 / (self.reach * self.reach);
        self.samples.any_near_box(u, u, r, |k| {
            let d2 = self.samples.us[k].distance_squared(u);
            if d2 <= r * r {
                let w = (-d2 * inv).exp();
                sum += w * self.samples.ss[k];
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

/// A basis function whose coefficient is fixed.
const FIXED: u32 = u32::MAX;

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
    let estimate = CentreEstimate {
        samples: &samples,
        reach,
        mean: ss.iter().sum::<f64>() / ss.len() as f64,
    };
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

/// The DMS space of a cluster: its vertices (thinned samples, rim knots, hole fill, ghost
/// rings), triangulated; with the counts of data knots and of the other vertices, and the
/// knot spacing used.
fn layout(
    us: &[DVec2],
    reach: f64,
    p: &FitParams,
) -> Result<(DmsSpace, usize, usize, f64), SampleSolidError> {
    let (knots, h) = thin_to_cap(us, reach / REACH_PER_SPACING, p.max_knots);
    let mut vertices = knots.clone();
    vertices.extend(fill_near(us, &knots, h, reach + RIM_BAND * h));
    let rings: Vec<Vec<DVec2>> = GHOST_RINGS
        .iter()
        .map(|&(offset, step, phase)| ghost_ring(&vertices, offset * h, step * h, phase))
        .collect();
    vertices.extend(fill_gaps(&vertices, &rings[0], HOLE_SPACING * h));
    // Ring points within half a spacing of another vertex would make slivers.
    let mut taken = PointGrid::new(h);
    vertices.iter().for_each(|v| taken.insert(*v));
    for ring in rings {
        vertices.extend(
            ring.into_iter()
                .filter(|q| taken.nearest_within(*q, 0.5 * h).is_none()),
        );
    }
    let others = vertices.len() - knots.len();
    let count = knots.len();
    let space = DmsSpace::new(vertices, p.degree, Some(h / CELLS_PER_SPACING))?;
    Ok((space, count, others, h))
}

/// Whether some sample lies within `near` of triangle t's knot clouds (the triangle grown by
/// its largest cloud radius).
fn triangle_is_near(space: &DmsSpace, t: usize, samples: &DomainSamples, near: f64) -> bool {
    let tri = space.triangles()[t].map(|i| i as usize);
    let v = tri.map(|i| space.vertices()[i]);
    let cloud = tri
        .iter()
        .flat_map(|&i| {
            let c = space.clouds().cloud(i);
            c.iter().map(move |k| k.distance(c[0]))
        })
        .fold(0.0, f64::max);
    let r = near + cloud;
    let (min, max) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
    samples.any_near_box(min, max, r, |k| {
        point_triangle_distance(samples.us[k], v) <= r
    })
}

/// Distance from `p` to the closed triangle `v` (either orientation).
fn point_triangle_distance(p: DVec2, v: [DVec2; 3]) -> f64 {
    let side = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
    let s = [side(v[0], v[1]), side(v[1], v[2]), side(v[2], v[0])];
    if s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0) {
        return 0.0;
    }
    (0..3)
        .map(|e| {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            a.lerp(b, t).distance(p)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The lattice at spacing `g` over the free triangles' supports, and its nodes inside some
/// free triangle's support box as (row-major index, position).
fn node_lattice(space: &DmsSpace, free: &[bool], g: f64) -> (Lattice, Vec<(usize, DVec2)>) {
    let boxes: Vec<(DVec2, DVec2)> = (0..free.len())
        .filter(|&t| free[t])
        .map(|t| space.support_bounds(t))
        .collect();
    let (min, max) = boxes.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), (lo, hi)| (a.min(*lo), b.max(*hi)),
    );
    if boxes.is_empty() {
        let lattice = Lattice {
            origin: DVec2::ZERO,
            cell: g,
            nx: 1,
            ny: 1,
        };
        return (lattice, vec![]);
    }
    let n = ((max - min) / g).ceil();
    let lattice = Lattice {
        origin: min,
        cell: g,
        nx: n.x as usize + 1,
        ny: n.y as usize + 1,
    };
    let mut marked = vec![false; lattice.nx * lattice.ny];
    for (lo, hi) in boxes {
        let a = ((lo - min) / g).floor().max(DVec2::ZERO);
        let b = ((hi - min) / g).ceil();
        for j in a.y as usize..=(b.y as usize).min(lattice.ny - 1) {
            for i in a.x as usize..=(b.x as usize).min(lattice.nx - 1) {
                marked[j * lattice.nx + i] = true;
            }
        }
    }
    let nodes = (0..marked.len())
        .filter(|&k| marked[k])
        .map(|k| (k, lattice.node(k % lattice.nx, k / lattice.nx)))
        .collect();
    (lattice, nodes)
}

fn dot(row: &[BasisSample], x: &[f64]) -> f64 {
    row.iter().map(|b| b.value * x[b.index as usize]).sum()
}

/// The basis at each point (with Hessians if asked), in parallel.
fn basis_rows(space: &DmsSpace, points: &[DVec2], hessian: bool) -> Vec<Vec<BasisSample>> {
    points
        .par_iter()
        .map_init(SimplexScratch::default, |s, &u| {
            let mut out = Vec::new();
            space.basis_at(u, hessian, s, &mut out);
            out
        })
        .collect()
}

/// Per basis function, its unknown, or [`FIXED`]: functions with equal blossom arguments
/// ([`continuity_pairs`]) share one unknown (every polynomial has equal coefficients there,
/// so the space still holds them all), and such a group is fixed when any of its triangles
/// is (so a fixed triangle's functions are all fixed).
fn unknowns_of(space: &DmsSpace, free_triangles: &[bool]) -> Vec<u32> {
    let m = space.len();
    let mut parent: Vec<u32> = (0..m as u32).collect();
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for (k, l) in continuity_pairs(space) {
        let (a, b) = (find(&mut parent, k), find(&mut parent, l));
        parent[a.max(b) as usize] = a.min(b);
    }
    let per = space.per_triangle();
    let mut fixed = vec![false; m];
    for k in 0..m {
        if !free_triangles[k / per] {
            let r = find(&mut parent, k as u32);
            fixed[r as usize] = true;
        }
    }
    let mut index = vec![FIXED; m];
    let mut next = 0u32;
    (0..m)
        .map(|k| {
            let r = find(&mut parent, k as u32) as usize;
            if fixed[r] {
                return FIXED;
            }
            if index[r] == FIXED {
                index[r] = next;
                next += 1;
            }
            index[r]
        })
        .collect()
}

/// Where each unknown lives (the centroid of a triangle of one of its functions), for the
/// solver's ordering.
fn basis_positions(space: &DmsSpace, free: &[u32], n_free: usize) -> Vec<[f64; 2]> {
    let v = space.vertices();
    let mut out = vec![[0.0; 2]; n_free];
    for (k, &i) in free.iter().enumerate() {
        if i != FIXED {
            let t = space.triangles()[space.basis_id(k).0];
            let c = (v[t[0] as usize] + v[t[1] as usize] + v[t[2] as usize]) / 3.0;
            out[i as usize] = [c.x, c.y];
        }
    }
    out
}

/// The normal matrix with a tiny ridge, factored.
fn prepare(ls: &LeastSquares, positions: &[[f64; 2]]) -> Result<Solver, SampleSolidError> {
    let mut a = ls.normal_matrix();
    let diag = a.diagonal();
    let ridge = RIDGE * diag.iter().sum::<f64>() / diag.len().max(1) as f64;
    let ridge = if ridge > 0.0 { ridge } else { 1.0 };
    a.add_diagonal(&vec![ridge; diag.len()]);
    Ok(Solver {
        spd: SpdSolver::new(&a, positions)?,
        ridge,
    })
}

/// The factored normal matrix and its ridge weight.
struct Solver {
    spd: SpdSolver,
    ridge: f64,
}

impl Solver {
    fn factor_nonzeros(&self) -> usize {
        self.spd.factor_nonzeros()
    }

    /// The free coefficients for `targets`, less each row's `fixed` part times `scale`; the
    /// ridge pulls unknown i towards `reference[i]`.
    fn solve(
        &self,
        ls: &LeastSquares,
        targets: &[f64],
        fixed: &[f64],
        scale: f64,
        reference: &[f64],
    ) -> Vec<f64> {
        let moved: Vec<f64> = targets
            .iter()
            .zip(fixed)
            .map(|(t, f)| t - f * scale)
            .collect();
        let mut b = ls.normal_rhs(&moved);
        b.iter_mut()
            .zip(reference)
            .for_each(|(x, r)| *x += self.ridge * r);
        self.spd.solve(&b)
    }
}

/// Per support cell: W ≤ max of W's coefficients over the basis touching it (N ≥ 0, ΣN ≤ 1);
/// and c within [c_min, c_max] of its coefficients there, or within [min(0, c_min),
/// max(0, c_max)] near the triangulation's boundary, where ΣN may fall below 1 — so the
/// solid's s lies in the bounds.
fn cell_bounds(space: &DmsSpace, centre: &[f64], width: &[f64]) -> Vec<CellBound> {
    let g = space.grid();
    let b = space.per_triangle();
    let rim = near_boundary(space);
    let mut out = Vec::with_capacity(g.nx * g.ny);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let (mut w_max, mut c_min, mut c_max) =
                (f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            let mut partial = false;
            for &t in g.triangles(i, j) {
                partial |= rim[t as usize];
                for k in t as usize * b..(t as usize + 1) * b {
                    w_max = w_max.max(width[k]);
                    c_min = c_min.min(centre[k]);
                    c_max = c_max.max(centre[k]);
                }
            }
            if partial || !c_min.is_finite() {
                (c_min, c_max) = (c_min.min(0.0), c_max.max(0.0));
            }
            // Rounding in the sums of a DMS function stays well inside this slack.
            let w_max = if w_max > 0.0 {
                w_max * (1.0 + 1e-9)
            } else {
                w_max
            };
            let r = w_max.max(0.0).sqrt();
            let slack = 1e-12 + 1e-9 * c_min.abs().max(c_max.abs());
            out.push(CellBound {
                w_max,
                s_min: c_min - r - slack,
                s_max: c_max + r + slack,
            });
        }
    }
    out
}

/// Triangles within two vertex rings of the triangulation's boundary: the only ones whose
/// supports may reach where the basis sums to less than one (the ghost rings keep that far
/// from the samples).
fn near_boundary(space: &DmsSpace) -> Vec<bool> {
    let tris = space.triangles();
    let mut uses: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    for t in tris {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut marked = vec![false; space.vertices().len()];
    for (&(a, b), &n) in &uses {
        if n == 1 {
            marked[a as usize] = true;
            marked[b as usize] = true;
        }
    }
    // One more ring: every vertex of a triangle at the boundary.
    let touching: Vec<bool> = tris
        .iter()
        .map(|t| t.iter().any(|&v| marked[v as usize]))
        .collect();
    for (t, &touch) in tris.iter().zip(&touching) {
        if touch {
            t.iter().for_each(|&v| marked[v as usize] = true);
        }
    }
    tris.iter()
        .map(|t| t.iter().any(|&v| marked[v as usize]))
        .collect()
}
