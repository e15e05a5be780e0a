//! Pattern solids (DESIGN.md §3): closed tensor-product B-spline surfaces, periodic around
//! (u), clamped along (v), with the first and last control rings collapsed to one point each
//! (the poles), so the solid has the topology of a sphere. Its TOML file is
//! [`file`](mod@file); the fit of a pattern to a historical sample set (`prismview
//! fit-pattern`) is [`fit`].

pub mod check;
pub mod file;
pub mod fit;
mod grid;
mod ray;

use std::sync::OnceLock;

use glam::DVec3;

use super::{Aabb, Surface, Tessellation};
use crate::spline::bspline::{Basis, BasisError, KnotKind};
use crate::spline::tensor::TensorSurface;
use grid::{Grid, GridPositions};
use ray::SeedMesh;

/// The finest grid tessellated, in cells (about 4 million triangles); a request finer than
/// it gets this grid, with its measured error reported.
pub const MAX_CELLS: usize = 1 << 21;
/// The seed mesh for ray crossings has a chordal error of this fraction of the control
/// net's diagonal.
const SEED_ERROR: f64 = 1e-3;

/// Why rings of control points do not make a pattern solid. Ring and point indices count
/// from 0 along the pattern (ring 0 is the first pole).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternGeometryError {
    #[error("degree {degree} {direction} is outside 1..=5")]
    Degree {
        direction: &'static str,
        degree: usize,
    },
    #[error("{rings} rings are too few for degree {degree} along the pattern: at least {needed} (the two poles included)")]
    TooFewRings {
        rings: usize,
        degree: usize,
        needed: usize,
    },
    #[error("ring {ring} is a pole and must be one point, not {points}")]
    PoleNotPoint { ring: usize, points: usize },
    #[error("ring {ring} has {points} points, but ring 1 has {expected}: every inner ring needs the same number")]
    RingLength {
        ring: usize,
        points: usize,
        expected: usize,
    },
    #[error(
        "ring {ring} has {points} points, too few for degree {degree} around: at least {needed}"
    )]
    TooFewPoints {
        ring: usize,
        points: usize,
        degree: usize,
        needed: usize,
    },
    #[error("point {point} of ring {ring} is not finite")]
    NonFinite { ring: usize, point: usize },
    /// The net is so large that its volume (or its size cubed) is not a finite double;
    /// `ring` and `point` name the point farthest from the origin.
    #[error("point {point} of ring {ring} is too large: a control net this size has no finite volume in double precision")]
    TooLarge { ring: usize, point: usize },
    #[error("the surface encloses no volume ({volume:e} cubic prism units): its points are flat, collinear or coincident")]
    NoVolume { volume: f64 },
}

/// A closed B-spline pattern solid.
///
/// # Guarantees
/// - `∂S/∂u × ∂S/∂v` points outwards (the rings are reordered at construction if needed);
/// - every tessellation is closed and outward ([`crate::solid::TriangleMesh::check`] holds),
///   with the measured chordal error it reports.
pub struct PatternSolid {
    surface: TensorSurface,
    poles: [DVec3; 2],
    /// Limit normals at the poles; `None` where the surface is singular there.
    pole_normals: [Option<DVec3>; 2],
    seed: OnceLock<SeedMesh>,
}

