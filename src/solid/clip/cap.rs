//! Capping a cut: the loops of a mesh's open edges on a plane, triangulated there so the mesh
//! is closed again.
//!
//! The open edges (each used once more in one direction than in the other) become, reversed,
//! the constraint edges of a constrained Delaunay triangulation on the plane (spade). A
//! region's winding number with respect to those loops changes by one across each of them,
//! so a flood from the outside gives every triangle its number; the cap is the triangles of
//! winding > 0. Loops may nest (holes) or touch at a vertex; the winding handles both.

use std::collections::{HashMap, VecDeque};

use glam::DVec3;
use spade::handles::FixedDirectedEdgeHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::HalfSpace;
use crate::solid::TriangleMesh;

/// Closes `mesh`, whose open edges are the cut by `half`'s plane, with a cap on that plane
/// facing along `half.normal`. Only edges between vertices with `on_plane` set count as
/// open (a defect elsewhere is the input's, and left as it is). The mesh is left as it is
/// when the plane's loops cannot be triangulated (coordinates out of spade's range).
pub(super) fn close(mesh: &mut TriangleMesh, on_plane: &[bool], half: &HalfSpace) {
    // Net count of each edge between vertices on the plane: + in the direction a → b, a < b.
    let mut net: HashMap<(u32, u32), i32> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if on_plane[a as usize] && on_plane[b as usize] {
                *net.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
    }
    // The cap's boundary: each open edge reversed, as often as it is open.
    let mut boundary: Vec<(u32, u32, i32)> = net
        .into_iter()
        .filter(|&(_, n)| n != 0)
        .map(|((a, b), n)| if n > 0 { (b, a, n) } else { (a, b, -n) })
        .collect();
    if boundary.is_empty() {
        return;
    }
    boundary.sort_unstable(); // the same triangulation every time
    let (u, v) = plane_basis(half.normal);
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    // Mesh vertex of each triangulation vertex (by handle index).
    let mut vertex_of: Vec<u32> = Vec::new();
    let mut handle_of: HashMap<u32, spade::handles::FixedVertexHandle> = HashMap::new();
    for &(a, b, _) in &boundary {
        for i in [a, b] {
            if handle_of.contains_key(&i) {
                continue;
            }
            let p = mesh.positions[i as usize];
            let Ok(h) = cdt.insert(Point2::new(p.dot(u), p.dot(v))) else {
                return;
            };
            if vertex_of.len() <= h.index() {
                vertex_of.resize(h.index() + 1, u32::MAX);
            }
            // Two vertices at one point: the first stands for both.
            if vertex_of[h.index()] == u32::MAX {
                vertex_of[h.index()] = i;
            }
            handle_of.insert(i, h);
        }
    }
    let mut count: HashMap<FixedDirectedEdgeHandle, i32> = HashMap::new();
    for &(a, b, n) in &boundary {
        // Loops that cross (a mesh that intersects itself) are split where they do.
        for e in cdt.add_constraint_and_split(handle_of[&a], handle_of[&b], |p| p) {
            *count.entry(e).or_default() += n;
        }
    }
    // Vertices made where loops crossed: new mesh vertices on the plane.
    let normals = mesh.normals.len() == mesh.positions.len();
    for vh in cdt.vertices() {
        let k = vh.fix().index();
        if vertex_of.len() <= k {
            vertex_of.resize(k + 1, u32::MAX);
        }
        if vertex_of[k] == u32::MAX {
            let p = vh.position();
            vertex_of[k] = mesh.positions.len() as u32;
            mesh.positions
                .push(u * p.x + v * p.y + half.normal * half.offset);
            if normals {
                mesh.normals.push(half.normal);
            }
        }
    }
    let net_of = |e: FixedDirectedEdgeHandle| -> i32 {
        count.get(&e).copied().unwrap_or(0) - count.get(&e.rev()).copied().unwrap_or(0)
    };
    // Winding by flood: a face on the left of a boundary edge is one more than on its right.
    let mut winding: Vec<Option<i32>> = vec![None; cdt.num_all_faces()];
    let mut queue = VecDeque::new();
    for e in cdt.directed_edges() {
        if e.face().is_outer() {
            if let Some(inner) = e.rev().face().as_inner() {
                let w = -net_of(e.fix());
                let slot = &mut winding[inner.fix().index()];
                if slot.is_none() {
                    *slot = Some(w);
                    queue.push_back(inner.fix());
                }
            }
        }
    }
    while let Some(f) = queue.pop_front() {
        let w = winding[f.index()].unwrap_or(0);
        for e in cdt.face(f).adjacent_edges() {
            if let Some(g) = e.rev().face().as_inner() {
                let slot = &mut winding[g.fix().index()];
                if slot.is_none() {
                    *slot = Some(w - net_of(e.fix()));
                    queue.push_back(g.fix());
                }
            }
        }
    }
    for f in cdt.inner_faces() {
        if winding[f.fix().index()].unwrap_or(0) > 0 {
            let t = f.vertices().map(|vh| vertex_of[vh.fix().index()]);
            if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
                mesh.triangles.push(t);
            }
        }
    }
}

/// Unit vectors u, v spanning the plane of unit normal `n`, with u × v = n (so a polygon
/// counter-clockwise in (u, v) faces along n).
fn plane_basis(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = helper.cross(n).normalize();
    (u, n.cross(u))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_basis_faces_along_the_normal() {
        for n in [
            DVec3::X,
            DVec3::NEG_Z,
            DVec3::new(0.3, -0.5, 0.8).normalize(),
        ] {
            let (u, v) = plane_basis(n);
            assert!((u.cross(v) - n).length() < 1e-15, "{n}");
            assert!(u.dot(n).abs() < 1e-15 && v.dot(n).abs() < 1e-15);
        }
    }

    #[test]
    fn a_square_with_a_hole_is_capped_around_it() {
        // Open edges of a mesh seen from above (+z), as the kept side would leave them: the
        // outer square clockwise, the hole counter-clockwise; the cap goes the other way.
        let mut mesh = TriangleMesh::default();
        let square = |mesh: &mut TriangleMesh, lo: f64, hi: f64| {
            let base = mesh.positions.len() as u32;
            for (x, y) in [(lo, lo), (hi, lo), (hi, hi), (lo, hi)] {
                mesh.positions.push(DVec3::new(x, y, 1.0));
            }
            base
        };
        let o = square(&mut mesh, 0.0, 1.0);
        let i = square(&mut mesh, 0.4, 0.6);
        // Triangles that only carry the open edges (their third corner below the plane).
        mesh.positions.push(DVec3::new(0.5, 0.5, 0.0));
        let apex = mesh.positions.len() as u32 - 1;
        for k in 0..4 {
            mesh.triangles.push([o + (k + 1) % 4, o + k, apex]);
            mesh.triangles.push([i + k, i + (k + 1) % 4, apex]);
        }
        let on_plane: Vec<bool> = mesh.positions.iter().map(|p| p.z == 1.0).collect();
        let before = mesh.triangles.len();
        close(
            &mut mesh,
            &on_plane,
            &HalfSpace::new(DVec3::Z, 1.0).unwrap(),
        );
        let cap = &mesh.triangles[before..];
        let area: f64 = cap
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
                (b - a).cross(c - a).z * 0.5
            })
            .sum();
        // 1 − 0.2², every triangle facing up.
        assert!((area - 0.96).abs() < 1e-12, "{area}");
        assert!(cap.iter().all(|t| {
            let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
            (b - a).cross(c - a).z > 0.0
        }));
    }
}
