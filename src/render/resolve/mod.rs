//! Resolving each pixel's fragment list: the winding [`sweep`] turns it into the stretches of
//! the pixel's ray and the solids inside each, and a ray sink turns the stretches into what the
//! caller wants:
//!
//! ```text
//! sweep ─► thickness (length inside each solid and inside two or more)
//!       ─► intervals (where the ray is inside each solid: the voxelizer's columns)
//!       ─► composite (light: optics of the media and the mode, decay's e^(−x), specular
//!                     highlights, the overlay at its depth; sRGB through colour)
//! ```

pub mod color;
pub(super) mod composite;
pub mod decay;
pub mod intervals;
pub mod optics;
pub mod specular;
pub mod sweep;
pub mod thickness;
