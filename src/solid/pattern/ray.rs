//! Rays against the exact pattern surface: candidate hits from a fine seed mesh (through a
//! bounding-volume hierarchy), each refined by Newton's method on S(u, v) = o + t·d.

use glam::{DMat3, DVec2, DVec3};

use crate::solid::{Aabb, TriangleMesh};
use crate::spline::tensor::TensorSurface;

/// Triangles per BVH leaf, at most.
const LEAF: usize = 4;
/// Barycentric slack when seeding: a ray through a shared edge or vertex seeds from every
/// triangle around it, so rounding cannot drop a crossing (duplicates merge after Newton).
const SEED_SLACK: f64 = 1e-3;
/// A refined crossing must satisfy |S(u, v) − (o + t·d)| below this (prism units).
const RESIDUAL: f64 = 1e-11;

/// A mesh of the surface that knows the parameters of its triangles' corners.
pub struct SeedMesh {
    pub mesh: TriangleMesh,
    pub params: Vec<[DVec2; 3]>,
    /// Its measured chordal error.
    pub error: f64,
    bvh: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<u32>,
}

struct Node {
    bounds: Aabb,
    /// Leaf: `start..start + count` in `order`; inner: children at `start` and `start + 1`.
    start: u32,
    count: u32,
}

impl SeedMesh {
    pub fn new(mesh: TriangleMesh, params: Vec<[DVec2; 3]>, error: f64) -> SeedMesh {
        let boxes: Vec<Aabb> = mesh
            .triangles
            .iter()
            .map(|t| {
                // Inflated by the chordal error plus a little, so nearby exact crossings seed.
                let b = Aabb::from_points(&t.map(|k| mesh.positions[k as usize]));
                let pad = DVec3::splat(error * 2.0 + 1e-9);
                Aabb {
                    min: b.min - pad,
                    max: b.max + pad,
                }
            })
            .collect();
        let mut order: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
        let mut bvh = vec![Node {
            bounds: Aabb::EMPTY,
            start: 0,
            count: 0,
        }];
        build(&mut bvh, 0, &boxes, &mut order, 0);
        SeedMesh {
            mesh,
            params,
            error,
            bvh,
            order,
        }
    }

    /// Triangles whose (inflated) box the ray's line meets, each with the ray parameter and
    /// barycentric coordinates of the line's hit with the triangle's plane, when that hit is
    /// within [`SEED_SLACK`] of the triangle.
    fn seeds(&self, o: DVec3, d: DVec3, out: &mut Vec<(f64, usize, f64, f64)>) {
        let inv = d.recip();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.bvh[n];
            if !line_meets_box(o, inv, &node.bounds) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.start as usize);
                stack.push(node.start as usize + 1);
                continue;
            }
            let s = node.start as usize;
            for &t in &self.order[s..s + node.count as usize] {
                let [a, b, c] =
                    self.mesh.triangles[t as usize].map(|k| self.mesh.positions[k as usize]);
                if let Some((tt, u, v)) = line_triangle(o, d, a, b, c) {
                    if u >= -SEED_SLACK && v >= -SEED_SLACK && u + v <= 1.0 + SEED_SLACK {
                        out.push((tt, t as usize, u, v));
                    }
                }
            }
        }
    }
}

fn build(bvh: &mut Vec<Node>, node: usize, boxes: &[Aabb], order: &mut [u32], start: usize) {
    let bounds = order
        .iter()
        .fold(Aabb::EMPTY, |b, &t| b.union(boxes[t as usize]));
    if order.len() <= LEAF {
        bvh[node] = Node {
            bounds,
            start: start as u32,
            count: order.len() as u32,
        };
        return;
    }
    let ext = bounds.max - bounds.min;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let key = |t: &u32| boxes[*t as usize].centre()[axis];
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |a, b| key(a).total_cmp(&key(b)));
    let child = bvh.len();
    bvh[node] = Node {
        bounds,
        start: child as u32,
        count: 0,
    };
    for _ in 0..2 {
        bvh.push(Node {
            bounds: Aabb::EMPTY,
            start: 0,
            count: 0,
        });
    }
    let (lo, hi) = order.split_at_mut(mid);
    build(bvh, child, boxes, lo, start);
    build(bvh, child + 1, boxes, hi, start + mid);
}

