//! The least-squares system of one cluster's fit (DESIGN.md §4): rows over the free
//! coefficients with their fixed parts, shared by c and W, and its factorization.

use glam::DVec2;
use rayon::prelude::*;

use super::SampleSolidError;
use crate::spline::dms::{BasisSample, DmsSpace};
use crate::spline::lsq::{LeastSquares, SpdSolver};
use crate::spline::simplex::SimplexScratch;

/// Tikhonov weight towards a reference value, relative to the mean diagonal.
const RIDGE: f64 = 1e-9;

/// The least squares over the free coefficients, shared by c and W (one normal matrix, one
/// factorization), with each row's part on fixed coefficients kept for each: Σ aₖ·Lₖ over
/// the fixed k for c (fixed at the centre estimate, see [`CentreEstimate`]) and Σ aₖ for W (fixed at
/// −δ², a constant), moved to the targets' side when solving.
pub(super) struct Rows {
    pub(super) ls: LeastSquares,
    pub(super) fixed_centre: Vec<f64>,
    pub(super) fixed_width: Vec<f64>,
}

impl Rows {
    pub(super) fn new(unknowns: usize) -> Rows {
        Rows {
            ls: LeastSquares::new(unknowns),
            fixed_centre: Vec::new(),
            fixed_width: Vec::new(),
        }
    }

    pub(super) fn len(&self) -> usize {
        self.fixed_width.len()
    }

    /// Adds the row Σ aₖ xₖ (`entries` (k, aₖ) over every basis function) with `weight`.
    pub(super) fn add(
        &mut self,
        entries: impl Iterator<Item = (u32, f64)>,
        fix: &Fixing,
        weight: f64,
    ) {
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
pub(super) struct Fixing {
    /// Per basis function: its unknown's index, or [`FIXED`].
    pub(super) free: Vec<u32>,
    /// c's fixed values: the centre estimate at each function's blossom arguments' mean.
    pub(super) centre: Vec<f64>,
    /// W's fixed value, −δ².
    pub(super) width: f64,
}

impl Fixing {
    /// Every coefficient: the free ones solved, the others fixed.
    pub(super) fn expand(&self, solved: &[f64], fixed: impl Fn(usize) -> f64) -> Vec<f64> {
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

/// A basis function whose coefficient is fixed.
pub(super) const FIXED: u32 = u32::MAX;

pub(super) fn dot(row: &[BasisSample], x: &[f64]) -> f64 {
    row.iter().map(|b| b.value * x[b.index as usize]).sum()
}

/// The basis at each point (with Hessians if asked), in parallel.
pub(super) fn basis_rows(
    space: &DmsSpace,
    points: &[DVec2],
    hessian: bool,
) -> Vec<Vec<BasisSample>> {
    points
        .par_iter()
        .map_init(SimplexScratch::default, |s, &u| {
            let mut out = Vec::new();
            space.basis_at(u, hessian, s, &mut out);
            out
        })
        .collect()
}

/// Where each unknown lives (the centroid of a triangle of one of its functions), for the
/// solver's ordering.
pub(super) fn basis_positions(space: &DmsSpace, free: &[u32], n_free: usize) -> Vec<[f64; 2]> {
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
pub(super) fn prepare(
    ls: &LeastSquares,
    positions: &[[f64; 2]],
) -> Result<Solver, SampleSolidError> {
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
pub(super) struct Solver {
    spd: SpdSolver,
    ridge: f64,
}

impl Solver {
    pub(super) fn factor_nonzeros(&self) -> usize {
        self.spd.factor_nonzeros()
    }

    /// The free coefficients for `targets`, less each row's `fixed` part times `scale`; the
    /// ridge pulls unknown i towards `reference[i]`.
    pub(super) fn solve(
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
