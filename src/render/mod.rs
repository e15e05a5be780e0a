//! The thickness renderer (DESIGN.md §5–§7): camera to clip space, near-plane clipping,
//! fixed-point scan conversion into per-pixel fragment lists, the winding sweep and the
//! Blinn–Kajiya optics of homogeneous media.
//!
//! The stages, in pipeline order, one file each:
//!
//! ```text
//! clip (camera → clip space, near plane, guard band) ─► setup (snap to fixed, cull, facing,
//! edge functions) ─► bin (bands of rows) ─► raster (cover centres → fragment lists) ─►
//! sweep (winding per solid → stretches of each ray) ─► thickness | intervals | composite
//! (optics, specular, overlay) ─► pipeline (sRGB, legend: the frame)
//! ```
//!
//! [`fixed`] holds every conversion to and from fixed-point screen coordinates.

pub mod bin;
pub mod clip;
pub mod color;
mod composite;
pub mod fixed;
pub mod fragment;
pub mod frame;
pub mod intervals;
pub mod legend;
pub mod lod;
pub mod optics;
pub mod overlay;
pub mod pipeline;
mod pool;
pub mod raster;
pub mod setup;
pub mod specular;
pub mod sweep;
pub mod text;
pub mod thickness;

pub use frame::{Frame, RenderOptions, RenderStats};
pub use intervals::{segments, Interval, PixelIntervals};
pub use pipeline::render;
pub use thickness::thickness_image;
