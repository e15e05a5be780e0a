//! The view's level of detail: which tessellation level the terminal view asks of a solid, and
//! which built levels may be drawn in its place. The scheduler ([`super::Refiner`]) builds what
//! this asks for; levels and the rule they come from are the renderer's ([`lod`]).

use super::Purpose;
use crate::render::lod::{self, Level};
use crate::scene::Camera;
use crate::solid::Aabb;

/// How many levels finer than asked a built tessellation may be and still be drawn without
/// saying the picture is refining (each level about doubles the triangles). The view asks for
/// its own level after everything else all the same: a finer mesh costs render time every
/// frame (at 800×600, two levels finer is four times the triangles).
pub const FINER_LEVELS: u32 = 2;

/// The level the view draws a solid of `bounds` at for `camera`: the one whose chordal error
/// is nearest, in ratio, to the error the renderer's level of detail asks for
/// ([`lod::needed_error`]), i.e. the coarsest whose error is at most √2 times it.
///
/// Levels halve the error. The renderer's rule (the coarsest level at or below the error,
/// which PNGs keep) gives up to twice the triangles; a terminal's pixels, dithered sixels or
/// half-blocks, do not show the difference.
pub fn view_level(camera: &Camera, bounds: Aabb) -> Level {
    Level::for_error(std::f64::consts::SQRT_2 * lod::needed_error(camera, bounds))
}

/// The level asked of a solid with `bounds` (`None` while they are not known: nothing can be
/// asked yet) for `purpose`. `fixed` (`--max-error`) fixes it; a PNG is drawn to the
/// renderer's standard, as `prismview render` draws it; the view and its previews take
/// [`view_level`].
pub fn asked_level(
    camera: &Camera,
    bounds: Option<Aabb>,
    fixed: Option<Level>,
    purpose: Purpose,
) -> Option<Level> {
    match (fixed, bounds) {
        (Some(l), _) => Some(l),
        (None, Some(b)) if purpose == Purpose::Png => Some(lod::automatic(camera, b)),
        (None, Some(b)) => Some(view_level(camera, b)),
        (None, None) => None,
    }
}

/// The built levels drawn for `asked` without saying the picture is refining: it, or up to
/// [`FINER_LEVELS`] finer, coarsest first.
pub fn good_enough(asked: Level) -> impl Iterator<Item = Level> {
    asked.up_to(asked.finer(FINER_LEVELS))
}

/// The built levels that stand in while `asked` is built, best first: the nearest coarser
/// ones, then the finer ones.
pub fn stand_ins(asked: Level) -> impl Iterator<Item = Level> {
    let coarser = Level::all().rev().filter(move |&l| l < asked);
    let finer = Level::all().filter(move |&l| l > asked);
    coarser.chain(finer)
}
