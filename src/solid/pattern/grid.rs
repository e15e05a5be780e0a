//! Uniform parameter grids over a pattern surface: the mesh of one grid, watertight by
//! construction, and its chordal error measured on the exact surface.
//!
//! A grid has `nu` columns around (u = i/nu, periodic: column `nu` *is* column 0, by index)
//! and `nv` rows along (v = j/nv). Rows 0 and `nv` are the poles, one vertex each, joined to
//! their neighbouring row by a fan of triangles (no zero-area quads). Inner cells are split
//! along their shorter diagonal. Vertex numbering: pole 0, then rows 1..nv−1 (nu each), then
//! pole 1.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::solid::TriangleMesh;
use crate::spline::tensor::TensorSurface;

/// Lattice subdivisions per cell side at which the error is measured (even, so edge
/// midpoints are lattice points, and a multiple of 3, so cell centroids of each triangle
/// half lie on it).
const LATTICE: usize = 6;

/// A uniform parameter grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Grid {
    pub nu: usize,
    pub nv: usize,
}

/// The deviation between a grid's mesh and the exact surface, in prism units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GridError {
    /// Largest distance between a mesh point and a point of the surface, over a
    /// [`LATTICE`]² lattice in every cell: an upper bound of the chordal error at those
    /// points. The surface point is the one of the same parameter, or, where that is farther
    /// than the threshold asked for, the foot of two Gauss–Newton steps from it (parameter
    /// shear is not distance).
    pub max: f64,
    /// The largest of that at midpoints of edges along u (says whether to refine around).
    pub along_u: f64,
    /// The same at midpoints of edges along v.
    pub along_v: f64,
}

/// Grid positions of a surface with the cell diagonals chosen.
pub struct GridPositions {
    pub grid: Grid,
    /// Row-major over rows 0..=nv, nu entries each; pole rows hold the pole nu times.
    pub points: Vec<DVec3>,
    /// Per inner cell (row-major over rows 1..nv−1 of cells): true when split along the
    /// (i, j)–(i+1, j+1) diagonal, false along (i+1, j)–(i, j+1).
    pub main_diagonal: Vec<bool>,
}

impl Grid {
    pub fn vertex_count(&self) -> usize {
        2 + (self.nv - 1) * self.nu
    }

    pub fn triangle_count(&self) -> usize {
        2 * self.nu * (self.nv - 1)
    }

    /// Vertex index of grid point (i, j); i wraps, the pole rows collapse to one vertex.
    pub fn vertex(&self, i: usize, j: usize) -> u32 {
        if j == 0 {
            0
        } else if j == self.nv {
            (self.vertex_count() - 1) as u32
        } else {
            (1 + (j - 1) * self.nu + i % self.nu) as u32
        }
    }

    pub fn u(&self, i: usize) -> f64 {
        i as f64 / self.nu as f64
    }

    pub fn v(&self, j: usize) -> f64 {
        j as f64 / self.nv as f64
    }
}

impl GridPositions {
    /// Evaluates the surface at the grid points (poles exactly at their control points).
    pub fn new(surface: &TensorSurface, poles: [DVec3; 2], grid: Grid) -> GridPositions {
        let us: Vec<f64> = (0..grid.nu).map(|i| grid.u(i)).collect();
        let vs: Vec<f64> = (0..=grid.nv).map(|j| grid.v(j)).collect();
        let mut points = surface.eval_grid(&us, &vs);
        points[..grid.nu].fill(poles[0]);
        points[grid.nv * grid.nu..].fill(poles[1]);
        let mut g = GridPositions {
            grid,
            points,
            main_diagonal: Vec::new(),
        };
        g.main_diagonal = (1..grid.nv.saturating_sub(1))
            .flat_map(|j| (0..grid.nu).map(move |i| (i, j)))
            .map(|(i, j)| {
                let main = g.at(i, j).distance_squared(g.at(i + 1, j + 1));
                let anti = g.at(i + 1, j).distance_squared(g.at(i, j + 1));
                main <= anti
            })
            .collect();
        g
    }

    /// Position of grid point (i, j), i wrapping.
    pub fn at(&self, i: usize, j: usize) -> DVec3 {
        self.points[j * self.grid.nu + i % self.grid.nu]
    }

    fn main_diagonal(&self, i: usize, j: usize) -> bool {
        self.main_diagonal[(j - 1) * self.grid.nu + i]
    }