/// Whether the whole line o + t·d (any t) meets the box (slab test).
fn line_meets_box(o: DVec3, inv: DVec3, b: &Aabb) -> bool {
    let t1 = (b.min - o) * inv;
    let t2 = (b.max - o) * inv;
    let lo = t1.min(t2);
    let hi = t1.max(t2);
    // NaN from 0·∞ (a ray in a slab's plane) counts as a hit: min/max ignore NaN.
    let near = lo.x.max(lo.y).max(lo.z);
    let far = hi.x.min(hi.y).min(hi.z);
    near <= far || near.is_nan() || far.is_nan()
}

/// The line's hit with the plane of triangle abc: (t, barycentric u of b, v of c)
/// (Möller–Trumbore without the inside test). `None` when the line is parallel to it.
fn line_triangle(o: DVec3, d: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() <= 1e-300 || !det.is_finite() {
        return None;
    }
    let s = o - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    Some((t, u, v))
}

/// The crossings of the line o + t·d with the exact surface, t > 0, sorted; `true` where the
/// ray enters (d points against the outward normal `normal(u, v)`).
pub fn crossings(
    surface: &TensorSurface,
    seed: &SeedMesh,
    normal: impl Fn(f64, f64) -> DVec3,
    o: DVec3,
    d: DVec3,
) -> Vec<(f64, bool)> {
    if !(o.is_finite() && d.is_finite()) || d.length_squared() == 0.0 {
        return Vec::new();
    }
    let mut seeds = Vec::new();
    seed.seeds(o, d, &mut seeds);
    let scale = d.length();
    // A seed behind the origin by more than the mesh's error cannot refine to t > 0.
    let behind = (seed.error * 4.0 + 1e-9) / scale;
    let mut hits: Vec<(f64, bool)> = seeds
        .iter()
        .copied()
        .filter(|s| s.0 > -behind)
        .filter_map(|(t, tri, bu, bv)| {
            let [p0, p1, p2] = seed.params[tri];
            let uv = p0 + (p1 - p0) * bu + (p2 - p0) * bv;
            let (t, u, v) = newton(surface, o, d, t, uv.x, uv.y)?;
            (t > 0.0).then(|| (t, normal(u, v).dot(d) < 0.0))
        })
        .collect();
    hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    // The same crossing reached from several seeds: equal t (to far below 1e-9) and facing.
    let tol = 1e-10 * (1.0 + o.length() + scale) / scale;
    hits.dedup_by(|b, a| b.1 == a.1 && (b.0 - a.0).abs() <= tol);
    // From outside the seed mesh's box (a camera), both lists are balanced. Newton found
    // fewer crossings than the seed mesh has: the ray grazes a fold, and both roots of a close
    // pair went to the same one (or nowhere); the mesh's own crossings are then the better
    // answer, within its chordal error instead of 1e-9. (From a point nearer the surface than
    // the mesh's error the mesh may put it on the wrong side, so only from outside.)
    if !seed.bvh[0].bounds.contains(o) {
        let on_mesh = mesh_crossings(seed, &seeds, d, tol);
        if hits.len() < on_mesh.len() {
            hits = on_mesh;
        }
        alternate(&mut hits);
    }
    hits
}

