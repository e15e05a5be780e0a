//! Specular highlights (Blinn–Phong) on the surfaces where a ray enters a solid, with normals
//! interpolated from the mesh's per-vertex normals (the spline solids supply exact ones) or, for
//! a mesh without them, its face normals.

use glam::DVec3;

use crate::render::raster::tag_source;
use crate::scene::Camera;
use crate::solid::TriangleMesh;

/// Strength of the highlight (of a unit-intensity white light).
pub const STRENGTH: f64 = 0.8;
/// Blinn–Phong exponent.
pub const SHININESS: f64 = 40.0;

/// A distant white light fixed to the camera: from the upper left, behind the viewer.
pub struct Specular<'a> {
    camera: &'a Camera,
    meshes: Vec<&'a TriangleMesh>,
    tag_base: &'a [u32],
    light: DVec3,
}

impl<'a> Specular<'a> {
    /// `meshes[k]` is the mesh whose first triangle has tag `tag_base[k]`.
    pub fn new(camera: &'a Camera, meshes: Vec<&'a TriangleMesh>, tag_base: &'a [u32]) -> Self {
        let (right, up, forward) = camera.basis();
        Specular {
            camera,
            meshes,
            tag_base,
            light: (-0.45 * right + 0.6 * up - 0.65 * forward).normalize(),
        }
    }

    /// The highlight where pixel (x, y)'s ray enters through triangle `tag`.
    pub fn highlight(&self, tag: u32, x: u32, y: u32) -> f64 {
        let Some((k, t)) = tag_source(self.tag_base, tag) else {
            return 0.0;
        };
        let Some(tri) = self.meshes.get(k).and_then(|m| m.triangles.get(t)) else {
            return 0.0;
        };
        let mesh = self.meshes[k];
        let (origin, dir) = self.camera.pixel_ray(x as f64, y as f64);
        let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
        let face = (b - a).cross(c - a);
        let normal = match barycentric(origin, dir, a, b, c) {
            Some((u, v)) if mesh.normals.len() == mesh.positions.len() => {
                let [na, nb, nc] = tri.map(|i| mesh.normals[i as usize]);
                na * (1.0 - u - v) + nb * u + nc * v
            }
            _ => face,
        }
        .normalize_or_zero();
        let half = (self.light - dir).normalize_or_zero();
        STRENGTH * normal.dot(half).max(0.0).powf(SHININESS)
    }
}

/// Barycentric (u, v) of the point where the ray meets the plane of (a, b, c) (Möller–Trumbore),
/// clamped into the triangle; `None` when the ray runs parallel to it.
fn barycentric(o: DVec3, d: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<(f64, f64)> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - a;
    let u = s.dot(p) / det;
    let v = d.dot(s.cross(e1)) / det;
    let (u, v) = (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0));
    let sum = (u + v).max(1.0);
    Some((u / sum, v / sum))
}
