//! Exact point-in-mesh: the winding number of a closed, oriented mesh about a point, counted
//! along a ray in +x with exact predicates and a symbolic perturbation for edge and vertex hits.
//!
//! The ray from p along +x crosses triangle (a, b, c) when p's (y, z) lies inside the triangle
//! projected onto the yz plane and the triangle's plane is ahead of p. Both are decided by
//! Shewchuk's adaptive exact predicates (`robust`). A ray through an edge or a vertex of the
//! projection is made generic by moving p's (y, z) to (y + ε, z + ε²) for an infinitesimal ε
//! (simulation of simplicity): an orientation that is exactly zero then takes the sign of the
//! ε-term, which depends only on the edge's endpoints, so the two triangles of a shared edge
//! always disagree and every crossing of the perturbed ray is counted exactly once. The result
//! is the exact winding number of the mesh about p, except when p lies on the mesh itself.

use glam::DVec3;
use robust::{orient2d, orient3d, Coord, Coord3D};

use super::bvh::TriangleBvh;

/// Where a point lies relative to a closed mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Winding number > 0.
    Inside,
    /// Winding number ≤ 0 (0 for a closed, consistently oriented mesh).
    Outside,
    /// The point lies on a triangle the perturbed ray crosses: exactly on the mesh. (A point on
    /// the mesh where the perturbed ray slips past every triangle it touches — at a fold of the
    /// projection — gets the side of a point infinitesimally beside it instead.)
    Boundary,
}

fn yz(p: DVec3) -> Coord<f64> {
    Coord { x: p.y, y: p.z }
}

