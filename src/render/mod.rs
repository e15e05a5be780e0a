//! The thickness renderer (DESIGN.md §5–§7): camera to clip space, near-plane clipping,
//! fixed-point scan conversion into per-pixel fragment lists, the winding sweep and the
//! Blinn–Kajiya optics of homogeneous media.

pub mod frame;

pub use frame::{Frame, RenderOptions, RenderStats};