    /// The mesh point at local parameter (α, β) ∈ [0, 1]² of cell (i, j): the cell's
    /// triangles as a map of the parameter square (the pole fans as collapsed quads).
    pub fn mesh_point(&self, i: usize, j: usize, a: f64, b: f64) -> DVec3 {
        let (p00, p10) = (self.at(i, j), self.at(i + 1, j));
        let (p01, p11) = (self.at(i, j + 1), self.at(i + 1, j + 1));
        if j == 0 {
            return p00 * (1.0 - b) + (p01 * (1.0 - a) + p11 * a) * b;
        }
        if j + 1 == self.grid.nv {
            return (p00 * (1.0 - a) + p10 * a) * (1.0 - b) + p01 * b;
        }
        if self.main_diagonal(i, j) {
            if a >= b {
                p00 + (p10 - p00) * a + (p11 - p10) * b
            } else {
                p00 + (p01 - p00) * b + (p11 - p01) * a
            }
        } else if a + b <= 1.0 {
            p00 + (p10 - p00) * a + (p01 - p00) * b
        } else {
            p11 + (p01 - p11) * (1.0 - a) + (p10 - p11) * (1.0 - b)
        }
    }

    /// Triangles (counter-clockwise in (u, v), hence outward for an outward surface) and,
    /// per triangle, the parameters of its corners (u unwrapped: the seam side uses u = 1;
    /// a pole corner takes the middle u of the triangle's other two).
    pub fn triangles(&self) -> (Vec<[u32; 3]>, Vec<[DVec2; 3]>) {
        let g = self.grid;
        let mut tris = Vec::with_capacity(g.triangle_count());
        let mut params = Vec::with_capacity(g.triangle_count());
        let uv = |i: usize, j: usize| DVec2::new(g.u(i), g.v(j));
        let mid = |i: usize, j: usize| DVec2::new(g.u(i) + 0.5 / g.nu as f64, g.v(j));
        for j in 0..g.nv {
            for i in 0..g.nu {
                let (v00, v10) = (g.vertex(i, j), g.vertex(i + 1, j));
                let (v01, v11) = (g.vertex(i, j + 1), g.vertex(i + 1, j + 1));
                if j == 0 {
                    tris.push([v00, v11, v01]);
                    params.push([mid(i, 0), uv(i + 1, 1), uv(i, 1)]);
                } else if j + 1 == g.nv {
                    tris.push([v00, v10, v01]);
                    params.push([uv(i, j), uv(i + 1, j), mid(i, j + 1)]);
                } else if self.main_diagonal(i, j) {
                    tris.push([v00, v10, v11]);
                    tris.push([v00, v11, v01]);
                    params.push([uv(i, j), uv(i + 1, j), uv(i + 1, j + 1)]);
                    params.push([uv(i, j), uv(i + 1, j + 1), uv(i, j + 1)]);
                } else {
                    tris.push([v00, v10, v01]);
                    tris.push([v10, v11, v01]);
                    params.push([uv(i, j), uv(i + 1, j), uv(i, j + 1)]);
                    params.push([uv(i + 1, j), uv(i + 1, j + 1), uv(i, j + 1)]);
                }
            }
        }
        (tris, params)
    }

    /// The mesh's vertex positions in vertex order.
    pub fn vertices(&self) -> Vec<DVec3> {
        let g = self.grid;
        let mut v = Vec::with_capacity(g.vertex_count());
        v.push(self.points[0]);
        v.extend_from_slice(&self.points[g.nu..g.nv * g.nu]);
        v.push(self.points[g.nv * g.nu]);
        v
    }

    /// The mesh of this grid with normals: from ∂S/∂u × ∂S/∂v at inner vertices, the given
    /// limit normals at the poles; where the surface is singular (a zero cross product), the
    /// area-weighted normal of the faces around the vertex.
    pub fn mesh(&self, surface: &TensorSurface, pole_normals: [Option<DVec3>; 2]) -> TriangleMesh {
        let g = self.grid;
        let (triangles, _) = self.triangles();
        let positions = self.vertices();
        let us: Vec<f64> = (0..g.nu).map(|i| g.u(i)).collect();
        let tu = surface.u_basis().table(&us, 1);
        let mut normals = vec![DVec3::ZERO; positions.len()];
        normals[1..positions.len() - 1]
            .par_chunks_mut(g.nu)
            .enumerate()
            .for_each(|(r, out)| {
                let bv = surface.v_basis().eval(g.v(r + 1), 1);
                let (mut row, mut row_dv) = (Vec::new(), Vec::new());
                surface.row_curve(&bv, 0, &mut row);
                surface.row_curve(&bv, 1, &mut row_dv);
                for (o, bu) in out.iter_mut().zip(&tu) {
                    let du = surface.finish(&row, bu, 1);
                    let dv = surface.finish(&row_dv, bu, 0);
                    *o = du.cross(dv).normalize_or_zero();
                }
            });
        normals[0] = pole_normals[0].unwrap_or(DVec3::ZERO);
        *normals.last_mut().expect("two poles") = pole_normals[1].unwrap_or(DVec3::ZERO);
        if normals.contains(&DVec3::ZERO) {
            let mut face = vec![DVec3::ZERO; positions.len()];
            for t in &triangles {
                let [a, b, c] = t.map(|k| positions[k as usize]);
                let n = (b - a).cross(c - a);
                for &k in t {
                    face[k as usize] += n;
                }
            }
            for (n, f) in normals.iter_mut().zip(face) {
                if *n == DVec3::ZERO {
                    *n = f.normalize_or(DVec3::Z);
                }
            }
        }
        TriangleMesh {
            positions,
            normals,
            triangles,
        }
    }

