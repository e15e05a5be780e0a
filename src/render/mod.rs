//! The thickness renderer (DESIGN.md §5–§7): camera to clip space, near-plane clipping,
//! fixed-point scan conversion into per-pixel fragment lists, the winding sweep and the
//! Blinn–Kajiya optics of homogeneous media.
//!
//! The stages, in pipeline order, one folder each:
//!
//! ```text
//! raster:  clip (camera → clip space, near plane, guard band) ─► setup (snap to fixed, cull,
//!          facing, edge functions) ─► bin (bands of rows) ─► cover centres ─► fragment lists
//! resolve: sweep (winding per solid → stretches of each ray) ─► thickness | intervals |
//!          composite (optics, decay, specular, colour; the overlay at its depth)
//! overlay: prism edges, labels and icons in the scene; the legend over the image; text
//! pipeline: level of detail (lod), the bands on the cores (queue), sRGB, legend: the frame
//! ```
//!
//! Setup and binning run over chunks of the input on all cores; then each band of rows is
//! rasterized and swept at once by one core (its lists are swept while in cache), except for
//! [`raster::scan`], which keeps every band. [`raster::fixed`] holds every conversion to and
//! from fixed-point screen coordinates.
//!
//! # Entry points
//! - [`render`]: a [`crate::scene::Scene`] and a camera to a [`Frame`] (sRGB picture, thickness
//!   channels, stats), with level of detail, the five modes, specular highlights, overlay and
//!   legend.
//! - [`thickness_image`]: meshes and a camera to the per-solid and overlap thickness image.
//! - [`segments`]: meshes and a camera to each pixel's inside intervals per solid (the
//!   voxelizer's view down the prism's z axis).
//! - [`raster::scan`]: the sorted fragment lists themselves, for tests and analysis.
//!
//! # Accuracy
//! Snapping moves each projected vertex by at most 1/512 pixel, so a face seen at slope s
//! (depth change per pixel) can move by s/512 along a ray. A triangle's depth interpolant is
//! exact (from the integer edge functions) at a corner of its bounds and a plane in f64 from
//! there; depth is stored as f32 (relative 2⁻²⁴). At 1920×1080 the two-sphere scene of ../shared/peers agrees with the analytic chords
//! to a mean of 2e-5 of the scene size (the rest is faceting). The near plane of a perspective
//! view lies at [`raster::clip::NEAR_FRACTION`] of the eye–target distance: a ray that starts
//! inside a solid counts from there.

pub mod frame;
pub mod lod;
pub mod mode;
pub mod overlay;
pub mod pipeline;
mod pool;
mod queue;
pub mod raster;
pub mod resolve;

pub use frame::{Frame, RenderOptions, RenderStats};
pub use mode::Mode;
pub use pipeline::render;
pub use pool::Recycled;
pub use resolve::intervals::{segments, Interval, PixelIntervals};
pub use resolve::thickness::thickness_image;