fn xyz(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Sign of orient2d(a, b, q′) in the yz projection with q′ = q + (ε, ε²): counter-clockwise
/// positive. Never 0 unless a and b project to the same point.
fn perturbed_side(a: DVec3, b: DVec3, q: DVec3) -> i32 {
    let o = orient2d(yz(a), yz(b), yz(q));
    if o != 0.0 {
        return if o > 0.0 { 1 } else { -1 };
    }
    // orient2d(a, b, q + δ) = orient2d(a, b, q) + (b − a) × δ, and with δ = (ε, ε²) the
    // cross product is (b.y − a.y)·ε² − (b.z − a.z)·ε: the ε term leads unless it vanishes.
    if b.z != a.z {
        if a.z > b.z {
            1
        } else {
            -1
        }
    } else if b.y != a.y {
        if b.y > a.y {
            1
        } else {
            -1
        }
    } else {
        0
    }
}

/// What the +x ray from `p` does at triangle `t`: `Some(±1)` when it crosses it ahead of `p`
/// (+1 leaving through an outward face, −1 entering), `Some(0)` when it misses, `None` when
/// `p` lies on the triangle.
fn crossing(p: DVec3, t: &[DVec3; 3]) -> Option<i32> {
    let [a, b, c] = *t;
    let s = perturbed_side(a, b, p);
    if s == 0 || perturbed_side(b, c, p) != s || perturbed_side(c, a, p) != s {
        return Some(0);
    }
    // All three agree: the projection is oriented with sign s, which is the sign of the
    // outward normal's x (s > 0: the ray leaves the solid through this face).
    let o = orient3d(xyz(a), xyz(b), xyz(c), xyz(p));
    if o == 0.0 {
        return None;
    }
    // orient3d > 0 when p is on the side opposite the normal; the plane is ahead of p (t > 0)
    // exactly when that side and the normal's x agree in sign.
    let behind = if o > 0.0 { 1 } else { -1 };
    Some(if behind == s { s } else { 0 })
}

/// The exact winding number of the mesh in `bvh` about `p`, or `None` when `p` is on it.
pub fn winding_number(bvh: &TriangleBvh, p: DVec3) -> Option<i64> {
    let mut w = 0i64;
    let mut on = false;
    bvh.for_each_on_x_ray(p, |t| match crossing(p, t) {
        Some(s) => w += s as i64,
        None => on = true,
    });
    if on {
        None
    } else {
        Some(w)
    }
}

/// Where `p` lies relative to the closed mesh in `bvh`.
pub fn locate(bvh: &TriangleBvh, p: DVec3) -> Location {
    match winding_number(bvh, p) {
        None => Location::Boundary,
        Some(w) if w > 0 => Location::Inside,
        Some(_) => Location::Outside,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::mesh::tests::cube;
    use crate::solid::TriangleMesh;

    fn unit_cube_bvh() -> TriangleBvh {
        TriangleBvh::new(&cube())
    }

    #[test]
    fn rays_through_edges_and_vertices_count_once() {
        let bvh = unit_cube_bvh();
        // p.y, p.z on the cube's face diagonals, edges and corners: the +x ray runs through
        // shared edges and vertices of the projection. The perturbation (y + ε, z + ε²) puts
        // a ray on the cube's y = 0 or z = 0 boundary inside, on y = 1 or z = 1 outside.
        for (y, z) in [
            (0.5, 0.5),
            (0.25, 0.25),
            (0.0, 0.5),
            (0.5, 0.0),
            (0.0, 0.0),
            (1.0, 1.0),
        ] {
            let perturbed_inside = (0.0..1.0).contains(&y) && (0.0..1.0).contains(&z);
            for x in [-3.0, 0.5, 4.0] {
                let p = DVec3::new(x, y, z);
                let want = (x == 0.5 && perturbed_inside) as i64;
                assert_eq!(winding_number(&bvh, p), Some(want), "{p}");
            }
        }
    }

    #[test]
    fn points_on_the_surface() {
        let bvh = unit_cube_bvh();
        // On faces the ray crosses: exactly on the mesh.
        for p in [
            DVec3::new(0.0, 0.5, 0.5),
            DVec3::new(1.0, 0.3, 0.7),
            DVec3::new(1.0, 0.5, 0.5),
        ] {
            assert_eq!(locate(&bvh, p), Location::Boundary, "{p}");
        }
        // On faces parallel to the ray: the side of the perturbed point.
        assert_eq!(locate(&bvh, DVec3::new(0.5, 0.5, 1.0)), Location::Outside);
        assert_eq!(locate(&bvh, DVec3::new(0.5, 0.0, 0.0)), Location::Inside);
        assert_eq!(locate(&bvh, DVec3::splat(0.5)), Location::Inside);
        assert_eq!(locate(&bvh, DVec3::splat(1.0 + 1e-15)), Location::Outside);
        assert_eq!(locate(&bvh, DVec3::splat(1.0 - 1e-15)), Location::Inside);
    }

    #[test]
    fn nested_and_inverted_shells_give_their_winding() {
        let mut m = cube();
        let mut inner = cube();
        inner
            .positions
            .iter_mut()
            .for_each(|p| *p = *p * 0.5 + 0.25);
        m.append(&inner);
        let bvh = TriangleBvh::new(&m);
        assert_eq!(winding_number(&bvh, DVec3::splat(0.5)), Some(2));
        assert_eq!(winding_number(&bvh, DVec3::splat(0.1)), Some(1));
        // An inward-facing inner shell is a cavity.
        for t in m.triangles.iter_mut().skip(12) {
            t.swap(1, 2);
        }
        let bvh = TriangleBvh::new(&m);
        assert_eq!(winding_number(&bvh, DVec3::splat(0.5)), Some(0));
        assert_eq!(locate(&bvh, DVec3::splat(0.1)), Location::Inside);
    }

    #[test]
    fn an_octahedron_hit_through_its_apex() {
        // Vertices on the axes: +x rays from points on the y and z axes pass exactly through
        // vertices shared by four triangles.
        let positions = vec![
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ];
        let mut triangles = Vec::new();
        for (sx, x) in [(1.0, 0u32), (-1.0, 1)] {
            for (sy, y) in [(1.0, 2u32), (-1.0, 3)] {
                for (sz, z) in [(1.0, 4u32), (-1.0, 5)] {
                    // Counter-clockwise seen from outside: flip when the octant is odd.
                    let t = if sx * sy * sz > 0.0 {
                        [x, y, z]
                    } else {
                        [x, z, y]
                    };
                    triangles.push(t);
                }
            }
        }
        let m = TriangleMesh {
            positions,
            normals: vec![],
            triangles,
        };
        assert!(m.check().is_ok());
        let bvh = TriangleBvh::new(&m);
        assert_eq!(locate(&bvh, DVec3::ZERO), Location::Inside);
        assert_eq!(locate(&bvh, DVec3::new(-2.0, 0.0, 0.0)), Location::Outside);
        assert_eq!(locate(&bvh, DVec3::new(0.0, 0.5, 0.0)), Location::Inside);
        // On the face x + y + z = 1, which the ray crosses.
        assert_eq!(
            locate(&bvh, DVec3::new(0.5, 0.25, 0.25)),
            Location::Boundary
        );
        assert_eq!(locate(&bvh, DVec3::new(-0.2, 0.0, 0.5)), Location::Inside);
    }
}