    /// The deviation of this grid's mesh from the exact surface, on a lattice of
    /// [`LATTICE`]² points per cell, evaluated row by row through precomputed bases;
    /// distances above `threshold` are tightened by projecting onto the surface.
    ///
    /// Unless `full`, a row stops projecting once it has a point that stays above the
    /// threshold (the grid fails anyway; `max` is then only known to exceed it), except at
    /// edge midpoints, which steer the refinement.
    pub fn error(&self, surface: &TensorSurface, threshold: f64, full: bool) -> GridError {
        let g = self.grid;
        let k = LATTICE;
        let us: Vec<f64> = (0..g.nu * k)
            .map(|s| s as f64 / (g.nu * k) as f64)
            .collect();
        let tu = surface.u_basis().table(&us, 1);
        (0..g.nv)
            .into_par_iter()
            .map(|j| {
                let mut e = GridError::default();
                let (mut row, mut row_dv) = (Vec::new(), Vec::new());
                let mut failed = false;
                for b in 0..=k {
                    let v = (j * k + b) as f64 / (g.nv * k) as f64;
                    let bv = surface.v_basis().eval(v, 1);
                    surface.row_curve(&bv, 0, &mut row);
                    surface.row_curve(&bv, 1, &mut row_dv);
                    let beta = b as f64 / k as f64;
                    for (s, bu) in tu.iter().enumerate() {
                        let exact = surface.finish(&row, bu, 0);
                        let (i, a) = (s / k, s % k);
                        let m = self.mesh_point(i, j, a as f64 / k as f64, beta);
                        let mut d = exact.distance(m);
                        let (mid_u, mid_v) = (b == 0 && 2 * a == k, a == 0 && 2 * b == k);
                        if d > threshold && (full || !failed || mid_u || mid_v) {
                            // One Gauss–Newton step from the tables' derivatives, then the
                            // full projection only if that is not enough.
                            let du = surface.finish(&row, bu, 1);
                            let dv = surface.finish(&row_dv, bu, 0);
                            if let Some((su, sv)) = foot_step(m - exact, du, dv) {
                                let q = surface.eval(us[s] + su, (v + sv).clamp(0.0, 1.0));
                                d = d.min(q.distance(m));
                            }
                            if d > threshold {
                                d = d.min(project(surface, m, us[s], v));
                            }
                            failed |= d > threshold;
                        }
                        e.max = e.max.max(d);
                        if mid_u {
                            e.along_u = e.along_u.max(d);
                        }
                        if mid_v {
                            e.along_v = e.along_v.max(d);
                        }
                    }
                }
                e
            })
            .reduce(GridError::default, |x, y| GridError {
                max: x.max.max(y.max),
                along_u: x.along_u.max(y.along_u),
                along_v: x.along_v.max(y.along_v),
            })
    }
}

/// The distance from `m` to the surface point reached by two Gauss–Newton steps from the
/// parameter (u, v) (a true surface point, so still an upper bound of the distance).
fn project(surface: &TensorSurface, m: DVec3, mut u: f64, mut v: f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let s = surface.eval_derivs(u, v);
        let r = m - s.position;
        best = best.min(r.length());
        let Some((su, sv)) = foot_step(r, s.du, s.dv) else {
            break;
        };
        u += su;
        v = (v + sv).clamp(0.0, 1.0);
    }
    best
}

/// The parameter step that removes the tangential part of the residual `r` (least squares
/// on the tangent plane spanned by `du`, `dv`); `None` where they are degenerate.
fn foot_step(r: DVec3, du: DVec3, dv: DVec3) -> Option<(f64, f64)> {
    let (a, b, c) = (du.dot(du), du.dot(dv), dv.dot(dv));
    let det = a * c - b * b;
    if det.is_nan() || det <= 1e-300 * (a * c).max(1e-300) {
        return None;
    }
    let (ru, rv) = (du.dot(r), dv.dot(r));
    Some(((c * ru - b * rv) / det, (a * rv - b * ru) / det))
}
