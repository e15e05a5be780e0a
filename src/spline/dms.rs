//! DMS B-splines over a Delaunay triangulation (DESIGN.md §4).
//!
//! For a triangle I = (i₀, i₁, i₂) (counter-clockwise) and a multi-index |β| = n, the knot set
//! V_β^I = {tᵢ₀,₀..β₀} ∪ {tᵢ₁,₀..β₁} ∪ {tᵢ₂,₀..β₂} gives the normalized basis function
//! N_β^I(u) = |d(tᵢ₀,β₀, tᵢ₁,β₁, tᵢ₂,β₂)| · M(u|V_β^I). A DMS function is Σ_I Σ_β c_β,I N_β^I.
//! Where the knot clouds are valid (see [`super::knots`]) the N_β^I are non-negative, sum to one
//! and reproduce every polynomial of degree n with blossom coefficients
//! c_β,I = f(tᵢ₀,₀..β₀−1, tᵢ₁,₀..β₁−1, tᵢ₂,₀..β₂−1) ([`DmsSpace::blossom_arguments`]).
//!
//! Basis function `t · B + b` is triangle t with the b-th multi-index of [`multi_indices`]
//! (B = (n+1)(n+2)/2 per triangle).
//!
//! All β sets of one triangle are subsets of the union of its three clouds (3(n+1) knots), so
//! one [`KnotFrame`] per triangle holds the point-independent data and one memo per point and
//! triangle shares every sub-result of the recurrence among the β.

use glam::{DMat2, DVec2};
use rayon::prelude::*;
use spade::{DelaunayTriangulation, Point2, Triangulation};

use super::knots::{KnotClouds, KnotError, MovedKnots};
use super::simplex::{KnotFrame, SimplexScratch, MAX_KNOTS};

/// The multi-indices β with |β| = n, in basis order: β₀ ascending, then β₁ ascending.
pub fn multi_indices(n: usize) -> Vec<[usize; 3]> {
    let mut out = Vec::with_capacity((n + 1) * (n + 2) / 2);
    for b0 in 0..=n {
        for b1 in 0..=(n - b0) {
            out.push([b0, b1, n - b0 - b1]);
        }
    }
    out
}

/// Why a DMS space could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DmsError {
    #[error("degree {0} is not supported (1 to 3)")]
    Degree(usize),
    #[error("vertex {index} is not a finite point the triangulation accepts")]
    BadVertex { index: usize },
    #[error("{given} vertices but only {distinct} distinct ones; merge duplicates first")]
    DuplicateVertices { given: usize, distinct: usize },
    #[error("the vertices are collinear or fewer than three: there is no triangle")]
    NoTriangle,
    #[error(transparent)]
    Knots(#[from] KnotError),
}

/// One value of one basis function at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasisSample {
    pub index: u32,
    pub value: f64,
    pub gradient: DVec2,
    /// Zero unless asked for.
    pub hessian: DMat2,
}

/// Point-independent data of one triangle's basis functions.
#[derive(Debug, Clone)]
struct TriangleFrame {
    /// Compiled for V_β^I per β, as masks over the frame's knots (cloud s, index j ↦ bit
    /// s(n+1)+j).
    frame: KnotFrame,
    /// |d(tᵢ₀,β₀, tᵢ₁,β₁, tᵢ₂,β₂)| per β.
    normalization: Vec<f64>,
    /// Bounds of the three clouds: every N_β^I vanishes outside.
    min: DVec2,
    max: DVec2,
}

