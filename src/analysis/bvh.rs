//! A bounding-volume hierarchy over the triangles of a mesh, for the two queries classification
//! needs: the nearest triangle to a point, and the triangles a ray along +x may cross.
//!
//! # Guarantees
//! - every triangle of the mesh is in exactly one leaf, and every node's box contains the
//!   boxes of its triangles (boxes are the exact min/max of the vertex coordinates, so the
//!   closed-box tests below never miss a triangle a point touches);
//! - the tree depends only on the mesh, not on thread count (median splits with ties broken by
//!   triangle index).

use glam::DVec3;

use crate::solid::{Aabb, TriangleMesh};

/// Triangles a leaf holds at most.
const LEAF_SIZE: usize = 4;

#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    /// Leaf: first triangle in `triangles`. Inner node: index of the second child (the first
    /// child is the next node).
    first: u32,
    /// Leaf: number of triangles (> 0). Inner node: 0.
    count: u32,
}

/// A BVH over a mesh's triangles, with the vertex positions copied in leaf order.
#[derive(Debug, Clone)]
pub struct TriangleBvh {
    nodes: Vec<Node>,
    /// Triangle corners in leaf order.
    triangles: Vec<[DVec3; 3]>,
}

fn triangle_bounds(t: &[DVec3; 3]) -> Aabb {
    Aabb::from_points(t.iter())
}

