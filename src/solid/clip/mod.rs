//! Closed meshes intersected with a convex region (DESIGN.md §4: every solid is clipped to the
//! prism), the cut capped so the result is closed again.
//!
//! ```text
//! mesh ──► components (shared vertices) ──► per face of the region: split triangles at the
//!          plane, drop what lies outside ──► cap: the cut's loops, triangulated on the plane
//!          (cap.rs) ──► the components side by side, unused vertices dropped
//! ```
//!
//! Each vertex is classed once per plane as inside, on (within [`ON_PLANE`]) or outside, so
//! the decision is the same for every triangle that shares it; a new vertex is made once per
//! cut edge, from the edge's endpoints in index order, and put back onto the plane. A
//! triangle lying in the plane is dropped and its part of the plane re-made by the cap, so
//! faces coplanar with the region's are handled like any cut. Components are capped one by
//! one, so solids that overlap (a mesh file of several) keep their own caps.
//!
//! # Guarantees
//! For a closed, consistently oriented mesh ([`TriangleMesh::check`] holds) that does not
//! intersect itself, the result is closed, consistently oriented and outward, or empty when
//! nothing (of positive volume) lies inside the region; its vertices lie inside the region to
//! [`ON_PLANE`]. Vertex normals are kept (interpolated at new vertices; a vertex on a cap
//! keeps its side's normal). Never panics, whatever the input.

mod cap;
mod region;

use std::collections::HashMap;

use glam::DVec3;

pub use region::{ConvexPolyhedron, HalfSpace, CLIP_MARGIN};

use super::TriangleMesh;

/// Vertices within this distance of a plane, prism units, lie on it.
pub const ON_PLANE: f64 = 1e-12;

/// `mesh` ∩ the spinel prism ([`ConvexPolyhedron::prism`]), capped; see the module's
/// guarantees.
pub fn clip_to_prism(mesh: &TriangleMesh) -> TriangleMesh {
    clip_mesh(mesh, &ConvexPolyhedron::prism())
}

/// The volume of `mesh` ∩ `region` (capped, [`clip_mesh`]), or of the whole mesh without a
/// region, by the divergence theorem (prism units³).
pub fn clipped_volume(mesh: &TriangleMesh, region: Option<&ConvexPolyhedron>) -> f64 {
    match region {
        Some(r) => clip_mesh(mesh, r).volume(),
        None => mesh.volume(),
    }
}

