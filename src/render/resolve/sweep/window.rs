//! The part of a pixel's ray that counts: from the near plane, or where the ray enters the
//! clip region if that is later, to where it leaves the region.

use crate::render::raster::clip::ClipSpace;
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::Aabb;

/// `region`, or `None` where it cannot cut anything inside `bounds` (the box lies wholly
/// inside it): the rays then need no window past the near plane, and the sweep keeps its
/// cheapest path (scenes whose solids are all inside the prism).
pub fn region_cutting(
    region: Option<&ConvexPolyhedron>,
    bounds: Aabb,
) -> Option<&ConvexPolyhedron> {
    region.filter(|r| !r.holds_box(bounds))
}

/// A pixel ray's window, as distances along the ray (prism units, from the eye or the eye's
/// plane), with the factor that turns the fragments' view depths into such distances.
///
/// # Guarantees
/// `start ≤ end` (an empty window has `start == end`, so nothing in it has length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayWindow {
    pub start: f64,
    pub end: f64,
    /// |ray through the pixel| / |view axis|.
    pub factor: f64,
}

impl RayWindow {
    /// The window from `start` to `end` (an `end` before `start` leaves it empty).
    #[inline]
    pub fn new(start: f64, end: f64, factor: f64) -> RayWindow {
        RayWindow {
            start,
            end: if end > start { end } else { start },
            factor,
        }
    }

    /// The window of a ray that nothing clips: from `near` (a distance) on.
    #[inline]
    pub fn from_near(near: f64, factor: f64) -> RayWindow {
        RayWindow {
            start: near,
            end: f64::INFINITY,
            factor,
        }
    }

    /// The window of pixel (i, j)'s ray in `clip`'s view, whose ray factor is `factor`: from
    /// the near plane, cut to `region` where there is one (in f64, from the pixel's ray).
    #[inline]
    pub fn of_pixel(
        clip: &ClipSpace,
        region: Option<&ConvexPolyhedron>,
        i: u32,
        j: u32,
        factor: f64,
    ) -> RayWindow {
        let near = clip.near();
        let Some(region) = region else {
            return RayWindow::from_near(near * factor, factor);
        };
        let (origin, direction) = clip.depth_ray(i, j);
        match region.line_interval(origin, direction, near, f64::INFINITY) {
            Some((d0, d1)) => RayWindow::new(d0 * factor, d1 * factor, factor),
            None => RayWindow::new(near * factor, near * factor, factor),
        }
    }

    /// The distance along the ray of view depth `depth`.
    #[inline]
    pub fn distance(&self, depth: f32) -> f64 {
        f64::from(depth) * self.factor
    }

    /// `distance` clamped into the window (NaN to its start).
    #[inline]
    pub fn clamp(&self, distance: f64) -> f64 {
        if distance > self.start {
            if distance < self.end {
                distance
            } else {
                self.end
            }
        } else {
            self.start
        }
    }

    /// Whether `distance` lies in the window, ends included.
    #[inline]
    pub fn admits(&self, distance: f64) -> bool {
        distance >= self.start && distance <= self.end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_clamp_into_the_window() {
        let w = RayWindow::new(1.0, 3.0, 2.0);
        assert_eq!(w.distance(0.75), 1.5);
        assert_eq!(
            [0.5, 1.5, 4.0, f64::NAN].map(|d| w.clamp(d)),
            [1.0, 1.5, 3.0, 1.0]
        );
        assert!(w.admits(1.0) && w.admits(3.0) && !w.admits(3.5) && !w.admits(f64::NAN));
        // An empty window: everything clamps to one point.
        let empty = RayWindow::new(2.0, 1.0, 1.0);
        assert_eq!((empty.start, empty.end), (2.0, 2.0));
        assert_eq!(empty.clamp(0.0), empty.clamp(5.0));
        let open = RayWindow::from_near(0.1, 1.0);
        assert_eq!(open.clamp(1e300), 1e300);
    }

    #[test]
    fn a_pixels_window_is_where_its_ray_is_in_the_region() {
        use crate::scene::OrbitView;
        let prism = ConvexPolyhedron::prism();
        for orthographic in [false, true] {
            let camera = OrbitView {
                orthographic,
                ..OrbitView::default()
            }
            .camera(40, 30);
            let clip = ClipSpace::new(&camera);
            let (mut hits, mut misses) = (0, 0);
            for (i, j) in (0..40).flat_map(|i| (0..30).map(move |j| (i, j))) {
                let factor = clip.ray_factor(i, j);
                let w = RayWindow::of_pixel(&clip, Some(&prism), i, j, factor);
                let open = RayWindow::of_pixel(&clip, None, i, j, factor);
                assert_eq!(open, RayWindow::from_near(clip.near() * factor, factor));
                // Along the camera's own pixel ray, the window's ends are on the prism.
                let (o, d) = camera.pixel_ray(i as f64, j as f64);
                let at = |t: f64| o + d * t;
                if w.end > w.start {
                    hits += 1;
                    for t in [w.start, w.end] {
                        assert!(prism.contains(at(t), 1e-12), "{i} {j} {t}");
                    }
                    let beyond = (at(w.end + 1e-9), at(w.start - 1e-9));
                    assert!(!prism.contains(beyond.0, 0.0) && !prism.contains(beyond.1, 0.0));
                } else {
                    misses += 1;
                    assert!((0..2000).all(|k| !prism.contains(at(k as f64 * 0.005), 0.0)));
                }
            }
            assert!(hits > 100 && misses > 100, "{hits} {misses}");
        }
    }
}
