//! Voxelization as a by-product of the scan converter (DESIGN.md §8): an orthographic view
//! straight down the prism's z axis at N × N pixels gives, per pixel, the exact inside
//! intervals of each solid's mesh along its column; a voxel is set where its centre lies in
//! one.
//!
//! ```text
//! scene ──► render::segments down z ──► columns (z intervals) ──► volumes, overlap
//!                                          └──► grid ──► NRRD
//!                                                 └──► dda ──► caster (render's compositor)
//! ```

pub mod caster;
pub mod columns;
pub mod dda;
pub mod grid;

use std::sync::Arc;

use rayon::prelude::*;

use crate::analysis::classify::CLASSIFY_MAX_ERROR;
use crate::render;
use crate::scene::Scene;
use crate::solid::clip::clipped_volume;
use crate::solid::{Aabb, Level, Tessellation};
use columns::{ColumnGrid, Columns, ZInterval};
use grid::{TooManySolids, VoxelGrid};

/// Voxels a side of the grid `render --engine voxels` casts rays through: a voxel is then
/// about 1/256 of the scene, and the thickness error at N = 256 is under 1e-3 of the prism
/// height on average (tests/it/voxel_caster.rs).
pub const VOXEL_ENGINE_RES: usize = 256;

/// A voxelized scene.
#[derive(Debug, Clone)]
pub struct Voxelization {
    /// The columns the voxels were read from (their thickness integrals are the second
    /// volume estimate).
    pub columns: Columns,
    pub voxels: VoxelGrid,
    /// Each solid's mesh volume by the divergence theorem (the mesh clipped to the scene's
    /// clip region and capped), prism units³.
    pub mesh_volumes: Vec<f64>,
    /// The chordal error the meshes were asked for, prism units.
    pub max_error: f64,
}

/// Bounds of every solid of the scene (visible or not), cut to the bounds of the scene's clip
/// region where it has one (nothing of a solid lies outside them).
pub fn scene_bounds(scene: &Scene) -> Aabb {
    let solids = scene
        .solids
        .iter()
        .fold(Aabb::EMPTY, |b, s| b.union(s.surface().bounds()));
    match &scene.clip {
        Some(region) => solids.intersection(region.bounds()),
        None => solids,
    }
}

/// The chordal error a grid asks of the meshes: a quarter of its smallest spacing, and no more
/// than [`CLASSIFY_MAX_ERROR`] — a mesh inside its surface by e loses about 1.5·e/r of a
/// sphere's volume, which must stay below what the voxels resolve — but no finer than the
/// finest cached level.
pub fn error_for(grid: &ColumnGrid) -> f64 {
    let finest = Level::FINEST.error();
    (grid.spacing.min_element() * 0.25)
        .min(CLASSIFY_MAX_ERROR)
        .max(finest)
}

/// The columns of `grid` through every solid of `scene`, from the scan converter on meshes
/// at `levels` (one per scene solid), cut to the scene's clip region; also the meshes'
/// volumes, of the meshes clipped to that region and capped.
pub fn scene_columns(scene: &Scene, grid: ColumnGrid, levels: &[Level]) -> (Columns, Vec<f64>) {
    let tess: Vec<Arc<Tessellation>> = scene
        .solids
        .iter()
        .zip(levels)
        .map(|(s, &l)| s.levels.get(l))
        .collect();
    let region = scene.clip.as_ref();
    let volumes = tess
        .par_iter()
        .map(|t| clipped_volume(&t.mesh, region))
        .collect();
    let meshes: Vec<_> = tess.iter().map(|t| &t.mesh).collect();
    let camera = grid.camera();
    let (pixels, _) = render::segments(&meshes, &camera, region);
    // Orthographic distances run from the eye's plane: z = eye − t.
    let eye_z = camera.eye.z;
    let ny = grid.dims[1];
    let columns = Columns::from_fn(grid, tess.len(), |i, j| {
        pixels
            .at(i as u32, (ny - 1 - j) as u32)
            .iter()
            .map(|iv| ZInterval {
                solid: iv.solid,
                z0: eye_z - iv.exit,
                z1: eye_z - iv.enter,
            })
            .collect()
    });
    (columns, volumes)
}

/// Voxelizes every solid of `scene` on an N × N × N grid around them.
pub fn voxelize_scene(scene: &Scene, n: usize) -> Result<Voxelization, TooManySolids> {
    let grid = ColumnGrid::around(scene_bounds(scene), n);
    let max_error = error_for(&grid);
    let levels = vec![Level::for_error(max_error); scene.solids.len()];
    let (columns, mesh_volumes) = scene_columns(scene, grid, &levels);
    let groups = scene.solids.iter().map(|s| s.group).collect();
    let voxels = VoxelGrid::from_columns(&columns, groups)?;
    Ok(Voxelization {
        columns,
        voxels,
        mesh_volumes,
        max_error,
    })
}
