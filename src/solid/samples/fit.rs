//! Building a sample solid (DESIGN.md §4): project, thin, add ghost rings, triangulate, fit c
//! and W by regularized least squares, and raise W where samples fall outside until the
//! requested coverage holds.

use std::sync::OnceLock;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::continuity::add_continuity;
use super::{
    BuildReport, CellBound, DomainFrame, SampleSolid, SampleSolidError, SampleSolidOptions,
};
use crate::spline::dms::{BasisSample, DmsSpace};
use crate::spline::lsq::{LeastSquares, SpdSolver};
use crate::spline::placement::{fill_gaps, ghost_ring, thin_to_cap, PointGrid};
use crate::spline::simplex::SimplexScratch;

/// The knot spacing is at least this many margins.
const SPACING_PER_MARGIN: f64 = 5.0;
/// Ghost rings: (offset, step along the ring, phase), offsets and steps in knot spacings.
const GHOST_RINGS: [(f64, f64, f64); 2] = [(2.0, 2.0, 0.0), (5.0, 3.5, 0.5)];
/// Thin-plate smoothing length as a fraction of the knot spacing.
const SMOOTHING_LENGTH: f64 = 0.5;
/// Support-grid cells (and so tessellation roots) per knot spacing.
const CELLS_PER_SPACING: f64 = 2.0;
/// Smoothing quadrature nodes per knot spacing. The knot clouds are small (a quarter of an
/// edge at most), so the knot lines of a DMS basis come in narrow bundles along the
/// triangulation's edges where the Hessian is large; a coarse grid misses them and leaves
/// creases in c and W along the edges.
const NODES_PER_SPACING: f64 = 6.0;
/// Empty-region targets (W = −δ²) at quadrature nodes farther than this many knot spacings
/// from every sample, weighted this many times the data's density per node area: with less,
/// the smoothing carries W > 0 a spacing or more into empty space.
const EMPTY_DISTANCE: f64 = 0.75;
const EMPTY_WEIGHT: f64 = 16.0;
/// Weight of the continuity rows ([`super::continuity`]) relative to the thin-plate term, per
/// h²: a coefficient jump Δ between neighbouring triangles costs about what a bend of Δ over
/// a spacing costs in thin-plate energy, times this. The DMS basis turns within narrow knot-line
/// bundles along edges and fans near knots, which no quadrature grid resolves; without these
/// rows the fit hid steps there (the top sheet rose 1.3e-3 prism units within 5e-5 on the
/// Norilsk data) and the tessellation had to chase them (1.6e5 triangles at 1.25e-3 instead
/// of 6.6e4).
const CONTINUITY: f64 = 100.0;
/// A weak membrane term (relative to thin-plate, per h²) removes the thin-plate null space
/// (linear functions) where data cannot fix it, e.g. for one or collinear samples.
const MEMBRANE: f64 = 1e-3;
/// Tikhonov weight towards a reference value, relative to the mean diagonal.
const RIDGE: f64 = 1e-9;
/// Most fits of W in the coverage iteration.
const MAX_ROUNDS: usize = 40;

