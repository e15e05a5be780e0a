//! The view's level of detail: which tessellation level the terminal view asks of a solid, and
//! which built levels may be drawn in its place. The scheduler ([`super::Refiner`]) builds what
//! this asks for; `prismview render` follows the renderer's own rule ([`lod::error_for`]).

use std::ops::RangeInclusive;

use super::Purpose;
use crate::render::lod;
use crate::scene::Camera;
use crate::solid::{levels::MAX_LEVEL, Aabb, TessellationLevels};

/// How many levels finer than asked a built tessellation may be and still be drawn without
/// saying the picture is refining (each level about doubles the triangles). The view asks for
/// its own level after everything else all the same: a finer mesh costs render time every
/// frame (at 800×600, two levels finer is four times the triangles).
pub const FINER_LEVELS: u32 = 2;

/// The level the view draws a solid of `bounds` at for `camera`: the one whose chordal error
/// is nearest, in ratio, to the error the renderer's level of detail asks for
/// ([`lod::error_for`], a quarter pixel at the nearest point), i.e. the coarsest whose error
/// is at most √2 times it, so between 0.18 and 0.35 pixel.
///
/// Levels halve the error. The renderer's rule (the coarsest level at or below the error,
/// which PNGs keep) gives between ⅛ and ¼ pixel and up to twice the triangles; a terminal's
/// pixels, dithered sixels or half-blocks, do not show the difference.
pub fn view_level(camera: &Camera, bounds: Aabb) -> u32 {
    TessellationLevels::level_for(std::f64::consts::SQRT_2 * lod::error_for(camera, bounds))
}

/// The level asked of a solid with `bounds` (`None` while they are not known: nothing can be
/// asked yet) for `purpose`. `max_error` (`--max-error`) fixes it; a PNG is drawn to the
/// renderer's standard, as `prismview render` draws it; the view and its previews take
/// [`view_level`].
pub fn asked_level(
    camera: &Camera,
    bounds: Option<Aabb>,
    max_error: Option<f64>,
    purpose: Purpose,
) -> Option<u32> {
    match (max_error.filter(|e| *e > 0.0), bounds) {
        (Some(e), _) => Some(TessellationLevels::level_for(e)),
        (None, Some(b)) if purpose == Purpose::Png => {
            Some(TessellationLevels::level_for(lod::error_for(camera, b)))
        }
        (None, Some(b)) => Some(view_level(camera, b)),
        (None, None) => None,
    }
}

/// The built levels drawn for `asked` without saying the picture is refining: it, or up to
/// [`FINER_LEVELS`] finer.
pub fn good_enough(asked: u32) -> RangeInclusive<u32> {
    asked..=(asked + FINER_LEVELS).min(MAX_LEVEL)
}

/// The built levels that stand in while `asked` is built, best first: the nearest coarser
/// ones, then the finer ones.
pub fn stand_ins(asked: u32) -> impl Iterator<Item = u32> {
    (0..asked).rev().chain(asked + 1..=MAX_LEVEL)
}