/// A uniform grid over the knots listing, per cell, the triangles whose supports touch it.
///
/// # Guarantees
/// If a basis function of triangle t is non-zero at u (u in the grid), t is listed in u's cell
/// ([`SupportGrid::cell_of`]). Cells are closed: a triangle touching a cell's boundary is
/// listed in it.
#[derive(Debug, Clone)]
pub struct SupportGrid {
    pub origin: DVec2,
    /// Cell side length (domain units).
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl SupportGrid {
    fn build(frames: &[TriangleFrame], cell: f64) -> SupportGrid {
        let (min, max) = frames.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(a, b), f| (a.min(f.min), b.max(f.max)),
        );
        let origin = min;
        let nx = (((max.x - min.x) / cell).floor() as usize + 1).max(1);
        let ny = (((max.y - min.y) / cell).floor() as usize + 1).max(1);
        let mut grid = SupportGrid {
            origin,
            cell,
            nx,
            ny,
            starts: vec![],
            items: vec![],
        };
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (t, f) in frames.iter().enumerate() {
            let (i0, j0) = grid.clamped_cell(f.min);
            let (i1, j1) = grid.clamped_cell(f.max);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    lists[j * nx + i].push(t as u32);
                }
            }
        }
        grid.starts.push(0);
        for l in lists {
            grid.items.extend(l);
            grid.starts.push(grid.items.len() as u32);
        }
        grid
    }

    fn clamped_cell(&self, p: DVec2) -> (usize, usize) {
        let q = ((p - self.origin) / self.cell).floor();
        (
            (q.x.max(0.0) as usize).min(self.nx - 1),
            (q.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    /// The cell containing u, or `None` outside the grid (where every basis function is 0).
    pub fn cell_of(&self, u: DVec2) -> Option<(usize, usize)> {
        let q = ((u - self.origin) / self.cell).floor();
        if q.x >= 0.0 && q.y >= 0.0 && (q.x as usize) < self.nx && (q.y as usize) < self.ny {
            Some((q.x as usize, q.y as usize))
        } else {
            None
        }
    }

    /// Triangles listed in cell (i, j).
    pub fn triangles(&self, i: usize, j: usize) -> &[u32] {
        let c = j * self.nx + i;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// Lower-left corner of cell (i, j).
    pub fn cell_min(&self, i: usize, j: usize) -> DVec2 {
        self.origin + DVec2::new(i as f64, j as f64) * self.cell
    }
}

/// The space of DMS splines of one degree over one triangulation with its knot clouds.
#[derive(Debug, Clone)]
pub struct DmsSpace {
    degree: usize,
    vertices: Vec<DVec2>,
    triangles: Vec<[u32; 3]>,
    clouds: KnotClouds,
    betas: Vec<[usize; 3]>,
    frames: Vec<TriangleFrame>,
    grid: SupportGrid,
    moved: Vec<MovedKnots>,
}

/// Per-thread working memory for DMS evaluation.
#[derive(Default)]
pub struct DmsScratch {
    simplex: SimplexScratch,
    basis: Vec<BasisSample>,
}

impl DmsSpace {
    /// Delaunay-triangulates `vertices` (spade), places golden-angle clouds of `degree` and
    /// repairs them until the knot conditions hold. `cell` is the support grid's cell size
    /// (domain units; `None`: half the median edge length).
    pub fn new(vertices: Vec<DVec2>, degree: usize, cell: Option<f64>) -> Result<Self, DmsError> {
        let triangles = delaunay(&vertices)?;
        let mut clouds = KnotClouds::golden(&vertices, &triangles, degree);
        let moved = clouds.repair(&vertices, &triangles)?;
        let mut space = Self::with_clouds(vertices, triangles, clouds, cell)?;
        space.moved = moved;
        Ok(space)
    }

    /// A space over a given triangulation and clouds, as they are (no validation).
    pub fn with_clouds(
        vertices: Vec<DVec2>,
        triangles: Vec<[u32; 3]>,
        clouds: KnotClouds,
        cell: Option<f64>,
    ) -> Result<Self, DmsError> {
        let degree = clouds.degree();
        if !(1..=3).contains(&degree) {
            return Err(DmsError::Degree(degree));
        }
        if triangles.is_empty() {
            return Err(DmsError::NoTriangle);
        }
        debug_assert!(3 * (degree + 1) <= MAX_KNOTS);
        let betas = multi_indices(degree);
        // In parallel: compiling the frames is most of a space's making (order kept).
        let frames: Vec<TriangleFrame> = triangles
            .par_iter()
            .map(|t| triangle_frame(&clouds, *t, &betas))
            .collect();
        let cell = cell.filter(|c| *c > 0.0).unwrap_or_else(|| {
            let mut lengths: Vec<f64> = triangles
                .iter()
                .flat_map(|t| (0..3).map(move |e| (t[e], t[(e + 1) % 3])))
                .map(|(a, b)| vertices[a as usize].distance(vertices[b as usize]))
                .collect();
            lengths.sort_by(f64::total_cmp);
            0.5 * lengths[lengths.len() / 2]
        });
        let grid = SupportGrid::build(&frames, cell);
        Ok(DmsSpace {
            degree,
            vertices,
            triangles,
            clouds,
            betas,
            frames,
            grid,
            moved: vec![],
        })
    }

    pub fn degree(&self) -> usize {
        self.degree
    }

    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Counter-clockwise vertex triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    pub fn clouds(&self) -> &KnotClouds {
        &self.clouds
    }

    /// Clouds moved to meet the knot conditions while building (empty when none was).
    pub fn moved_knots(&self) -> &[MovedKnots] {
        &self.moved
    }

    pub fn grid(&self) -> &SupportGrid {
        &self.grid
    }

    /// Basis functions per triangle, (n+1)(n+2)/2.
    pub fn per_triangle(&self) -> usize {
        self.betas.len()
    }

    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.triangles.len() * self.betas.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The box around triangle `t`'s three knot clouds: every basis function of `t` vanishes
    /// outside it.
    pub fn support_bounds(&self, t: usize) -> (DVec2, DVec2) {
        (self.frames[t].min, self.frames[t].max)
    }

    /// Triangle and multi-index of basis function `index`.
    pub fn basis_id(&self, index: usize) -> (usize, [usize; 3]) {
        let b = self.betas.len();
        (index / b, self.betas[index % b])
    }

    /// The n knots whose blossom gives basis function `index`'s coefficient for reproducing a
    /// polynomial: tᵢ₀,₀..β₀−1, tᵢ₁,₀..β₁−1, tᵢ₂,₀..β₂−1.
    pub fn blossom_arguments(&self, index: usize) -> Vec<DVec2> {
        let (t, beta) = self.basis_id(index);
        let tri = self.triangles[t];
        (0..3)
            .flat_map(|s| {
                self.clouds.cloud(tri[s] as usize)[..beta[s]]
                    .iter()
                    .copied()
            })
            .collect()
    }

    /// Every basis function that may be non-zero at `u` (value, gradient and, if asked, the
    /// Hessian), appended to `out` in index order.
    pub fn basis_at(
        &self,
        u: DVec2,
        hessian: bool,
        scratch: &mut SimplexScratch,
        out: &mut Vec<BasisSample>,
    ) {
        let Some((ci, cj)) = self.grid.cell_of(u) else {
            return;
        };
        let b = self.betas.len();
        for &t in self.grid.triangles(ci, cj) {
            let f = &self.frames[t as usize];
            if u.x < f.min.x || u.y < f.min.y || u.x > f.max.x || u.y > f.max.y {
                continue;
            }
            if !f.frame.locate(u, scratch) {
                continue;
            }
            for k in 0..b {
                let (v, g) = f.frame.value_gradient(k, scratch);
                if v == 0.0 && g == DVec2::ZERO {
                    continue;
                }
                let s = f.normalization[k];
                let h = if hessian {
                    f.frame.hessian(k, scratch) * s
                } else {
                    DMat2::ZERO
                };
                out.push(BasisSample {
                    index: t * b as u32 + k as u32,
                    value: v * s,
                    gradient: g * s,
                    hessian: h,
                });
            }
        }
    }

    /// Values and gradients of K DMS functions (coefficient vectors of length [`Self::len`])
    /// at `u`.
    pub fn evaluate<const K: usize>(
        &self,
        u: DVec2,
        coefficients: [&[f64]; K],
        scratch: &mut DmsScratch,
    ) -> [(f64, DVec2); K] {
        let mut basis = std::mem::take(&mut scratch.basis);
        basis.clear();
        self.basis_at(u, false, &mut scratch.simplex, &mut basis);
        let mut out = [(0.0, DVec2::ZERO); K];
        for s in &basis {
            for (o, c) in out.iter_mut().zip(coefficients.iter()) {
                let ck = c[s.index as usize];
                o.0 += ck * s.value;
                o.1 += ck * s.gradient;
            }
        }
        scratch.basis = basis;
        out
    }

    /// The batch evaluator: [`Self::evaluate`] at many points, in parallel, with one scratch
    /// per work chunk (per-triangle data and per-point memos reused). The result does not
    /// depend on the thread count.
    pub fn evaluate_many<const K: usize>(
        &self,
        points: &[DVec2],
        coefficients: [&[f64]; K],
    ) -> Vec<[(f64, DVec2); K]> {
        points
            .par_iter()
            .map_init(DmsScratch::default, |s, &u| {
                self.evaluate(u, coefficients, s)
            })
            .collect()
    }
}

fn triangle_frame(clouds: &KnotClouds, tri: [u32; 3], betas: &[[usize; 3]]) -> TriangleFrame {
    let n = clouds.degree();
    let knots: Vec<DVec2> = tri
        .iter()
        .flat_map(|&i| clouds.cloud(i as usize).iter().copied())
        .collect();
    let masks: Vec<u16> = betas
        .iter()
        .map(|beta| {
            (0..3).fold(0u16, |m, s| {
                m | ((((1u32 << (beta[s] + 1)) - 1) as u16) << (s * (n + 1)))
            })
        })
        .collect();
    let frame = KnotFrame::new(&knots, &masks);
    let normalization = betas
        .iter()
        .map(|beta| {
            frame
                .d(beta[0], (n + 1) + beta[1], 2 * (n + 1) + beta[2])
                .abs()
        })
        .collect();
    let (min, max) = knots.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), &k| (a.min(k), b.max(k)),
    );
    TriangleFrame {
        frame,
        normalization,
        min,
        max,
    }
}

/// Counter-clockwise Delaunay triangles of `vertices` (spade), indices in input order.
pub fn delaunay(vertices: &[DVec2]) -> Result<Vec<[u32; 3]>, DmsError> {
    if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
        return Err(DmsError::BadVertex { index });
    }
    let points: Vec<Point2<f64>> = vertices.iter().map(|v| Point2::new(v.x, v.y)).collect();
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(points)
        .map_err(|_| DmsError::BadVertex { index: 0 })?;
    if dt.num_vertices() < vertices.len() {
        return Err(DmsError::DuplicateVertices {
            given: vertices.len(),
            distinct: dt.num_vertices(),
        });
    }
    let triangles: Vec<[u32; 3]> = dt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect();
    let triangles = peel_hull_slivers(vertices, triangles);
    if triangles.is_empty() {
        return Err(DmsError::NoTriangle);
    }
    Ok(triangles)
}