impl PatternSolid {
    /// A solid from rings of control points along the pattern: `rings[0]` and the last ring
    /// are the poles (one point each); every inner ring has the same number of points around.
    /// `degree` is `[around, along]`.
    pub fn new(
        degree: [usize; 2],
        rings: &[Vec<DVec3>],
    ) -> Result<PatternSolid, PatternGeometryError> {
        let [p, q] = degree;
        for (direction, d) in [("around", p), ("along", q)] {
            if !(1..=5).contains(&d) {
                return Err(PatternGeometryError::Degree {
                    direction,
                    degree: d,
                });
            }
        }
        let needed = (q + 1).max(3);
        if rings.len() < needed {
            return Err(PatternGeometryError::TooFewRings {
                rings: rings.len(),
                degree: q,
                needed,
            });
        }
        let last = rings.len() - 1;
        for ring in [0, last] {
            if rings[ring].len() != 1 {
                return Err(PatternGeometryError::PoleNotPoint {
                    ring,
                    points: rings[ring].len(),
                });
            }
        }
        let m = rings[1].len();
        for (ring, r) in rings.iter().enumerate().take(last).skip(1) {
            if r.len() != m {
                return Err(PatternGeometryError::RingLength {
                    ring,
                    points: r.len(),
                    expected: m,
                });
            }
        }
        let needed = (p + 1).max(3);
        if m < needed {
            return Err(PatternGeometryError::TooFewPoints {
                ring: 1,
                points: m,
                degree: p,
                needed,
            });
        }
        for (ring, r) in rings.iter().enumerate() {
            if let Some(point) = r.iter().position(|x| !x.is_finite()) {
                return Err(PatternGeometryError::NonFinite { ring, point });
            }
        }
        let net: Vec<DVec3> = rings
            .iter()
            .flat_map(|r| (0..m).map(move |i| r[i % r.len()]))
            .collect();
        let bases = |m, n| -> Result<(Basis, Basis), BasisError> {
            Ok((
                Basis::new(KnotKind::Periodic, p, m)?,
                Basis::new(KnotKind::Clamped, q, n)?,
            ))
        };
        let (bu, bv) = bases(m, rings.len()).expect("degrees and counts validated above");
        let surface = TensorSurface::new(bu, bv, net).expect("net size matches");
        let solid = PatternSolid::from_surface(surface, [rings[0][0], rings[last][0]]);
        // Orientation from a coarse mesh's signed volume: reverse the rings if inward.
        let grid = Grid {
            nu: 4 * m,
            nv: 4 * last,
        };
        let coarse = GridPositions::new(&solid.surface, solid.poles, grid);
        let volume = solid.coarse_volume(&coarse);
        let diag = Aabb::from_points(solid.surface.net()).diagonal();
        if !volume.is_finite() || !diag.powi(3).is_finite() {
            let (ring, point) = farthest_point(rings);
            return Err(PatternGeometryError::TooLarge { ring, point });
        }
        // Relative to the net's size, but never below a net a millionth of the prism across:
        // coincident points have size 0, and rounding gives their surface a volume of ~1e-50.
        if volume.abs() <= 1e-9 * diag.max(MIN_NET_SIZE).powi(3) {
            return Err(PatternGeometryError::NoVolume { volume });
        }
        if volume > 0.0 {
            return Ok(solid);
        }
        let reversed = solid
            .surface
            .net()
            .chunks(m)
            .flat_map(|r| r.iter().rev().copied())
            .collect();
        let (bu, bv) = bases(m, rings.len()).expect("validated");
        let surface = TensorSurface::new(bu, bv, reversed).expect("net size matches");
        Ok(PatternSolid::from_surface(surface, solid.poles))
    }

    fn from_surface(surface: TensorSurface, poles: [DVec3; 2]) -> PatternSolid {
        let pole_normals = [0.0, 1.0].map(|v| limit_normal(&surface, v));
        PatternSolid {
            surface,
            poles,
            pole_normals,
            seed: OnceLock::new(),
        }
    }

    fn coarse_volume(&self, g: &GridPositions) -> f64 {
        let (tris, _) = g.triangles();
        let pos = g.vertices();
        let o = self.poles[0];
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| pos[k as usize] - o);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// The spline surface (outward: ∂S/∂u × ∂S/∂v points out).
    pub fn surface(&self) -> &TensorSurface {
        &self.surface
    }

    /// The two poles, S(·, 0) and S(·, 1).
    pub fn poles(&self) -> [DVec3; 2] {
        self.poles
    }

    /// Outward unit normal at (u, v): from the derivatives, or the pole's limit normal.
    pub fn normal(&self, u: f64, v: f64) -> DVec3 {
        let s = self.surface.eval_derivs(u, v);
        let n = s.du.cross(s.dv);
        let pole = if v < 0.5 { 0 } else { 1 };
        // At a pole ∂S/∂u vanishes; its length there is rounding, not geometry.
        if n.length_squared() > 1e-24 * s.dv.length_squared().max(1e-300) {
            n.normalize()
        } else {
            self.pole_normals[pole].unwrap_or(n.normalize_or_zero())
        }
    }

    /// The grid, mesh and measured error of the coarsest grid (doubling from a start twice
    /// as fine as the net) that meets `max_error`, or of the finest allowed.
    fn tessellate_grid(&self, max_error: f64) -> (GridPositions, f64) {
        let m = self.surface.u_basis().count();
        let n = self.surface.v_basis().count();
        let mut grid = Grid {
            nu: 2 * m,
            nv: 2 * (n - 1),
        };
        loop {
            let g = GridPositions::new(&self.surface, self.poles, grid);
            let e = g.error(&self.surface, max_error, false);
            if e.max <= max_error {
                return (g, e.max);
            }
            // Error falls about as the square of the spacing: double one time fewer than
            // that predicts in each direction (coarse grids are not yet in that regime, and
            // overshooting would double the triangles for good), at least once somewhere,
            // then measure again.
            let doublings = |err: f64| {
                let f = (err / max_error).sqrt();
                if f > 1.0 {
                    (f.log2().ceil() as u32).clamp(2, 9) - 1
                } else {
                    0
                }
            };
            let (mut du, mut dv) = (doublings(e.along_u), doublings(e.along_v));
            if du == 0 && dv == 0 {
                (du, dv) = (1, 1);
            }
            let mut next = Grid {
                nu: grid.nu << du,
                nv: grid.nv << dv,
            };
            while next.nu * next.nv > MAX_CELLS && (next.nu > grid.nu || next.nv > grid.nv) {
                if next.nu > grid.nu && (next.nu >= next.nv * 2 || next.nv == grid.nv) {
                    next.nu /= 2;
                } else {
                    next.nv /= 2;
                }
            }
            if next == grid {
                // The finest allowed: measure it all, so its error is reported in full.
                let e = g.error(&self.surface, max_error, true);
                return (g, e.max);
            }
            grid = next;
        }
    }

