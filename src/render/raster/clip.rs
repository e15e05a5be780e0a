//! Camera to clip space, and clipping in homogeneous space (DESIGN.md §6).
//!
//! A world point p becomes h = (X, Y, D, W): screen pixels are (X/W, Y/W), D is the view depth
//! (distance along the view axis from the eye, or from the eye's plane for orthographic views)
//! and W is D for perspective, 1 for orthographic. Every component is an affine function of p, so
//! interpolating h along an edge gives the h of the interpolated point exactly (up to rounding).
//!
//! Triangles are clipped against the near plane only (no far plane). Triangles that reach
//! beyond the guard band ([`fixed::GUARD_PX`] pixels outside the viewport) are also clipped
//! against it, so snapped coordinates stay inside [`fixed::LIMIT`]; that band lies far outside
//! the viewport and changes no covered pixel. Each new vertex is computed from its edge's two
//! endpoints taken in a canonical order, so the two triangles of an edge get bit-identical
//! vertices and the clipped mesh stays watertight.

use std::cmp::Ordering;

use glam::{DVec3, DVec4};

use super::fixed::{self, Fx8};
use crate::scene::{Camera, Projection};

/// The near plane of a perspective view, as a fraction of the eye–target distance.
pub const NEAR_FRACTION: f64 = 1e-5;

/// The largest number of vertices clipping can leave: 3, plus one per plane.
const MAX_POLYGON: usize = 3 + PLANES;
const PLANES: usize = 5;

/// A camera's map from world points to clip space, and its clip planes.
#[derive(Debug, Clone)]
pub struct ClipSpace {
    eye: DVec3,
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    projection: Projection,
    /// Pixels per unit of `xv / depth` (perspective) or of `xv` (orthographic); square pixels.
    scale: f64,
    /// 1 / scale².
    inv_scale2: f64,
    width: f64,
    height: f64,
    /// View depth of the near plane (0 for orthographic: the eye's plane).
    near: f64,
}

/// A vertex after projection and snapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenVertex {
    pub x: Fx8,
    pub y: Fx8,
    /// The depth interpolant, affine in screen space: 1/W for perspective (view depth is its
    /// reciprocal), the view depth itself for orthographic views.
    pub z: f64,
}

#[cfg(test)]
impl ScreenVertex {
    /// The vertex snapped from pixel coordinates (x, y), depth interpolant 1 (for tests).
    pub(crate) fn at(x: f64, y: f64) -> ScreenVertex {
        ScreenVertex {
            x: fixed::snap(x),
            y: fixed::snap(y),
            z: 1.0,
        }
    }
}

/// A convex polygon left by clipping a triangle.
#[derive(Debug, Clone, Copy)]
pub struct Polygon {
    vertices: [DVec4; MAX_POLYGON],
    len: usize,
}

impl Polygon {
    fn new() -> Self {
        Polygon {
            vertices: [DVec4::ZERO; MAX_POLYGON],
            len: 0,
        }
    }

    fn push(&mut self, v: DVec4) {
        self.vertices[self.len] = v;
        self.len += 1;
    }

    pub fn vertices(&self) -> &[DVec4] {
        &self.vertices[..self.len]
    }
}