pub(super) fn build(
    points: &[DVec3],
    opts: &SampleSolidOptions,
) -> Result<SampleSolid, SampleSolidError> {
    validate(points, opts)?;
    let delta = opts.margin;
    let frame = DomainFrame::new(points, opts.domain);
    let (us, ss): (Vec<DVec2>, Vec<f64>) = points.iter().map(|p| frame.to_domain(*p)).unzip();

    let (knots, h) = thin_to_cap(&us, SPACING_PER_MARGIN * delta, opts.max_knots);
    let mut vertices = knots.clone();
    let rings: Vec<Vec<DVec2>> = GHOST_RINGS
        .iter()
        .map(|&(offset, step, phase)| ghost_ring(&knots, offset * h, step * h, phase))
        .collect();
    vertices.extend(fill_gaps(&knots, &rings[0], h));
    // Ring points within half a spacing of a sample or fill point would make slivers.
    let mut near_fill = PointGrid::new(h);
    vertices.iter().for_each(|v| near_fill.insert(*v));
    for ring in rings {
        vertices.extend(
            ring.into_iter()
                .filter(|p| near_fill.nearest_within(*p, 0.5 * h).is_none()),
        );
    }
    let ghosts = vertices[knots.len()..].to_vec();
    let space = DmsSpace::new(vertices, opts.degree, Some(h / CELLS_PER_SPACING))?;
    let m = space.len();

    let mut report = BuildReport {
        samples: points.len(),
        knots: knots.len(),
        ghost_knots: ghosts.len(),
        spacing: h,
        triangles: space.triangles().len(),
        basis_functions: m,
        ..Default::default()
    };
    for mk in space.moved_knots() {
        report.warnings.push(format!(
            "moved the knot cloud of vertex {}: {}",
            mk.vertex, mk.reason
        ));
    }

    let sample_rows = basis_rows(&space, &us, false);
    let nodes = smoothing_nodes(&space, h);
    let node_rows = basis_rows(&space, &nodes, true);

    // Weights: samples 1 each; smoothing for a length ζh at the data's density ρ.
    let density = points.len() as f64 / (knots.len() as f64 * h * h);
    let g = h / NODES_PER_SPACING;
    let lambda = density * (SMOOTHING_LENGTH * h).powi(4);
    let empty_weight = EMPTY_WEIGHT * (density * g * g).max(1.0);

    let mut centre_ls = LeastSquares::new(m);
    let mut width_ls = LeastSquares::new(m);
    for row in &sample_rows {
        let entries = || row.iter().map(|b| (b.index, b.value));
        centre_ls.add_row(entries(), 1.0);
        width_ls.add_row(entries(), 1.0);
    }
    let mut width_targets = vec![0.0; points.len()];
    // Empty-region targets: W = −δ² at ghost knots and at nodes far from every sample.
    let mut near = PointGrid::new(h);
    us.iter().for_each(|u| near.insert(*u));
    let empty: Vec<usize> = (0..nodes.len())
        .filter(|&k| near.nearest_within(nodes[k], EMPTY_DISTANCE * h).is_none())
        .collect();
    for &k in &empty {
        width_ls.add_row(
            node_rows[k].iter().map(|b| (b.index, b.value)),
            empty_weight,
        );
        width_targets.push(-delta * delta);
    }
    // Fill vertices keep a spacing from the knots only, so some lie near samples.
    let ghosts: Vec<DVec2> = ghosts
        .into_iter()
        .filter(|g| near.nearest_within(*g, EMPTY_DISTANCE * h).is_none())
        .collect();
    let ghost_rows = basis_rows(&space, &ghosts, false);
    for row in &ghost_rows {
        width_ls.add_row(row.iter().map(|b| (b.index, b.value)), empty_weight);
        width_targets.push(-delta * delta);
    }
    let mut smoothing_targets = add_smoothing(&mut centre_ls, &node_rows, lambda * g * g, h);
    add_smoothing(&mut width_ls, &node_rows, lambda * g * g, h);
    let continuity = CONTINUITY * lambda / (h * h);
    smoothing_targets += add_continuity(&mut centre_ls, &space, continuity);
    add_continuity(&mut width_ls, &space, continuity);

    // c: fitted to the samples' offsets s.
    let mean_s = ss.iter().sum::<f64>() / ss.len() as f64;
    let positions = basis_positions(&space);
    let (centre_solver, centre_ridge) = prepare(&centre_ls, &positions)?;
    let mut centre_targets = ss.clone();
    centre_targets.extend(std::iter::repeat_n(0.0, smoothing_targets));
    let centre = solve(
        &centre_solver,
        &centre_ls,
        &centre_targets,
        centre_ridge,
        mean_s,
    );
    report.factor_nonzeros[0] = centre_solver.factor_nonzeros();
    let residual: Vec<f64> = sample_rows
        .iter()
        .zip(&ss)
        .map(|(row, s)| s - dot(row, &centre))
        .collect();

    // W: fitted to (|s − c| + δ)² at the samples, raised where samples stay outside.
    for (t, r) in width_targets.iter_mut().zip(&residual) {
        *t = (r.abs() + delta).powi(2);
    }
    width_targets.extend(std::iter::repeat_n(0.0, smoothing_targets));
    let (width_solver, width_ridge) = prepare(&width_ls, &positions)?;
    report.factor_nonzeros[1] = width_solver.factor_nonzeros();
    let needed = ((opts.coverage * points.len() as f64) - 1e-9).ceil() as usize;
    let mut width: Option<Vec<f64>> = None;
    let mut inside = 0;
    let mut pushes = vec![0i32; points.len()];
    for round in 1..=MAX_ROUNDS {
        let w = solve(
            &width_solver,
            &width_ls,
            &width_targets,
            width_ridge,
            -delta * delta,
        );
        report.rounds = round;
        let mut outside = Vec::new();
        for (i, row) in sample_rows.iter().enumerate() {
            let wi = dot(row, &w);
            if !(wi > 0.0 && wi - residual[i].powi(2) >= 0.0) {
                outside.push((i, wi));
            }
        }
        inside = points.len() - outside.len();
        width = Some(w);
        if inside >= needed {
            break;
        }
        // Raise the targets of samples still outside by their shortfall, doubling the push
        // each time a sample is found outside again (its neighbours hold W down).
        for (i, wi) in outside {
            let push = 2.0 * (residual[i].powi(2) - wi).max(0.0) + delta * delta;
            width_targets[i] += push * f64::powi(2.0, pushes[i]);
            pushes[i] += 1;
        }
    }
    let width = width.unwrap_or_else(|| vec![-delta * delta; m]);
    report.inside = inside;
    report.fraction_inside = inside as f64 / points.len() as f64;
    if inside < needed {
        report.warnings.push(format!(
            "after {MAX_ROUNDS} rounds {inside} of {} samples are inside ({needed} requested)",
            points.len()
        ));
    }
    let cells = cell_bounds(&space, &centre, &width);
    let seeds = sample_rows
        .iter()
        .zip(&us)
        .zip(&residual)
        .filter(|((row, _), r)| {
            let wi = dot(row, &width);
            wi > 0.0 && wi - r.powi(2) >= 0.0
        })
        .map(|((_, u), _)| *u)
        .collect();
    Ok(SampleSolid {
        frame,
        space,
        centre,
        width,
        cells,
        seeds,
        report,
        bounds: OnceLock::new(),
    })
}

