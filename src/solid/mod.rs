//! Closed solids: what every kind of solid (pattern spline, sample spline, loaded mesh) offers
//! the later stages, and the cache of tessellation levels (DESIGN.md §5).
//!
//! **Chordal error** is defined once, here: the largest distance, in prism units, between a
//! point of the mesh and the exact surface. Every `max_error` in the crate means this.

pub mod chord;
pub mod clip;
pub mod levels;
pub mod mesh;
pub mod mesh_solid;
pub mod pattern;
pub mod samples;
pub mod shapes;

use glam::DVec3;

pub use levels::{Level, TessellationLevels};
pub use mesh::{Aabb, MeshDefect, MeshReport, TriangleMesh};
pub use mesh_solid::MeshSolid;
pub use pattern::PatternSolid;

/// Where a solid came from (the PLY `comment solid K KIND NAME` of §11).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolidKind {
    /// A tensor-product B-spline pattern.
    Pattern,
    /// A DMS-spline solid around scattered samples.
    Samples,
    /// A closed mesh loaded from PLY or OBJ.
    Mesh,
}

impl SolidKind {
    pub fn as_str(self) -> &'static str {
        match self {
            SolidKind::Pattern => "pattern",
            SolidKind::Samples => "samples",
            SolidKind::Mesh => "mesh",
        }
    }
}

/// A mesh with the chordal error measured on the exact surface it approximates.
#[derive(Debug, Clone)]
pub struct Tessellation {
    /// Closed, outward mesh ([`TriangleMesh::check`] holds), with per-vertex normals taken from
    /// the exact surface where it has one.
    pub mesh: TriangleMesh,
    /// Measured chordal error in prism units (0 for a solid that is its mesh).
    pub chordal_error: f64,
}

impl Tessellation {
    /// No triangles, exactly: a solid with nothing inside at the resolution asked for, or one
    /// not built yet.
    pub fn empty() -> Tessellation {
        Tessellation {
            mesh: TriangleMesh::default(),
            chordal_error: 0.0,
        }
    }

    /// The mesh's bounds grown by twice its chordal error: they hold the exact solid.
    pub fn grown_bounds(&self) -> Aabb {
        let b = self.mesh.bounds();
        let grow = DVec3::splat(2.0 * self.chordal_error + 1e-9);
        if b.is_empty() {
            b
        } else {
            Aabb {
                min: b.min - grow,
                max: b.max + grow,
            }
        }
    }
}

/// A closed solid as the rest of the pipeline sees it.
pub trait Surface: Send + Sync {
    /// A watertight, outward mesh whose measured chordal error is at most `max_error`
    /// (or the finest the solid supports, whose error is then reported honestly).
    fn tessellate(&self, max_error: f64) -> Tessellation;

    /// Whether `p` is inside the exact solid.
    fn contains(&self, p: DVec3) -> bool;

    /// Bounds of the exact solid.
    fn bounds(&self) -> Aabb;

    /// Whether [`Surface::bounds`] costs a tessellation of its own (a sample solid's): a view
    /// then chooses levels from its coarsest level instead, which it makes anyway
    /// ([`TessellationLevels::view_bounds`]).
    fn bounds_need_tessellation(&self) -> bool {
        false
    }

    /// Ray parameters `t > 0` where `origin + t·direction` crosses the exact surface, sorted,
    /// each with `true` when the ray enters the solid there. Accurate to 1e-9 prism units.
    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)>;
}

/// The surface of a solid still being built (the terminal view shows the rest of the scene
/// meanwhile, DESIGN.md §9): empty everywhere, so nothing is drawn, nothing is inside and
/// every ray misses.
#[derive(Debug, Clone, Copy, Default)]
pub struct UnbuiltSolid;

impl Surface for UnbuiltSolid {
    fn tessellate(&self, _max_error: f64) -> Tessellation {
        Tessellation::empty()
    }

    fn contains(&self, _p: DVec3) -> bool {
        false
    }

    fn bounds(&self) -> Aabb {
        Aabb::EMPTY
    }

    fn crossings(&self, _origin: DVec3, _direction: DVec3) -> Vec<(f64, bool)> {
        Vec::new()
    }
}