/// The crossings (t > 0, sorted) of the ray with the seed mesh itself: the seeds that lie in
/// their triangle, a crossing through a shared edge or vertex counted once; `true` where the
/// ray enters (against the triangle's counter-clockwise, outward normal).
fn mesh_crossings(
    seed: &SeedMesh,
    seeds: &[(f64, usize, f64, f64)],
    d: DVec3,
    tol: f64,
) -> Vec<(f64, bool)> {
    let mut hits: Vec<(f64, bool)> = seeds
        .iter()
        .filter(|&&(t, _, u, v)| t > 0.0 && u >= 0.0 && v >= 0.0 && u + v <= 1.0)
        .map(|&(t, tri, _, _)| {
            let [a, b, c] = seed.mesh.triangles[tri].map(|k| seed.mesh.positions[k as usize]);
            (t, (b - a).cross(c - a).dot(d) < 0.0)
        })
        .collect();
    hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    hits.dedup_by(|b, a| b.1 == a.1 && (b.0 - a.0).abs() <= tol.max(1e-12));
    hits
}

/// Makes the crossings of a ray that starts outside the solid alternate, entering first:
/// a crossing that repeats the previous one's facing is dropped, and so is a last entering
/// one. Seeds of a ray that grazes the surface find two close roots, and Newton can bring both
/// to the same one; the sliver between them (shorter than the seed mesh's error scale) is then
/// lost, where without this the lone crossing would leave the rest of the ray inside.
fn alternate(hits: &mut Vec<(f64, bool)>) {
    let mut inside = false;
    hits.retain(|&(_, entering)| {
        let keep = entering != inside;
        inside ^= keep;
        keep
    });
    if inside {
        hits.pop();
    }
}

/// Newton's method (damped, Levenberg–Marquardt) on F(u, v, t) = S(u, v) − o − t·d.
/// Returns (t, u, v) when |F| < [`RESIDUAL`].
fn newton(
    surface: &TensorSurface,
    o: DVec3,
    d: DVec3,
    mut t: f64,
    mut u: f64,
    mut v: f64,
) -> Option<(f64, f64, f64)> {
    for _ in 0..40 {
        (u, v) = fold_params(u, v);
        let s = surface.eval_derivs(u, v);
        let f = s.position - o - d * t;
        if f.length() < RESIDUAL {
            return Some((t, u, v));
        }
        let j = DMat3::from_cols(s.du, s.dv, -d);
        let jt = j.transpose();
        let mut a = jt * j;
        // Damping keeps a singular column (∂S/∂u at a pole) from blowing up the step.
        let lambda = 1e-12 * (a.x_axis.x + a.y_axis.y + a.z_axis.z) + 1e-300;
        a.x_axis.x += lambda;
        a.y_axis.y += lambda;
        a.z_axis.z += lambda;
        let step = a.inverse() * (jt * -f);
        if !step.is_finite() {
            return None;
        }
        // Keep each step within a quarter of the parameter domain.
        let limit = 0.25 / step.x.abs().max(step.y.abs()).max(0.25);
        let step = if limit < 1.0 {
            DVec3::new(step.x * limit, step.y * limit, step.z)
        } else {
            step
        };
        u += step.x;
        v += step.y;
        t += step.z;
    }
    None
}

/// Parameters folded into the domain: u modulo 1; a v past a pole continues on the far side
/// of the pole (v → −v, u → u + ½).
fn fold_params(mut u: f64, mut v: f64) -> (f64, f64) {
    if v < 0.0 {
        v = (-v).min(1.0);
        u += 0.5;
    } else if v > 1.0 {
        v = (2.0 - v).max(0.0);
        u += 0.5;
    }
    (u.rem_euclid(1.0), v)
}

#[cfg(test)]
mod tests {
    use super::alternate;

    #[test]
    fn crossings_from_outside_alternate_entering_first() {
        let mut a = vec![(1.0, true), (2.0, false), (3.0, false)];
        alternate(&mut a);
        assert_eq!(a, [(1.0, true), (2.0, false)]);
        let mut b = vec![(1.0, false), (2.0, true), (3.0, false), (4.0, true)];
        alternate(&mut b);
        assert_eq!(b, [(2.0, true), (3.0, false)]);
        let mut c = vec![(1.0, true), (2.0, false), (3.0, true), (4.0, false)];
        alternate(&mut c);
        assert_eq!(c.len(), 4);
    }
}