impl ClipSpace {
    /// The clip space of a valid camera (see [`Camera::validate`]).
    pub fn new(camera: &Camera) -> ClipSpace {
        let (right, up, forward) = camera.basis();
        let height = camera.height as f64;
        let (scale, near) = match camera.projection {
            Projection::Perspective => (
                0.5 * height / camera.half_height(),
                NEAR_FRACTION * (camera.target - camera.eye).length(),
            ),
            Projection::Orthographic => (0.5 * height / camera.half_height(), 0.0),
        };
        ClipSpace {
            eye: camera.eye,
            right,
            up,
            forward,
            projection: camera.projection,
            scale,
            inv_scale2: 1.0 / (scale * scale),
            width: camera.width as f64,
            height,
            near,
        }
    }

    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The clip-space point h = (X, Y, D, W) of world point `p` (camera-relative first, so
    /// huge coordinates near a camera far from the origin keep their precision).
    #[inline]
    pub fn to_clip(&self, p: DVec3) -> DVec4 {
        let v = p - self.eye;
        let (xv, yv, d) = (v.dot(self.right), v.dot(self.up), v.dot(self.forward));
        let (cx, cy) = (0.5 * self.width, 0.5 * self.height);
        match self.projection {
            Projection::Perspective => {
                DVec4::new(xv * self.scale + d * cx, d * cy - yv * self.scale, d, d)
            }
            Projection::Orthographic => {
                DVec4::new(xv * self.scale + cx, cy - yv * self.scale, d, 1.0)
            }
        }
    }

    /// The clip planes as f(h) = coefficients · h + constant ≥ 0 inside: the near plane, then the
    /// guard band's four sides.
    fn planes(&self) -> [(DVec4, f64); PLANES] {
        let g = fixed::GUARD_PX;
        [
            (DVec4::new(0.0, 0.0, 1.0, 0.0), -self.near),
            (DVec4::new(1.0, 0.0, 0.0, g), 0.0),
            (DVec4::new(-1.0, 0.0, 0.0, self.width + g), 0.0),
            (DVec4::new(0.0, 1.0, 0.0, g), 0.0),
            (DVec4::new(0.0, -1.0, 0.0, self.height + g), 0.0),
        ]
    }

    /// Whether `h` is finite and inside every clip plane, so it can be snapped as it is: the
    /// planes of `ClipSpace::planes` written out (their zero coefficients add nothing).
    #[inline]
    pub fn inside(&self, h: DVec4) -> bool {
        let g = fixed::GUARD_PX;
        h.is_finite()
            && h.z - self.near >= 0.0
            && h.x + g * h.w >= 0.0
            && (self.width + g) * h.w - h.x >= 0.0
            && h.y + g * h.w >= 0.0
            && (self.height + g) * h.w - h.y >= 0.0
    }

    /// Clips triangle `h` to the inside of every plane (Sutherland–Hodgman), each new vertex
    /// from its edge's endpoints in canonical order. Empty if nothing is left or a vertex is not
    /// finite.
    pub fn clip(&self, h: [DVec4; 3]) -> Polygon {
        let mut poly = Polygon::new();
        if !h.iter().all(|v| v.is_finite()) {
            return poly;
        }
        for v in h {
            poly.push(v);
        }
        for (c, k) in self.planes() {
            let f = |v: DVec4| c.dot(v) + k;
            if poly.vertices().iter().all(|&v| f(v) >= 0.0) {
                continue;
            }
            let mut out = Polygon::new();
            let n = poly.len;
            for i in 0..n {
                let (p, q) = (poly.vertices[i], poly.vertices[(i + 1) % n]);
                let (fp, fq) = (f(p), f(q));
                if fp >= 0.0 {
                    out.push(p);
                }
                if (fp >= 0.0) != (fq >= 0.0) {
                    out.push(crossing(p, q, f));
                }
            }
            poly = out;
            if poly.len < 3 {
                return Polygon::new();
            }
        }
        poly
    }

    /// Projects and snaps a clip-space vertex inside the planes.
    #[inline]
    pub fn project(&self, h: DVec4) -> ScreenVertex {
        let inv_w = 1.0 / h.w;
        ScreenVertex {
            x: fixed::snap(h.x * inv_w),
            y: fixed::snap(h.y * inv_w),
            z: match self.projection {
                Projection::Perspective => inv_w,
                Projection::Orthographic => h.z,
            },
        }
    }

    /// The view depth for an interpolated depth interpolant (see [`ScreenVertex::z`]).
    #[inline]
    pub fn depth_of(&self, z: f64) -> f64 {
        match self.projection {
            Projection::Perspective => 1.0 / z,
            Projection::Orthographic => z,
        }
    }

    /// The ray through the centre of pixel (i, j) by view depth: the point of view depth d on
    /// it is `origin + d·direction` (for perspective views `origin` is the eye, and
    /// |direction| is [`ClipSpace::ray_factor`]; for orthographic ones `direction` is the
    /// unit view axis).
    pub fn depth_ray(&self, i: u32, j: u32) -> (DVec3, DVec3) {
        let a = (i as f64 + 0.5 - 0.5 * self.width) / self.scale;
        let b = (0.5 * self.height - (j as f64 + 0.5)) / self.scale;
        let across = self.right * a + self.up * b;
        match self.projection {
            Projection::Perspective => (self.eye, self.forward + across),
            Projection::Orthographic => (self.eye + across, self.forward),
        }
    }

    /// |ray through the centre of pixel (i, j)| / |view axis|: converts a view depth to the
    /// Euclidean distance along that pixel's ray (from the eye, or from the eye's plane).
    #[inline]
    pub fn ray_factor(&self, i: u32, j: u32) -> f64 {
        (1.0 + self.tangent2(i, j)).sqrt()
    }

    /// [`ClipSpace::ray_factor`] of each pixel (column, row) of `pixels`, appended to `out`;
    /// the square roots are taken in a loop of their own, which runs them two at a time.
    pub fn ray_factors(&self, pixels: impl Iterator<Item = (u32, u32)>, out: &mut Vec<f64>) {
        let from = out.len();
        match self.projection {
            Projection::Perspective => {
                // The row's square once a row (pixels come row by row): `tangent2` to the bit.
                let mut row = (u32::MAX, 0.0);
                out.extend(pixels.map(|(i, j)| {
                    if j != row.0 {
                        row = (j, self.row_square(j));
                    }
                    (self.column_square(i) + row.1) * self.inv_scale2
                }));
            }
            Projection::Orthographic => out.extend(pixels.map(|_| 0.0)),
        }
        for f in &mut out[from..] {
            *f = (1.0 + *f).sqrt();
        }
    }

    /// The squared tangent of the angle between the ray through the centre of pixel (i, j)
    /// and the view axis (0 for orthographic views).
    #[inline]
    fn tangent2(&self, i: u32, j: u32) -> f64 {
        match self.projection {
            Projection::Perspective => {
                (self.column_square(i) + self.row_square(j)) * self.inv_scale2
            }
            Projection::Orthographic => 0.0,
        }
    }

    /// The squared offset in pixels of column i's centres from the view axis. Exact (a
    /// multiple of ¼ below 2²⁸), as is its sum with [`ClipSpace::row_square`].
    #[inline]
    fn column_square(&self, i: u32) -> f64 {
        let sx = i as f64 + 0.5 - 0.5 * self.width;
        sx * sx
    }

    /// The squared offset in pixels of row j's centres from the view axis (exact).
    #[inline]
    fn row_square(&self, j: u32) -> f64 {
        let sy = j as f64 + 0.5 - 0.5 * self.height;
        sy * sy
    }

    /// View depth of the near plane: a ray starting inside a solid counts from here.
    pub fn near(&self) -> f64 {
        self.near
    }
}

/// The point where edge (p, q) crosses plane f = 0, computed from the endpoints in a canonical
/// order so that it does not depend on which triangle (or direction) the edge comes from.
fn crossing(p: DVec4, q: DVec4, f: impl Fn(DVec4) -> f64) -> DVec4 {
    let (a, b) = if canonical_cmp(p, q) == Ordering::Greater {
        (q, p)
    } else {
        (p, q)
    };
    let (fa, fb) = (f(a), f(b));
    let t = fa / (fa - fb);
    a + (b - a) * t
}

fn canonical_cmp(p: DVec4, q: DVec4) -> Ordering {
    p.to_array()
        .iter()
        .zip(q.to_array().iter())
        .map(|(a, b)| a.total_cmp(b))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::OrbitView;

    #[test]
    fn clip_space_agrees_with_the_camera() {
        for ortho in [false, true] {
            let cam = OrbitView {
                orthographic: ortho,
                ..Default::default()
            }
            .camera(64, 40);
            let cs = ClipSpace::new(&cam);
            let p = DVec3::new(0.3, 0.2, 0.7);
            let h = cs.to_clip(p);
            let (x, y, d) = cam.project(p);
            assert!((h.x / h.w - x).abs() < 1e-9 && (h.y / h.w - y).abs() < 1e-9);
            assert!((h.z - d).abs() < 1e-12);
            // The ray factor turns view depth into distance along the pixel's ray.
            let (o, dir) = cam.pixel_ray(10.0, 30.0);
            let q = o + dir * 2.0;
            let depth = cs.to_clip(q).z;
            assert!((depth * cs.ray_factor(10, 30) - 2.0).abs() < 1e-12);
            // The same ray by view depth.
            let (origin, along) = cs.depth_ray(10, 30);
            assert!((origin + along * depth - q).length() < 1e-12);
            assert!((along.length() - cs.ray_factor(10, 30)).abs() < 1e-12);
        }
    }

    #[test]
    fn ray_factors_are_each_pixels_ray_factor_to_the_bit() {
        for (ortho, (w, h)) in [(false, (1920, 1080)), (false, (7, 5)), (true, (64, 40))] {
            let cam = OrbitView {
                orthographic: ortho,
                ..Default::default()
            }
            .camera(w, h);
            let cs = ClipSpace::new(&cam);
            // Row by row with gaps, as a band's pixels with fragments come.
            let pixels: Vec<(u32, u32)> = (0..h)
                .flat_map(|j| {
                    (0..w)
                        .filter(move |i| (i * 7 + j * 3) % 5 != 0)
                        .map(move |i| (i, j))
                })
                .collect();
            let mut factors = vec![f64::NAN];
            cs.ray_factors(pixels.iter().copied(), &mut factors);
            assert_eq!(factors.len(), pixels.len() + 1);
            assert!(factors[0].is_nan(), "what was there stays");
            for (&(i, j), f) in pixels.iter().zip(&factors[1..]) {
                assert_eq!(f.to_bits(), cs.ray_factor(i, j).to_bits(), "{i} {j}");
            }
        }
    }

    #[test]
    fn shared_edges_clip_to_identical_vertices() {
        let cam = OrbitView::default().camera(32, 32);
        let cs = ClipSpace::new(&cam);
        let (_, _, fwd) = cam.basis();
        // An edge crossing the near plane, used by two triangles in opposite directions.
        let a = cs.to_clip(cam.eye + fwd * 0.5 + DVec3::new(0.01, 0.02, 0.0));
        let b = cs.to_clip(cam.eye - fwd * 0.3 + DVec3::new(-0.02, 0.01, 0.03));
        let c = cs.to_clip(cam.eye + fwd * 0.7 + DVec3::new(0.1, 0.0, 0.0));
        let d = cs.to_clip(cam.eye + fwd * 0.9 + DVec3::new(-0.1, 0.05, 0.0));
        let p1 = cs.clip([a, b, c]);
        let p2 = cs.clip([b, a, d]);
        let on_plane = |p: &Polygon| -> Vec<DVec4> {
            p.vertices()
                .iter()
                .copied()
                .filter(|v| *v != a && *v != c && *v != d)
                .collect()
        };
        let shared: Vec<_> = on_plane(&p1)
            .into_iter()
            .filter(|v| on_plane(&p2).contains(v))
            .collect();
        assert_eq!(shared.len(), 1, "{:?} {:?}", p1.vertices(), p2.vertices());
        assert!(p1
            .vertices()
            .iter()
            .all(|v| v.z >= cs.near() * (1.0 - 1e-12)));
    }

    #[test]
    fn behind_the_eye_is_dropped() {
        let cam = OrbitView::default().camera(16, 16);
        let cs = ClipSpace::new(&cam);
        let (_, _, fwd) = cam.basis();
        let h = [0.0, 0.1, 0.2].map(|s| cs.to_clip(cam.eye - fwd * (1.0 + s) + DVec3::Z * s));
        assert_eq!(cs.clip(h).vertices().len(), 0);
    }
}