fn validate(points: &[DVec3], opts: &SampleSolidOptions) -> Result<(), SampleSolidError> {
    if points.is_empty() {
        return Err(SampleSolidError::NoSamples);
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(SampleSolidError::NonFinite { index });
    }
    if !(opts.margin > 0.0 && opts.margin.is_finite()) {
        return Err(SampleSolidError::Margin(opts.margin));
    }
    if !(opts.coverage > 0.0 && opts.coverage <= 1.0) {
        return Err(SampleSolidError::Coverage(opts.coverage));
    }
    if !(2..=3).contains(&opts.degree) {
        return Err(SampleSolidError::Degree(opts.degree));
    }
    if opts.max_knots == 0 {
        return Err(SampleSolidError::MaxKnots);
    }
    Ok(())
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

/// Quadrature nodes of the smoothing term: a grid at h/[`NODES_PER_SPACING`] over the triangulation's bounds.
fn smoothing_nodes(space: &DmsSpace, h: f64) -> Vec<DVec2> {
    let (min, max) = space.vertices().iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), v| (a.min(*v), b.max(*v)),
    );
    let g = h / NODES_PER_SPACING;
    let n = ((max - min) / g).ceil();
    let (nx, ny) = (n.x as usize + 1, n.y as usize + 1);
    (0..ny)
        .flat_map(|j| (0..nx).map(move |i| min + DVec2::new(i as f64, j as f64) * g))
        .collect()
}

