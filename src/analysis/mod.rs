//! Analysis (DESIGN.md §8): which samples lie inside which pattern, how much the solids
//! overlap, the voxelization that falls out of the scan converter, the voxel ray caster, and the
//! exact reference engine.
//!
//! ```text
//! fine mesh ──► bvh ──► winding (exact inside test) + distance ──► classify ──► summary
//!                                                                   └──► classified (the CSV)
//! scene ──► voxel: render::segments down z ──► columns ──► volumes, overlap
//!                                                 └──► grid ──► NRRD; dda ──► caster
//! Surface::crossings (exact) ──► reference (stretches for the renderer's sinks)
//! meshes ──► clipped to the prism ──► describe (volume, area, mean chord, pieces)
//! tessellation mapped into a diagram ──► outline (the region's boundary)
//! ```

pub mod bvh;
pub mod classified;
pub mod classify;
pub mod describe;
pub mod outline;
pub mod reference;
pub mod summary;
pub mod voxel;
pub mod winding;

pub use bvh::TriangleBvh;
pub use classify::{ClassifyInput, PatternIndex, SampleRow, Verdict};
pub use summary::ClassifySummary;
pub use voxel::caster::render_voxels;
pub use voxel::columns::{ColumnGrid, Columns, ZInterval};
pub use voxel::grid::VoxelGrid;
pub use voxel::{voxelize_scene, Voxelization};
pub use winding::{locate, winding_number, Location};
