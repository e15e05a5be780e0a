//! A loaded closed triangle mesh as a [`Surface`]: the mesh is its own exact surface.
//!
//! Inside/outside and ray crossings are decided with exact predicates: the ray is the exact line
//! through `origin` and `origin + direction` (as rounded to f64), each triangle is tested with
//! Shewchuk's adaptive `orient3d` (the `robust` crate), and a ray through an edge or a vertex is
//! resolved by simulation of simplicity — the line is translated by the infinitesimal
//! δ = ε·x̂ + ε²·ŷ + ε³·ẑ — so every crossing of a closed, oriented mesh is counted exactly once.

use glam::DVec3;
use robust::{orient3d, Coord3D};

use super::{Aabb, MeshDefect, Surface, Tessellation, TriangleMesh};

/// A closed, outward triangle mesh used as a solid.
///
/// # Guarantees
/// The mesh passed [`TriangleMesh::check`] (closed, consistently oriented, outward, finite).
pub struct MeshSolid {
    mesh: TriangleMesh,
    bounds: Aabb,
    /// Bounds of each triangle, for a quick rejection before the exact tests.
    triangle_bounds: Vec<Aabb>,
}

/// One exact crossing of a ray with a triangle.
struct Hit {
    t: f64,
    entering: bool,
}

impl MeshSolid {
    /// Checks the mesh and keeps it.
    pub fn new(mesh: TriangleMesh) -> Result<MeshSolid, MeshDefect> {
        mesh.check()?;
        let triangle_bounds = mesh
            .triangles
            .iter()
            .map(|t| Aabb::from_points(t.iter().map(|&i| &mesh.positions[i as usize])))
            .collect();
        Ok(MeshSolid {
            bounds: mesh.bounds(),
            mesh,
            triangle_bounds,
        })
    }

    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// Winding number of `p`: 1 inside, 0 outside (for a closed outward mesh), decided exactly
    /// along the ray in +x. A point exactly on the surface gets the answer of a point moved by
    /// the infinitesimal δ of the module docs.
    pub fn winding(&self, p: DVec3) -> i64 {
        let q = p + DVec3::X;
        let mut w = 0;
        for (k, tri) in self.mesh.triangles.iter().enumerate() {
            if !self.may_hit(k, p, DVec3::X) {
                continue;
            }
            let [a, b, c] = tri.map(|i| self.mesh.positions[i as usize]);
            let Some(entering) = pierce(p, q, a, b, c) else {
                continue;
            };
            // Ahead of p when p lies on the side of the plane the ray comes from.
            let side = perturbed_side_of_plane(a, b, c, p);
            if side == if entering { -1 } else { 1 } {
                w += if entering { -1 } else { 1 };
            }
        }
        w
    }

    /// Quick conservative test: can the ray from `o` along `d` meet triangle `k`'s bounds?
    fn may_hit(&self, k: usize, o: DVec3, d: DVec3) -> bool {
        let b = self.triangle_bounds[k];
        let margin = 1e-9 * (1.0 + b.max.abs().max_element() + o.abs().max_element());
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for axis in 0..3 {
            let (lo, hi) = (b.min[axis] - margin, b.max[axis] + margin);
            if d[axis] == 0.0 {
                if o[axis] < lo || o[axis] > hi {
                    return false;
                }
                continue;
            }
            let (a, c) = ((lo - o[axis]) / d[axis], (hi - o[axis]) / d[axis]);
            t0 = t0.max(a.min(c));
            t1 = t1.min(a.max(c));
        }
        t0 <= t1 && t1 >= -margin
    }

    fn hits(&self, origin: DVec3, direction: DVec3) -> Vec<Hit> {
        let q = origin + direction;
        let mut hits = Vec::new();
        if q == origin || !q.is_finite() {
            return hits;
        }
        for (k, tri) in self.mesh.triangles.iter().enumerate() {
            if !self.may_hit(k, origin, direction) {
                continue;
            }
            let [a, b, c] = tri.map(|i| self.mesh.positions[i as usize]);
            let Some(entering) = pierce(origin, q, a, b, c) else {
                continue;
            };
            let v0 = orient3d(coord(a), coord(b), coord(c), coord(origin));
            // t > 0 exactly when the origin is strictly on the side the ray comes from.
            if v0 == 0.0 || (v0 > 0.0) == entering {
                continue;
            }
            let n = (b - a).cross(c - a);
            let t = n.dot(a - origin) / n.dot(direction);
            hits.push(Hit {
                t: t.max(f64::MIN_POSITIVE),
                entering,
            });
        }
        hits.sort_by(|x, y| x.t.total_cmp(&y.t).then(x.entering.cmp(&y.entering)));
        hits
    }
}