/// Hull triangles flatter than this (twice the area over the longest edge squared) are peeled.
const HULL_SLIVER: f64 = 1e-9;

/// `triangles` less the slivers on the boundary, peeled until none is left there.
///
/// Points along a straight stretch of the hull (a ghost ring beside a long hull edge) are
/// collinear up to rounding; where one falls a hair inside, the triangulation must fill the
/// hull with a triangle of area ~1e-17 through it, and no knot cloud fits in that (the DMS
/// conditions fail however the clouds are moved). Peeling it changes the domain by that area.
/// Interior slivers are left alone: a Delaunay triangulation has none the hull does not force.
fn peel_hull_slivers(vertices: &[DVec2], mut triangles: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
    let flat = |t: &[u32; 3]| {
        let p = t.map(|i| vertices[i as usize]);
        let longest = (0..3)
            .map(|e| p[e].distance_squared(p[(e + 1) % 3]))
            .fold(0.0, f64::max);
        (p[1] - p[0]).perp_dot(p[2] - p[0]).abs() <= HULL_SLIVER * longest
    };
    loop {
        let mut uses: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
        for t in &triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let on_boundary = |t: &[u32; 3]| {
            (0..3).any(|e| {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                uses[&(a.min(b), a.max(b))] == 1
            })
        };
        let before = triangles.len();
        triangles.retain(|t| !(flat(t) && on_boundary(t)));
        if triangles.len() == before || triangles.is_empty() {
            return triangles;
        }
    }
}
