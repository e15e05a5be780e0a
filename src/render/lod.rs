//! Level of detail (DESIGN.md §5): which tessellation [`Level`] each solid of a view is drawn
//! at, chosen by one policy ([`LodPolicy`]) for `render`, the terminal view and the bench.
//!
//! The automatic level is the coarser of two needs: the thickness the picture's colours show
//! ([`THICKNESS_ERROR`]) and the outline its pixels show ([`PIXEL_FRACTION`]). A chordal error ε
//! moves a ray's thickness by about 2ε/|cos θ| at its two crossings (θ between the ray and the
//! surface's normal), so the thickness bound asks for ε = [`THICKNESS_ERROR`] /
//! [`THICKNESS_PER_CHORD`] whatever the image size; small images (the terminal's) need less
//! than that of the outline and get the coarser pixel rule.

pub use crate::solid::Level;

use crate::scene::{Camera, Projection};
use crate::solid::Aabb;

/// The outline's error asked for, in pixels at the nearest point of the solid.
pub const PIXEL_FRACTION: f64 = 0.25;

/// The 99th percentile of the thickness error asked for, relative to the prism height (one
/// unit), outside silhouettes.
pub const THICKNESS_ERROR: f64 = 1e-3;

/// The 99th percentile of the thickness error, outside silhouettes, per unit of chordal error,
/// as measured on the demo and the real scenes (`prismview bench`): 1.9–2.1 for patterns and
/// the demo's solids, 3.2–3.7 for a thin sample solid seen at a slant (docs/performance.md).
/// Levels halve the error, so the level picked asks for between half the bound and the bound
/// (Norilsk at 1080p: 3.1e-4 for a bound of 3.3e-4, p99 6.3e-4 for both solids together).
pub const THICKNESS_PER_CHORD: f64 = 3.0;

/// How each solid's tessellation level is chosen.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum LodPolicy {
    /// The level the view needs ([`automatic`]): the default.
    #[default]
    Automatic,
    /// Every solid at one level (`--max-error`: the coarsest level meeting that error).
    Fixed(Level),
    /// Per scene solid (by index), the level to draw it at; solids past the end, or with
    /// `None`, take the automatic level. The terminal view draws each solid at a level it
    /// has built already.
    PerSolid(Vec<Option<Level>>),
}

impl LodPolicy {
    /// The policy of `--max-error E`: every solid at [`Level::for_error`]`(E)`.
    pub fn max_error(e: f64) -> LodPolicy {
        LodPolicy::Fixed(Level::for_error(e))
    }

    /// The level of solid `k` with `bounds` (asked for only by the automatic rule) seen by
    /// `camera`.
    pub fn level(&self, k: usize, camera: &Camera, bounds: impl FnOnce() -> Aabb) -> Level {
        match self {
            LodPolicy::Fixed(l) => *l,
            LodPolicy::PerSolid(levels) => match levels.get(k).copied().flatten() {
                Some(l) => l,
                None => automatic(camera, bounds()),
            },
            LodPolicy::Automatic => automatic(camera, bounds()),
        }
    }

    /// The level every solid is fixed at, if this policy fixes one.
    pub fn fixed(&self) -> Option<Level> {
        match self {
            LodPolicy::Fixed(l) => Some(*l),
            _ => None,
        }
    }
}

/// The level a solid of `bounds` needs for `camera`: the coarsest that meets both the
/// thickness bound and the outline's [`pixel_error`].
pub fn automatic(camera: &Camera, bounds: Aabb) -> Level {
    Level::for_error(needed_error(camera, bounds))
}

/// The chordal error (prism units) a solid of `bounds` needs for `camera`: the larger of the
/// thickness bound's and [`pixel_error`] (∞ for empty bounds).
pub fn needed_error(camera: &Camera, bounds: Aabb) -> f64 {
    pixel_error(camera, bounds).max(THICKNESS_ERROR / THICKNESS_PER_CHORD)
}

/// The chordal error (prism units) that keeps the mesh within [`PIXEL_FRACTION`] of a pixel of
/// the exact surface at the point of `bounds` nearest the eye.
///
/// For a perspective camera a pixel at distance d spans `2·d·tan(fov/2) / height`; d is the
/// distance from the eye to the bounds, but at least a tenth of their diagonal, so a camera
/// inside (or touching) a solid does not ask for an unbounded level. Orthographic pixels span
/// `ortho_height / height` everywhere. Empty bounds ask for the coarsest error (∞).
pub fn pixel_error(camera: &Camera, bounds: Aabb) -> f64 {
    if bounds.is_empty() || camera.height == 0 {
        return f64::INFINITY;
    }
    let pixel = match camera.projection {
        Projection::Orthographic => camera.ortho_height / camera.height as f64,
        Projection::Perspective => {
            let nearest = camera.eye.clamp(bounds.min, bounds.max);
            let d = (nearest - camera.eye).length().max(0.1 * bounds.diagonal());
            2.0 * d * camera.half_height() / camera.height as f64
        }
    };
    PIXEL_FRACTION * pixel
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::OrbitView;
    use glam::DVec3;

    fn bounds() -> Aabb {
        Aabb {
            min: DVec3::new(0.2, 0.1, 0.2),
            max: DVec3::new(0.6, 0.5, 0.7),
        }
    }

    #[test]
    fn bigger_images_need_finer_outlines() {
        let b = bounds();
        let small = pixel_error(&OrbitView::default().camera(80, 48), b);
        let big = pixel_error(&OrbitView::default().camera(3840, 2160), b);
        assert!(small > 1e-3 && small < 1e-2, "{small}");
        assert!((small / big - 45.0).abs() < 1e-9, "{}", small / big);
        // Inside the bounds: bounded by a tenth of the diagonal.
        let mut cam = OrbitView::default().camera(100, 100);
        cam.eye = b.centre();
        assert!(pixel_error(&cam, b) > 0.0);
        assert_eq!(pixel_error(&cam, Aabb::EMPTY), f64::INFINITY);
    }

    #[test]
    fn the_thickness_bound_caps_big_images_and_small_ones_follow_their_pixels() {
        let b = bounds();
        let cap = Level::for_error(THICKNESS_ERROR / THICKNESS_PER_CHORD);
        for size in [(3840, 2160), (7680, 4320)] {
            assert_eq!(
                automatic(&OrbitView::default().camera(size.0, size.1), b),
                cap
            );
        }
        let small = OrbitView::default().camera(200, 120);
        let l = automatic(&small, b);
        assert!(l < cap, "{l}");
        assert_eq!(l, Level::for_error(pixel_error(&small, b)));
        assert_eq!(automatic(&small, Aabb::EMPTY), Level::COARSEST);
    }

    #[test]
    fn fixed_and_per_solid_levels_override_the_automatic_one() {
        let cam = OrbitView::default().camera(1920, 1080);
        let auto = automatic(&cam, bounds());
        let never = || -> Aabb { panic!("bounds asked for a fixed level") };
        assert_eq!(
            LodPolicy::Fixed(Level::new(3)).level(0, &cam, never),
            Level::new(3)
        );
        assert_eq!(LodPolicy::max_error(0.02).fixed(), Some(Level::COARSEST));
        let per = LodPolicy::PerSolid(vec![Some(Level::new(2)), None]);
        assert_eq!(per.level(0, &cam, never), Level::new(2));
        assert_eq!(per.level(1, &cam, bounds), auto);
        assert_eq!(per.level(5, &cam, bounds), auto);
        assert_eq!(LodPolicy::Automatic.level(0, &cam, bounds), auto);
    }
}