    fn seed(&self) -> &SeedMesh {
        self.seed.get_or_init(|| {
            let diag = Aabb::from_points(self.surface.net()).diagonal();
            let (g, err) = self.tessellate_grid(SEED_ERROR * diag);
            let mesh = g.mesh(&self.surface, self.pole_normals);
            let (_, params) = g.triangles();
            SeedMesh::new(mesh, params, err)
        })
    }

    fn winding_along(&self, p: DVec3, d: DVec3) -> i32 {
        self.crossings(p, d)
            .iter()
            .map(|&(_, entering)| if entering { -1 } else { 1 })
            .sum()
    }
}

/// The limit of the unit normal at a collapsed ring v ∈ {0, 1}: near it ∂S/∂u ≈ (v − v₀)·∂²S/∂u∂v,
/// so the normal tends to ±∂²S/∂u∂v × ∂S/∂v. Averaged over u (all equal when the surface is
/// tangent-plane continuous at the pole); `None` when it vanishes.
fn limit_normal(surface: &TensorSurface, v: f64) -> Option<DVec3> {
    let sign = if v < 0.5 { 1.0 } else { -1.0 };
    let sum: DVec3 = (0..64)
        .map(|i| {
            let s = surface.eval_derivs(i as f64 / 64.0, v);
            (s.duv.cross(s.dv) * sign).normalize_or_zero()
        })
        .sum();
    let n = sum.normalize_or_zero();
    (n != DVec3::ZERO).then_some(n)
}

/// Ray directions for the inside test, far from the axes and from each other.
const INSIDE_RAYS: [DVec3; 3] = [
    DVec3::new(0.312_771_6, 0.276_212_9, 0.908_775_4),
    DVec3::new(-0.719_035_2, 0.613_240_5, -0.326_947_1),
    DVec3::new(0.563_217_9, -0.771_130_2, -0.296_880_6),
];

impl Surface for PatternSolid {
    fn tessellate(&self, max_error: f64) -> Tessellation {
        let max_error = if max_error > 0.0 { max_error } else { 0.0 };
        let (g, chordal_error) = self.tessellate_grid(max_error);
        Tessellation {
            mesh: g.mesh(&self.surface, self.pole_normals),
            chordal_error,
        }
    }

    /// Exact up to the accuracy of [`Surface::crossings`]: the winding number along a ray
    /// from `p` (crossings leaving minus entering), along three fixed directions. A ray whose
    /// count is neither 0 nor 1 (it grazed the surface where the seed mesh missed a crossing)
    /// does not vote; the majority of the others decides. Points within about 1e-9 of the surface may
    /// go either way.
    fn contains(&self, p: DVec3) -> bool {
        let b = self.bounds();
        if !(p.cmpge(b.min).all() && p.cmple(b.max).all()) {
            return false;
        }
        let (mut inside, mut outside) = (0, 0);
        for d in INSIDE_RAYS {
            match self.winding_along(p, d) {
                0 => outside += 1,
                1 => inside += 1,
                _ => {}
            }
        }
        inside > outside
    }

    /// The seed mesh's bounds grown by its measured chordal error, within the control net's
    /// bounds (the convex-hull property).
    fn bounds(&self) -> Aabb {
        let s = self.seed();
        let m = s.mesh.bounds();
        let pad = DVec3::splat(s.error);
        let net = Aabb::from_points(self.surface.net());
        Aabb {
            min: (m.min - pad).max(net.min),
            max: (m.max + pad).min(net.max),
        }
    }

    /// Seeds from a mesh of chordal error 1e-3 of the net's size, refined by Newton's method
    /// on S(u, v) = o + t·d to a residual below 1e-11. Crossing pairs within the seed's error
    /// of a tangency (grazing rays) can be missed.
    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        ray::crossings(
            &self.surface,
            self.seed(),
            |u, v| self.normal(u, v),
            origin,
            direction,
        )
    }
}

/// The smallest control net (diagonal, prism units) whose solid can be told from a point.
const MIN_NET_SIZE: f64 = 1e-6;

/// `(ring, point)` of the control point with the largest coordinate in absolute value.
fn farthest_point(rings: &[Vec<DVec3>]) -> (usize, usize) {
    let size = |&(r, i): &(usize, usize)| rings[r][i].abs().max_element();
    (0..rings.len())
        .flat_map(|r| (0..rings[r].len()).map(move |i| (r, i)))
        .max_by(|a, b| size(a).total_cmp(&size(b)))
        .unwrap_or((0, 0))
}
