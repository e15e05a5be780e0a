//! Sample solids (DESIGN.md §4): scattered samples made into the closed solid
//! {(u, s) : (s − c(u))² ≤ W(u)} over a domain plane, with c (the centre) and W (the squared
//! half-width) DMS splines fitted by regularized least squares.
//!
//! The surface is F(u, s) = W(u) − (s − c(u))² = 0: two sheets s = c ± √W meeting on the rim
//! W = 0, where the surface turns vertical. Inside means F ≥ 0 with W > 0 (the second
//! condition only removes the plane s = c where W vanishes identically, far from the data).
//!
//! # Guarantees
//! - [`SampleSolid::tessellate`] gives a closed, outward mesh ([`TriangleMesh::check`] holds)
//!   whose chordal error is measured on the exact surface; rim vertices lie on W = 0 and are
//!   shared by both sheets; normals come from ∇F.
//! - [`SampleSolid::crossings`] finds the ray's crossings of the exact surface to 1e-9.
//! - Building never panics: degenerate sample sets give a small solid or a named error.

mod continuity;
mod domain;
mod fit;
mod mesh;
mod probe;
mod rays;

use std::cell::RefCell;
use std::sync::OnceLock;

use glam::{DVec2, DVec3};

use super::{Aabb, Surface, Tessellation, TriangleMesh};
use crate::spline::dms::{DmsError, DmsScratch, DmsSpace};
use crate::spline::lsq::NotPositiveDefinite;

pub use domain::{Domain, DomainFrame};

/// Default margin δ in prism units.
pub const DEFAULT_MARGIN: f64 = 0.01;
/// Default cap on the number of data knots.
pub const DEFAULT_MAX_KNOTS: usize = 400;

/// Chordal error of the tessellation whose bounds, grown by twice its error, are the
/// solid's: coarse, since the bounds come before any view's level (a finer one cost a full
/// tessellation before the first frame).
const BOUNDS_ERROR: f64 = 5e-3;

/// How a sample solid is built. Every field has a documented unit and default.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSolidOptions {
    /// Domain plane. Default [`Domain::PrincipalAxes`].
    pub domain: Domain,
    /// Margin δ, prism units: the solid's half-thickness at a lone sample and the depth W
    /// reaches (−δ²) away from the data. Default [`DEFAULT_MARGIN`] (0.01). The knot spacing
    /// is at least 5δ.
    pub margin: f64,
    /// Fraction of the samples (0 < f ≤ 1) the solid must contain. Default 1.0.
    pub coverage: f64,
    /// Spline degree, 2 (default) or 3.
    pub degree: usize,
    /// Most data knots after thinning (ghost knots come on top). Default
    /// [`DEFAULT_MAX_KNOTS`] (400).
    pub max_knots: usize,
}

impl Default for SampleSolidOptions {
    fn default() -> Self {
        SampleSolidOptions {
            domain: Domain::PrincipalAxes,
            margin: DEFAULT_MARGIN,
            coverage: 1.0,
            degree: 2,
            max_knots: DEFAULT_MAX_KNOTS,
        }
    }
}

/// Why no sample solid could be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleSolidError {
    #[error("no samples: a sample solid needs at least one point")]
    NoSamples,
    #[error("sample {index} has a coordinate that is not finite")]
    NonFinite { index: usize },
    #[error("margin must be a positive number of prism units, not {0}")]
    Margin(f64),
    #[error("coverage must be in (0, 1], not {0}")]
    Coverage(f64),
    #[error("degree must be 2 or 3, not {0}")]
    Degree(usize),
    #[error("max_knots must be at least 1")]
    MaxKnots,
    /// The cause is the source, not repeated in this message.
    #[error("the spline space could not be made")]
    Spline(#[from] DmsError),
    /// The cause is the source, not repeated in this message.
    #[error("the least-squares system could not be solved")]
    Solve(#[from] NotPositiveDefinite),
}

/// What building did: figures and warnings for the user.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    pub samples: usize,
    /// Data knots after thinning, and ghost knots around them.
    pub knots: usize,
    pub ghost_knots: usize,
    /// Knot spacing h in prism units (thinning radius).
    pub spacing: f64,
    pub triangles: usize,
    pub basis_functions: usize,
    /// Rounds of the coverage iteration (fits of W).
    pub rounds: usize,
    /// Samples inside the final solid, and their fraction.
    pub inside: usize,
    pub fraction_inside: f64,
    /// Non-zeros of the Cholesky factors of the systems for c and W.
    pub factor_nonzeros: [usize; 2],
    /// Human-readable warnings: moved knots, unmet coverage, …
    pub warnings: Vec<String>,
}

/// The exact fields at a domain point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Field {
    pub w: f64,
    pub grad_w: DVec2,
    pub c: f64,
    pub grad_c: DVec2,
}

impl Field {
    /// F(u, s) = W − (s − c)².
    pub fn f(&self, s: f64) -> f64 {
        self.w - (s - self.c).powi(2)
    }

