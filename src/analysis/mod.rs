//! Analysis (DESIGN.md §8): which samples lie inside which pattern, how much the solids
//! overlap, the voxelization that falls out of the scan converter, the voxel ray caster, and the
//! exact reference engine.
//!
//! ```text
//! fine mesh ──► bvh ──► winding (exact inside test) + distance ──► classify ──► summary
//! scene ──► voxelize: render::segments down z ──► columns (z intervals) ──► volumes, overlap
//!                                                       └──► voxel_grid ──► NRRD
//!                                                                └──► voxel_dda ──► voxel_caster
//!                                                                   (render's compositor)
//! Surface::crossings (exact) ──► reference (stretches for the renderer's sinks)
//! ```
//!
//! The bench that times these engines against each other is [`crate::bench`].

pub mod bvh;
pub mod classify;
pub mod columns;
pub mod reference;
pub mod summary;
pub mod voxel_caster;
pub mod voxel_dda;
pub mod voxel_grid;
pub mod voxelize;
pub mod winding;

pub use bvh::TriangleBvh;
pub use classify::{ClassifyInput, PatternIndex, SampleRow, Verdict};
pub use columns::{ColumnGrid, Columns, ZInterval};
pub use summary::ClassifySummary;
pub use voxel_caster::render_voxels;
pub use voxel_grid::VoxelGrid;
pub use voxelize::{voxelize_scene, Voxelization};
pub use winding::{locate, winding_number, Location};
