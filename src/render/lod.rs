//! Level of detail (DESIGN.md §5): the chordal error a view needs from a solid.

use crate::scene::{Camera, Projection};
use crate::solid::Aabb;

/// The error asked for, in pixels at the nearest point of the solid.
pub const PIXEL_FRACTION: f64 = 0.25;

/// The chordal error (prism units) that keeps the mesh within [`PIXEL_FRACTION`] of a pixel of
/// the exact surface at the point of `bounds` nearest the eye.
///
/// For a perspective camera a pixel at distance d spans `2·d·tan(fov/2) / height`; d is the
/// distance from the eye to the bounds, but at least a tenth of their diagonal, so a camera
/// inside (or touching) a solid does not ask for an unbounded level. Orthographic pixels span
/// `ortho_height / height` everywhere. Empty bounds ask for the coarsest error (∞).
pub fn error_for(camera: &Camera, bounds: Aabb) -> f64 {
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

    #[test]
    fn bigger_images_need_finer_meshes() {
        let b = Aabb {
            min: DVec3::new(0.2, 0.1, 0.2),
            max: DVec3::new(0.6, 0.5, 0.7),
        };
        let small = error_for(&OrbitView::default().camera(80, 48), b);
        let big = error_for(&OrbitView::default().camera(3840, 2160), b);
        assert!(small > 1e-3 && small < 1e-2, "{small}");
        assert!((small / big - 45.0).abs() < 1e-9, "{}", small / big);
        // Inside the bounds: bounded by a tenth of the diagonal.
        let mut cam = OrbitView::default().camera(100, 100);
        cam.eye = b.centre();
        assert!(error_for(&cam, b) > 0.0);
        assert_eq!(error_for(&cam, Aabb::EMPTY), f64::INFINITY);
    }
}