/// `mesh` ∩ `region`, capped; see the module's guarantees.
pub fn clip_mesh(mesh: &TriangleMesh, region: &ConvexPolyhedron) -> TriangleMesh {
    if mesh.positions.iter().all(|&p| region.contains(p, ON_PLANE)) {
        return mesh.clone();
    }
    let mut out = TriangleMesh::default();
    for mut part in mesh.components() {
        for face in region.faces() {
            part = clip_plane(part, face);
            if part.triangles.is_empty() {
                break;
            }
        }
        let part = part.subset(&part.triangles);
        let base = out.positions.len() as u32;
        out.positions.extend_from_slice(&part.positions);
        out.normals.extend_from_slice(&part.normals);
        out.triangles
            .extend(part.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    out
}

/// Where a vertex lies against a plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Inside,
    On,
    Outside,
}

/// `mesh` ∩ `half`: triangles split at its plane, the outside dropped, the cut capped.
fn clip_plane(mesh: TriangleMesh, half: &HalfSpace) -> TriangleMesh {
    let side: Vec<Side> = mesh
        .positions
        .iter()
        .map(|&p| {
            let d = half.distance(p);
            if d > ON_PLANE {
                Side::Outside
            } else if d < -ON_PLANE {
                Side::Inside
            } else {
                Side::On
            }
        })
        .collect();
    if !side.contains(&Side::Outside) {
        return mesh;
    }
    if !side.contains(&Side::Inside) {
        return TriangleMesh::default();
    }
    let normals = mesh.normals.len() == mesh.positions.len();
    let mut out = TriangleMesh {
        positions: mesh.positions.clone(),
        normals: mesh.normals.clone(),
        triangles: Vec::with_capacity(mesh.triangles.len()),
    };
    let mesh = &mesh;
    // Vertices on the plane: those classed so, and the new ones.
    let mut on_plane: Vec<bool> = side.iter().map(|&s| s == Side::On).collect();
    let mut cuts: HashMap<(u32, u32), u32> = HashMap::new();
    let mut cut = |out: &mut TriangleMesh, on_plane: &mut Vec<bool>, a: u32, b: u32| -> u32 {
        let (a, b) = (a.min(b), a.max(b));
        *cuts.entry((a, b)).or_insert_with(|| {
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let (fa, fb) = (half.distance(pa), half.distance(pb));
            let t = fa / (fa - fb);
            let p = pa + (pb - pa) * t;
            out.positions.push(p - half.normal * half.distance(p));
            if normals {
                let n = mesh.normals[a as usize].lerp(mesh.normals[b as usize], t);
                out.normals.push(n.try_normalize().unwrap_or(half.normal));
            }
            on_plane.push(true);
            out.positions.len() as u32 - 1
        })
    };
    for &tri in &mesh.triangles {
        let s = tri.map(|i| side[i as usize]);
        if s.iter().all(|&x| x == Side::On) || !s.contains(&Side::Inside) {
            continue;
        }
        if !s.contains(&Side::Outside) {
            out.triangles.push(tri);
            continue;
        }
        // Sutherland–Hodgman on one triangle: at most four corners.
        let mut poly = [0u32; 4];
        let mut n = 0;
        for k in 0..3 {
            let (p, q) = (tri[k], tri[(k + 1) % 3]);
            let (sp, sq) = (s[k], s[(k + 1) % 3]);
            if sp != Side::Outside {
                poly[n] = p;
                n += 1;
            }
            if (sp == Side::Inside && sq == Side::Outside)
                || (sp == Side::Outside && sq == Side::Inside)
            {
                poly[n] = cut(&mut out, &mut on_plane, p, q);
                n += 1;
            }
        }
        fan(&out.positions, &poly[..n], &mut out.triangles);
    }
    cap::close(&mut out, &on_plane, half);
    out
}

/// Triangulates the convex polygon `poly` (3 or 4 corners, counter-clockwise) into `out`;
/// a quadrilateral is cut along its shorter diagonal.
fn fan(positions: &[DVec3], poly: &[u32], out: &mut Vec<[u32; 3]>) {
    match *poly {
        [a, b, c] => out.push([a, b, c]),
        [a, b, c, d] => {
            let p = |i: u32| positions[i as usize];
            if p(a).distance_squared(p(c)) <= p(b).distance_squared(p(d)) {
                out.extend([[a, b, c], [a, c, d]]);
            } else {
                out.extend([[a, b, d], [b, c, d]]);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::shapes::{cuboid, icosphere};

    #[test]
    fn a_box_half_outside_is_cut_and_capped() {
        let m = cuboid(DVec3::new(0.2, 0.1, 0.5), DVec3::new(0.4, 0.2, 1.5));
        let c = clip_to_prism(&m);
        let r = c.check().unwrap();
        assert!((r.volume - 0.2 * 0.1 * 0.5).abs() < 1e-15, "{}", r.volume);
        assert!(c.positions.iter().all(|p| p.z <= 1.0));
        assert!((c.area() - 2.0 * (0.02 + 0.05 + 0.1)).abs() < 1e-14);
    }

    #[test]
    fn inside_is_unchanged_and_outside_is_nothing() {
        let m = icosphere(2, DVec3::new(0.5, 0.3, 0.5), 0.1);
        assert_eq!(clip_to_prism(&m), m);
        let far = icosphere(2, DVec3::new(0.5, 0.3, 1.5), 0.1);
        assert!(clip_to_prism(&far).triangles.is_empty());
    }

    #[test]
    fn a_box_on_a_face_keeps_it_and_one_beyond_it_is_gone() {
        // Its bottom is the Mg face itself: inside, unchanged.
        let m = cuboid(DVec3::new(0.3, 0.1, 0.0), DVec3::new(0.6, 0.3, 0.4));
        let c = clip_to_prism(&m);
        assert!((c.check().unwrap().volume - m.volume()).abs() < 1e-15);
        // Touching the prism from below: nothing of it is inside.
        let below = cuboid(DVec3::new(0.3, 0.1, -0.4), DVec3::new(0.6, 0.3, 0.0));
        assert!(clip_to_prism(&below).triangles.is_empty());
    }
}