impl Surface for MeshSolid {
    fn tessellate(&self, _max_error: f64) -> Tessellation {
        Tessellation {
            mesh: self.mesh.clone(),
            chordal_error: 0.0,
        }
    }

    fn contains(&self, p: DVec3) -> bool {
        self.winding(p) > 0
    }

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        self.hits(origin, direction)
            .into_iter()
            .map(|h| (h.t, h.entering))
            .collect()
    }
}

fn coord(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Whether the line from `o` through `q` (translated by δ) pierces triangle (a, b, c), and if
/// so whether it enters (the outward, counter-clockwise normal faces against `q − o`).
fn pierce(o: DVec3, q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<bool> {
    let s = [
        perturbed_side(o, q, a, b)?,
        perturbed_side(o, q, b, c)?,
        perturbed_side(o, q, c, a)?,
    ];
    // All three sides agree exactly when the line passes through the triangle; their common
    // sign is positive for a triangle facing against the ray.
    (s[0] == s[1] && s[1] == s[2]).then_some(s[0] > 0)
}

/// Sign of `orient3d(o + δ, q + δ, u, v)`, never 0; `None` when the line is parallel to the
/// edge (then it is parallel to the triangle's plane and cannot pierce it).
fn perturbed_side(o: DVec3, q: DVec3, u: DVec3, v: DVec3) -> Option<i8> {
    let s = orient3d(coord(o), coord(q), coord(u), coord(v));
    if s != 0.0 {
        return Some(if s > 0.0 { 1 } else { -1 });
    }
    // orient3d(o+δ, q+δ, u, v) = orient3d(o, q, u, v) + δ · ((q − o) × (u − v)), exactly; the
    // first non-zero component of the cross product decides.
    let d = [diff(q.x, o.x), diff(q.y, o.y), diff(q.z, o.z)];
    let w = [diff(u.x, v.x), diff(u.y, v.y), diff(u.z, v.z)];
    (0..3)
        .map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            expansion_sign(&sub(&mul(&d[j], &w[k]), &mul(&d[k], &w[j])))
        })
        .find(|&s| s != 0)
}

/// Sign of `orient3d(a, b, c, p + δ)`: positive when p lies below the plane of (a, b, c)
/// (the side opposite its counter-clockwise normal), never 0 for a proper triangle.
fn perturbed_side_of_plane(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> i8 {
    let s = orient3d(coord(a), coord(b), coord(c), coord(p));
    if s != 0.0 {
        return if s > 0.0 { 1 } else { -1 };
    }
    // orient3d(a, b, c, p + δ) = orient3d(a, b, c, p) − δ · ((b − a) × (c − a)).
    let e = [diff(b.x, a.x), diff(b.y, a.y), diff(b.z, a.z)];
    let f = [diff(c.x, a.x), diff(c.y, a.y), diff(c.z, a.z)];
    (0..3)
        .map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            -expansion_sign(&sub(&mul(&e[j], &f[k]), &mul(&e[k], &f[j])))
        })
        .find(|&s| s != 0)
        .unwrap_or(1)
}

// Exact arithmetic on floating-point expansions (Shewchuk 1997): a value is a sum of f64
// components, non-overlapping and in increasing magnitude. Used only on degenerate inputs.

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bv = s - a;
    let av = s - bv;
    (s, (a - av) + (b - bv))
}

/// `a − b` exactly, as an expansion.
fn diff(a: f64, b: f64) -> Vec<f64> {
    let (s, e) = two_sum(a, -b);
    vec![e, s]
}

/// Adds one component to an expansion (Grow-Expansion).
fn grow(e: &[f64], b: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(e.len() + 1);
    let mut q = b;
    for &x in e {
        let (s, err) = two_sum(q, x);
        out.push(err);
        q = s;
    }
    out.push(q);
    out
}

fn add(e: &[f64], f: &[f64]) -> Vec<f64> {
    f.iter().fold(e.to_vec(), |acc, &x| grow(&acc, x))
}

fn sub(e: &[f64], f: &[f64]) -> Vec<f64> {
    let neg: Vec<f64> = f.iter().map(|x| -x).collect();
    add(e, &neg)
}

