//! Analytic solids for the analysis tests: an exact sphere, an axis-aligned box and a
//! star-shaped blob, each a `Surface` with an exact inside test and a tessellation whose
//! chordal error is measured, not assumed.

use glam::DVec3;
use prismview::analysis::bvh::closest_point_on_triangle;
use prismview::analysis::{ColumnGrid, Columns, ZInterval};
use prismview::render::raster::clip::NEAR_FRACTION;
use prismview::scene::{Camera, Projection};
use prismview::solid::shapes::icosphere;
use prismview::solid::{Aabb, Surface, Tessellation, TriangleMesh};

/// An exact sphere.
#[derive(Debug, Clone, Copy)]
pub struct Sphere {
    pub centre: DVec3,
    pub radius: f64,
}

impl Sphere {
    pub fn volume(&self) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3)
    }
}

impl Surface for Sphere {
    fn tessellate(&self, max_error: f64) -> Tessellation {
        for level in 0..=8 {
            let mut mesh = icosphere(level, DVec3::ZERO, 1.0);
            mesh.positions
                .iter_mut()
                .for_each(|p| *p = self.centre + *p * self.radius);
            // The mesh lies inside the sphere; its farthest point from the surface is the
            // point of some triangle nearest the centre.
            let nearest = mesh
                .triangles
                .iter()
                .map(|t| {
                    let c = t.map(|i| mesh.positions[i as usize]);
                    (closest_point_on_triangle(self.centre, &c) - self.centre).length()
                })
                .fold(f64::INFINITY, f64::min);
            let chordal_error = self.radius - nearest;
            if chordal_error <= max_error || level == 8 {
                return Tessellation {
                    mesh,
                    chordal_error,
                };
            }
        }
        unreachable!("level 8 returns")
    }

    fn contains(&self, p: DVec3) -> bool {
        (p - self.centre).length_squared() < self.radius * self.radius
    }

    fn bounds(&self) -> Aabb {
        Aabb {
            min: self.centre - self.radius,
            max: self.centre + self.radius,
        }
    }

    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        let d = direction.normalize();
        let oc = origin - self.centre;
        let b = oc.dot(d);
        let disc = b * b - (oc.length_squared() - self.radius * self.radius);
        if disc <= 0.0 {
            return vec![];
        }
        let s = disc.sqrt();
        let scale = 1.0 / direction.length();
        [(-b - s, true), (-b + s, false)]
            .into_iter()
            .filter(|(t, _)| *t > 0.0)
            .map(|(t, e)| (t * scale, e))
            .collect()
    }
}

/// An axis-aligned box, its own mesh (chordal error 0).
#[derive(Debug, Clone, Copy)]
pub struct Cuboid {
    pub min: DVec3,
    pub max: DVec3,
}