    /// ∇F = (∇W + 2(s − c)∇c, −2(s − c)) in domain coordinates.
    pub fn grad_f(&self, s: f64) -> (DVec2, f64) {
        let r = s - self.c;
        (self.grad_w + 2.0 * r * self.grad_c, -2.0 * r)
    }
}

/// Per support cell: bounds of the fields from the convex-hull property of the basis
/// (N ≥ 0, ΣN ≤ 1), used to skip empty space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CellBound {
    /// W ≤ `w_max` in the cell; the cell is certainly outside when it is ≤ 0.
    pub w_max: f64,
    /// The solid's s-range over the cell lies in [s_min, s_max].
    pub s_min: f64,
    pub s_max: f64,
}

impl CellBound {
    pub fn active(&self) -> bool {
        self.w_max > 0.0
    }
}

/// A closed solid around scattered samples.
pub struct SampleSolid {
    frame: DomainFrame,
    space: DmsSpace,
    /// DMS coefficients of c and W.
    centre: Vec<f64>,
    width: Vec<f64>,
    cells: Vec<CellBound>,
    /// Domain points of the samples inside the solid: the tessellation finds the solid
    /// around each, however small.
    seeds: Vec<DVec2>,
    report: BuildReport,
    bounds: OnceLock<Aabb>,
}

thread_local! {
    static SCRATCH: RefCell<DmsScratch> = RefCell::new(DmsScratch::default());
}

impl SampleSolid {
    /// Builds the solid around `points` (prism coordinates).
    pub fn build(
        points: &[DVec3],
        opts: &SampleSolidOptions,
    ) -> Result<SampleSolid, SampleSolidError> {
        fit::build(points, opts)
    }

    pub fn report(&self) -> &BuildReport {
        &self.report
    }

    pub fn frame(&self) -> &DomainFrame {
        &self.frame
    }

    pub fn space(&self) -> &DmsSpace {
        &self.space
    }

    /// c and W at domain point u (values and gradients).
    pub(crate) fn field(&self, u: DVec2) -> Field {
        SCRATCH.with(|s| {
            let [(c, grad_c), (w, grad_w)] =
                self.space
                    .evaluate(u, [&self.centre, &self.width], &mut s.borrow_mut());
            Field {
                w,
                grad_w,
                c,
                grad_c,
            }
        })
    }

    /// Fields at many domain points (the batch evaluator).
    pub(crate) fn fields(&self, points: &[DVec2]) -> Vec<Field> {
        self.space
            .evaluate_many(points, [&self.centre, &self.width])
            .into_iter()
            .map(|[(c, grad_c), (w, grad_w)]| Field {
                w,
                grad_w,
                c,
                grad_c,
            })
            .collect()
    }

    /// Centre c(u) and squared half-width W(u) at domain point u.
    pub fn centre_and_width(&self, u: DVec2) -> (f64, f64) {
        let f = self.field(u);
        (f.c, f.w)
    }

    /// F(p) = W(u) − (s − c(u))² at a prism point (positive inside).
    pub fn implicit(&self, p: DVec3) -> f64 {
        let (u, s) = self.frame.to_domain(p);
        self.field(u).f(s)
    }

    /// The bound of support cell (i, j), or `None` outside the grid.
    pub(crate) fn cell_bound(&self, i: usize, j: usize) -> Option<&CellBound> {
        let g = self.space.grid();
        (i < g.nx && j < g.ny).then(|| &self.cells[j * g.nx + i])
    }
}

impl Surface for SampleSolid {
    fn tessellate(&self, max_error: f64) -> Tessellation {
        mesh::tessellate(self, max_error)
    }

    fn contains(&self, p: DVec3) -> bool {
        let (u, s) = self.frame.to_domain(p);
        let f = self.field(u);
        f.w > 0.0 && f.f(s) >= 0.0
    }

    fn bounds(&self) -> Aabb {
        *self.bounds.get_or_init(|| {
            let t = self.tessellate(BOUNDS_ERROR);
            let b = t.mesh.bounds();
            let grow = DVec3::splat(2.0 * t.chordal_error + 1e-9);
            if b.is_empty() {
                b
            } else {
                Aabb {
                    min: b.min - grow,
                    max: b.max + grow,
                }
            }
        })
    }

    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        rays::crossings(self, origin, direction)
    }
}

/// The empty mesh result (a solid with nothing inside at this resolution).
fn empty_tessellation() -> Tessellation {
    Tessellation {
        mesh: TriangleMesh::default(),
        chordal_error: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapped_error_is_the_source_and_not_repeated() {
        let inner = NotPositiveDefinite {
            unknown: 3,
            pivot: -1.0,
        };
        let chain = format!(
            "{:#}",
            anyhow::Error::from(SampleSolidError::from(inner.clone()))
        );
        assert_eq!(
            chain,
            format!("the least-squares system could not be solved: {inner}")
        );
    }
}