fn mul(e: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0];
    for &x in e {
        for &y in f {
            let p = x * y;
            // The rounding error of the product, exactly, by a fused multiply-add.
            let err = x.mul_add(y, -p);
            out = grow(&grow(&out, err), p);
        }
    }
    out
}

fn expansion_sign(e: &[f64]) -> i8 {
    // Components increase in magnitude, so the last non-zero one has the sign of the sum.
    match e.iter().rev().find(|&&x| x != 0.0) {
        Some(&x) if x > 0.0 => 1,
        Some(_) => -1,
        None => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::shapes::{cuboid, icosphere};

    fn unit_cube() -> MeshSolid {
        MeshSolid::new(cuboid(DVec3::ZERO, DVec3::ONE)).unwrap()
    }

    #[test]
    fn contains_inside_outside_and_through_edges_and_vertices() {
        let s = unit_cube();
        assert!(s.contains(DVec3::splat(0.5)));
        assert!(!s.contains(DVec3::splat(1.5)));
        assert!(!s.contains(DVec3::new(-0.5, 0.5, 0.5)));
        // The +x ray from these runs exactly along face diagonals, edges and through vertices.
        for p in [
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(0.25, 0.25, 0.25),
            DVec3::new(0.5, 0.0, 0.5),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(-1.0, 1.0, 1.0),
            DVec3::new(-1.0, 0.5, 0.5),
        ] {
            let w = s.winding(p);
            assert!(w == 0 || w == 1, "winding {w} at {p}");
            let inside = p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 1.0 && p.z > 0.0;
            if inside && p.z < 1.0 {
                assert_eq!(w, 1, "{p}");
            }
            if p.x < 0.0 {
                assert_eq!(w, 0, "{p}");
            }
        }
    }

    #[test]
    fn crossings_alternate_and_measure_chords() {
        let s = unit_cube();
        // Through a vertex, along an edge, across a face diagonal, and a generic ray.
        let rays = [
            (DVec3::new(-1.0, -1.0, -1.0), DVec3::ONE),
            (DVec3::new(-1.0, 0.0, 0.0), DVec3::X),
            (DVec3::new(-1.0, 0.3, 0.3), DVec3::X),
            (DVec3::new(0.5, -2.0, 0.5), DVec3::new(0.1, 1.0, 0.05)),
        ];
        for (o, d) in rays {
            let c = s.crossings(o, d);
            assert_eq!(c.len() % 2, 0, "{o} {d}: {c:?}");
            for (k, &(_, entering)) in c.iter().enumerate() {
                assert_eq!(entering, k % 2 == 0, "{c:?}");
            }
        }
        let c = s.crossings(DVec3::new(-1.0, 0.3, 0.3), DVec3::X * 2.0);
        assert_eq!(c.len(), 2);
        assert!((c[0].0 - 0.5).abs() < 1e-15 && (c[1].0 - 1.0).abs() < 1e-15);
        // From inside: one crossing, leaving.
        let c = s.crossings(DVec3::splat(0.5), DVec3::Y);
        assert_eq!(c, vec![(0.5, false)]);
    }

    #[test]
    fn sphere_chords() {
        let m = icosphere(4, DVec3::ZERO, 1.0);
        let s = MeshSolid::new(m).unwrap();
        for k in 0..20 {
            let y = k as f64 / 20.0 * 0.9;
            let c = s.crossings(DVec3::new(-3.0, y, 0.1), DVec3::X);
            assert_eq!(c.len(), 2);
            let chord = c[1].0 - c[0].0;
            let exact = 2.0 * (1.0 - y * y - 0.01).sqrt();
            assert!((chord - exact).abs() < 0.01, "{chord} {exact}");
        }
    }

    #[test]
    fn expansions_are_exact() {
        // (1 + 2⁻⁶⁰)² − 1 − 2⁻⁵⁹ = 2⁻¹²⁰, far below f64 resolution around 1.
        let tiny = 2f64.powi(-60);
        let x = add(&[tiny], &[1.0]);
        let sq = mul(&x, &x);
        let r = sub(&sub(&sq, &[1.0]), &[2.0 * tiny]);
        assert_eq!(expansion_sign(&r), 1);
        assert_eq!(r.iter().sum::<f64>(), 2f64.powi(-120));
    }

    #[test]
    fn open_meshes_are_refused() {
        let mut m = cuboid(DVec3::ZERO, DVec3::ONE);
        m.triangles.pop();
        assert!(MeshSolid::new(m).is_err());
    }
}