impl Surface for Cuboid {
    fn tessellate(&self, _max_error: f64) -> Tessellation {
        let positions = (0..8)
            .map(|i| {
                let pick = |bit: usize, lo: f64, hi: f64| if i >> bit & 1 == 1 { hi } else { lo };
                DVec3::new(
                    pick(0, self.min.x, self.max.x),
                    pick(1, self.min.y, self.max.y),
                    pick(2, self.min.z, self.max.z),
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        Tessellation {
            mesh: TriangleMesh {
                positions,
                normals: vec![],
                triangles: quads
                    .iter()
                    .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
                    .collect(),
            },
            chordal_error: 0.0,
        }
    }

    fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    fn bounds(&self) -> Aabb {
        Aabb {
            min: self.min,
            max: self.max,
        }
    }

    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for a in 0..3 {
            if direction[a] == 0.0 {
                if origin[a] < self.min[a] || origin[a] > self.max[a] {
                    return vec![];
                }
            } else {
                let (p, q) = (
                    (self.min[a] - origin[a]) / direction[a],
                    (self.max[a] - origin[a]) / direction[a],
                );
                t0 = t0.max(p.min(q));
                t1 = t1.min(p.max(q));
            }
        }
        if t0.partial_cmp(&t1) != Some(std::cmp::Ordering::Less) {
            return vec![];
        }
        [(t0, true), (t1, false)]
            .into_iter()
            .filter(|(t, _)| *t > 0.0)
            .collect()
    }
}

/// A star-shaped blob about `centre`: radius `r0·(1 + a·f(u))` in direction u, with
/// f(u) = 0.6·(u.x² − u.y²) + 1.5·u.x·u.y·u.z + 0.4·u.z (so |a·f| < 1 for a ≤ 0.5).
#[derive(Debug, Clone, Copy)]
pub struct Blob {
    pub centre: DVec3,
    pub r0: f64,
    pub a: f64,
}

impl Blob {
    pub fn radius(&self, u: DVec3) -> f64 {
        let f = 0.6 * (u.x * u.x - u.y * u.y) + 1.5 * u.x * u.y * u.z + 0.4 * u.z;
        self.r0 * (1.0 + self.a * f)
    }

    /// Radial gap between the surface and `p` (an upper bound on the distance to it).
    fn radial_gap(&self, p: DVec3) -> f64 {
        let v = p - self.centre;
        (self.radius(v.normalize()) - v.length()).abs()
    }
}

impl Surface for Blob {
    fn tessellate(&self, max_error: f64) -> Tessellation {
        for level in 0..=7 {
            let mut mesh = icosphere(level, DVec3::ZERO, 1.0);
            mesh.normals.clear();
            mesh.positions
                .iter_mut()
                .for_each(|u| *u = self.centre + *u * self.radius(*u));
            // Sampled on a 6×6 barycentric lattice of each triangle, the radial gap bounds the
            // distance from below only at the samples; the factor 1.5 covers what lies
            // between them on these smooth, well-shaped triangles.
            let mut err: f64 = 0.0;
            for t in &mesh.triangles {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                for i in 0..=6 {
                    for j in 0..=6 - i {
                        let (u, v) = (i as f64 / 6.0, j as f64 / 6.0);
                        err = err.max(self.radial_gap(a + (b - a) * u + (c - a) * v));
                    }
                }
            }
            let chordal_error = 1.5 * err;
            if chordal_error <= max_error || level == 7 {
                return Tessellation {
                    mesh,
                    chordal_error,
                };
            }
        }
        unreachable!("level 7 returns")
    }

    fn contains(&self, p: DVec3) -> bool {
        let v = p - self.centre;
        let r = v.length();
        r == 0.0 || r < self.radius(v / r)
    }

    fn bounds(&self) -> Aabb {
        let r = self.r0 * (1.0 + self.a * 2.0);
        Aabb {
            min: self.centre - r,
            max: self.centre + r,
        }
    }

    fn crossings(&self, _origin: DVec3, _direction: DVec3) -> Vec<(f64, bool)> {
        // Not used by the tests that take a blob: they go through its mesh.
        Vec::new()
    }
}

/// Column intervals from the exact crossings of `solids` (a stand-in for the scan converter
/// where a test checks the analysis on its own).
pub fn exact_columns(grid: ColumnGrid, solids: &[&dyn Surface]) -> Columns {
    let cam = grid.camera();
    let ny = grid.dims[1];
    Columns::from_fn(grid, solids.len(), |i, j| {
        let (o, d) = cam.pixel_ray(i as f64, (ny - 1 - j) as f64);
        let mut out = Vec::new();
        for (s, solid) in solids.iter().enumerate() {
            let mut enter = None;
            for (t, entering) in solid.crossings(o, d) {
                match (entering, enter) {
                    (true, _) => enter = Some(t),
                    (false, Some(t0)) => {
                        out.push(ZInterval {
                            solid: s as u32,
                            z0: o.z - t,
                            z1: o.z - t0,
                        });
                        enter = None;
                    }
                    (false, None) => {}
                }
            }
        }
        out
    })
}

/// A deterministic stream of uniform numbers in [0, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn point_in(&mut self, b: Aabb) -> DVec3 {
        let (x, y, z) = (self.next(), self.next(), self.next());
        b.min + (b.max - b.min) * DVec3::new(x, y, z)
    }
}

/// Where pixel (x, y)'s ray starts: the near plane (perspective) or the eye's plane.
pub fn near_of(camera: &Camera, direction: DVec3) -> f64 {
    match camera.projection {
        Projection::Perspective => {
            let forward = (camera.target - camera.eye).normalize();
            NEAR_FRACTION * (camera.target - camera.eye).length() / direction.dot(forward)
        }
        Projection::Orthographic => 0.0,
    }
}

/// The spinel prism's faces as outward planes (normal, offset), written out here: the base
/// triangle Al (0, 0), Cr (1, 0), Fe³⁺ (½, √3⁄2) times 0 ≤ z ≤ 1.
pub fn prism_planes() -> [(DVec3, f64); 5] {
    let h = 0.75f64.sqrt();
    [
        (DVec3::NEG_Y, 0.0),
        (DVec3::new(h, 0.5, 0.0), h),
        (DVec3::new(-h, 0.5, 0.0), 0.0),
        (DVec3::NEG_Z, 0.0),
        (DVec3::Z, 1.0),
    ]
}

/// The part of the ray's stretch `i` inside the region scenes clip to: the prism, each face
/// moved out by `CLIP_MARGIN` (Cyrus–Beck).
pub fn in_prism(i: Option<(f64, f64)>, o: DVec3, d: DVec3) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = i?;
    for (n, h) in prism_planes() {
        let (nd, gap) = (n.dot(d), h + prismview::solid::clip::CLIP_MARGIN - n.dot(o));
        if nd < 0.0 {
            lo = lo.max(gap / nd);
        } else if nd > 0.0 {
            hi = hi.min(gap / nd);
        } else if gap < 0.0 {
            return None;
        }
    }
    (hi > lo).then_some((lo, hi))
}