impl TriangleBvh {
    /// Builds the tree. Triangles with out-of-range indices are left out (a mesh that passed
    /// [`TriangleMesh::check`] has none).
    pub fn new(mesh: &TriangleMesh) -> TriangleBvh {
        let n = mesh.positions.len();
        let mut tris: Vec<([DVec3; 3], DVec3, u32)> = mesh
            .triangles
            .iter()
            .enumerate()
            .filter(|(_, t)| t.iter().all(|&i| (i as usize) < n))
            .map(|(k, t)| {
                let c = t.map(|i| mesh.positions[i as usize]);
                (c, (c[0] + c[1] + c[2]) / 3.0, k as u32)
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF_SIZE + 1);
        if !tris.is_empty() {
            build(&mut nodes, &mut tris, 0);
        }
        TriangleBvh {
            nodes,
            triangles: tris.into_iter().map(|(c, _, _)| c).collect(),
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Calls `f` with every triangle whose closed box contains the ray `p + t·x̂, t ≥ 0` in its
    /// y and z range and reaches `p.x` (a superset of the triangles the ray can touch).
    pub fn for_each_on_x_ray(&self, p: DVec3, mut f: impl FnMut(&[DVec3; 3])) {
        if self.nodes.is_empty() {
            return;
        }
        let hit = |b: &Aabb| {
            b.max.x >= p.x && b.min.y <= p.y && p.y <= b.max.y && b.min.z <= p.z && p.z <= b.max.z
        };
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self.nodes[i];
            if !hit(&node.bounds) {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                self.triangles[range].iter().for_each(&mut f);
            } else {
                stack.push(node.first as usize);
                stack.push(i + 1);
            }
        }
    }

    /// The distance from `p` to the nearest point of any triangle (∞ for an empty mesh).
    pub fn distance(&self, p: DVec3) -> f64 {
        if self.nodes.is_empty() {
            return f64::INFINITY;
        }
        let mut best = f64::INFINITY;
        let mut stack = vec![(0usize, box_distance2(&self.nodes[0].bounds, p))];
        while let Some((i, d2)) = stack.pop() {
            if d2 >= best {
                continue;
            }
            let node = self.nodes[i];
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for t in &self.triangles[range] {
                    best = best.min((closest_point_on_triangle(p, t) - p).length_squared());
                }
            } else {
                let (a, b) = (i + 1, node.first as usize);
                let (da, db) = (
                    box_distance2(&self.nodes[a].bounds, p),
                    box_distance2(&self.nodes[b].bounds, p),
                );
                // Nearer child last, so it is searched first and prunes the other.
                if da <= db {
                    stack.push((b, db));
                    stack.push((a, da));
                } else {
                    stack.push((a, da));
                    stack.push((b, db));
                }
            }
        }
        best.sqrt()
    }
}

/// Appends the subtree over `tris` to `nodes`; `offset` is the position of `tris[0]` in the
/// final leaf order.
fn build(nodes: &mut Vec<Node>, tris: &mut [([DVec3; 3], DVec3, u32)], offset: usize) {
    let bounds = tris
        .iter()
        .fold(Aabb::EMPTY, |b, t| b.union(triangle_bounds(&t.0)));
    let me = nodes.len();
    nodes.push(Node {
        bounds,
        first: offset as u32,
        count: tris.len() as u32,
    });
    if tris.len() <= LEAF_SIZE {
        return;
    }
    let centroids = Aabb::from_points(tris.iter().map(|t| &t.1));
    let extent = centroids.max - centroids.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = tris.len() / 2;
    tris.select_nth_unstable_by(mid, |a, b| {
        a.1[axis].total_cmp(&b.1[axis]).then(a.2.cmp(&b.2))
    });
    let (left, right) = tris.split_at_mut(mid);
    build(nodes, left, offset);
    let second = nodes.len();
    build(nodes, right, offset + mid);
    nodes[me].first = second as u32;
    nodes[me].count = 0;
}

/// Squared distance from `p` to the closed box (0 inside).
fn box_distance2(b: &Aabb, p: DVec3) -> f64 {
    let d = (b.min - p).max(p - b.max).max(DVec3::ZERO);
    d.length_squared()
}

/// The point of the closed triangle nearest to `p` (Ericson, *Real-Time Collision Detection*
/// §5.1.5, by Voronoi regions). Degenerate triangles fall through to an edge or vertex.
pub fn closest_point_on_triangle(p: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() <= 0.0 || denom.is_nan() {
        // Degenerate triangle: the nearest of its edges.
        let seg = |u: DVec3, v: DVec3| {
            let d = v - u;
            let l2 = d.length_squared();
            let s = if l2 > 0.0 {
                ((p - u).dot(d) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            u + d * s
        };
        return [seg(a, b), seg(b, c), seg(c, a)]
            .into_iter()
            .min_by(|x, y| {
                (*x - p)
                    .length_squared()
                    .total_cmp(&(*y - p).length_squared())
            })
            .unwrap_or(a);
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::mesh::tests::cube;

    #[test]
    fn closest_points_by_region() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let cases = [
            (DVec3::new(0.2, 0.2, 1.0), DVec3::new(0.2, 0.2, 0.0)),
            (DVec3::new(-1.0, -1.0, 0.0), DVec3::ZERO),
            (DVec3::new(2.0, -0.5, 0.0), DVec3::X),
            (DVec3::new(0.5, -1.0, 3.0), DVec3::new(0.5, 0.0, 0.0)),
            (DVec3::new(1.0, 1.0, 0.0), DVec3::new(0.5, 0.5, 0.0)),
            (DVec3::new(-2.0, 0.5, 0.0), DVec3::new(0.0, 0.5, 0.0)),
        ];
        for (p, want) in cases {
            let got = closest_point_on_triangle(p, &t);
            assert!((got - want).length() < 1e-15, "{p} → {got}, want {want}");
        }
        // A degenerate (collinear) triangle behaves as its longest edge.
        let flat = [DVec3::ZERO, DVec3::X, DVec3::X * 2.0];
        let got = closest_point_on_triangle(DVec3::new(1.5, 1.0, 0.0), &flat);
        assert!((got - DVec3::new(1.5, 0.0, 0.0)).length() < 1e-15);
    }

    #[test]
    fn distance_matches_brute_force() {
        let mut mesh = cube();
        let mut other = cube();
        other.positions.iter_mut().for_each(|p| *p = *p * 0.5 + 2.0);
        mesh.append(&other);
        let bvh = TriangleBvh::new(&mesh);
        assert_eq!(bvh.triangle_count(), 24);
        let mut s = 1u64;
        for _ in 0..500 {
            let mut r = || {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 1.0
            };
            let p = DVec3::new(r(), r(), r());
            let brute = mesh
                .triangles
                .iter()
                .map(|t| {
                    let c = t.map(|i| mesh.positions[i as usize]);
                    (closest_point_on_triangle(p, &c) - p).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(bvh.distance(p), brute, "{p}");
        }
    }
}