/// Thin-plate rows (f_xx, √2 f_xy, f_yy) and weak membrane rows (f_x, f_y) at every node,
/// all with target 0. Returns how many rows were added.
fn add_smoothing(ls: &mut LeastSquares, rows: &[Vec<BasisSample>], weight: f64, h: f64) -> usize {
    let before = ls.rows();
    let membrane = weight * MEMBRANE / (h * h);
    for row in rows {
        let r = std::f64::consts::SQRT_2;
        ls.add_row(row.iter().map(|b| (b.index, b.hessian.x_axis.x)), weight);
        ls.add_row(
            row.iter().map(|b| (b.index, r * b.hessian.y_axis.x)),
            weight,
        );
        ls.add_row(row.iter().map(|b| (b.index, b.hessian.y_axis.y)), weight);
        ls.add_row(row.iter().map(|b| (b.index, b.gradient.x)), membrane);
        ls.add_row(row.iter().map(|b| (b.index, b.gradient.y)), membrane);
    }
    ls.rows() - before
}

/// Where each basis function lives (its triangle's centroid), for the solver's ordering.
fn basis_positions(space: &DmsSpace) -> Vec<[f64; 2]> {
    let v = space.vertices();
    (0..space.len())
        .map(|k| {
            let t = space.triangles()[space.basis_id(k).0];
            let c = (v[t[0] as usize] + v[t[1] as usize] + v[t[2] as usize]) / 3.0;
            [c.x, c.y]
        })
        .collect()
}

/// The normal matrix with a tiny ridge, factored; returns the solver and the ridge weight.
fn prepare(
    ls: &LeastSquares,
    positions: &[[f64; 2]],
) -> Result<(SpdSolver, f64), SampleSolidError> {
    let mut a = ls.normal_matrix();
    let diag = a.diagonal();
    let ridge = RIDGE * diag.iter().sum::<f64>() / diag.len().max(1) as f64;
    let ridge = if ridge > 0.0 { ridge } else { 1.0 };
    a.add_diagonal(&vec![ridge; diag.len()]);
    Ok((SpdSolver::new(&a, positions)?, ridge))
}

fn solve(
    solver: &SpdSolver,
    ls: &LeastSquares,
    targets: &[f64],
    ridge: f64,
    reference: f64,
) -> Vec<f64> {
    let mut b = ls.normal_rhs(targets);
    b.iter_mut().for_each(|x| *x += ridge * reference);
    solver.solve(&b)
}

/// Per support cell: W ≤ max of W's coefficients over the basis touching it (N ≥ 0, ΣN ≤ 1),
/// and c within [min(0, c_min), max(0, c_max)], so the solid's s lies in the bounds.
fn cell_bounds(space: &DmsSpace, centre: &[f64], width: &[f64]) -> Vec<CellBound> {
    let g = space.grid();
    let b = space.per_triangle();
    let mut out = Vec::with_capacity(g.nx * g.ny);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let (mut w_max, mut c_min, mut c_max) = (f64::NEG_INFINITY, 0.0f64, 0.0f64);
            for &t in g.triangles(i, j) {
                for k in t as usize * b..(t as usize + 1) * b {
                    w_max = w_max.max(width[k]);
                    c_min = c_min.min(centre[k]);
                    c_max = c_max.max(centre[k]);
                }
            }
            // Rounding in the sums of a DMS function stays well inside this slack.
            let w_max = if w_max > 0.0 {
                w_max * (1.0 + 1e-9)
            } else {
                w_max
            };
            let r = w_max.max(0.0).sqrt();
            out.push(CellBound {
                w_max,
                s_min: c_min - r - 1e-12,
                s_max: c_max + r + 1e-12,
            });
        }
    }
    out
}
