//! Checks of a pattern on its surface, not its control net (a B-spline's net lies outside
//! its surface by design): whether the surface leaves the prism, and by how much; and whether
//! it passes through itself (rings that fold back along the axis do), which makes its
//! tessellation's volume disagree with its thickness integral, so such a pattern is refused.
//!
//! Both look at the surface on a grid [`CHECK_PER_SPAN`] times finer than the control net in
//! each direction, up to [`MAX_CHECK_CELLS`] (the tessellation's own grid kind, so what is
//! checked is what is drawn).

use glam::DVec3;
use robust::{orient3d, Coord3D};

use super::grid::{Grid, GridPositions};
use super::PatternSolid;

/// Grid cells per control-net span in each direction.
pub const CHECK_PER_SPAN: usize = 8;
/// At most this many grid cells in each direction (a 16 × 16 net): the crossing test's time
/// grows with the cells it compares.
pub const MAX_CHECK_CELLS: usize = 128;

/// The check grid of `solid`: its vertices and triangles.
fn check_mesh(solid: &PatternSolid) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let surface = solid.surface();
    let around = surface.u_basis().count();
    let along = surface.v_basis().count() - 1;
    let grid = Grid {
        nu: (CHECK_PER_SPAN * around).min(MAX_CHECK_CELLS),
        nv: (CHECK_PER_SPAN * along).min(MAX_CHECK_CELLS),
    };
    let positions = GridPositions::new(surface, solid.poles(), grid);
    (positions.vertices(), positions.triangles().0)
}

/// The point of the surface farthest outside the prism, with how far (`outside_by` gives
/// the distance of a point), or `None` when the surface stays within `tolerance`.
pub fn farthest_outside(
    solid: &PatternSolid,
    outside_by: impl Fn(DVec3) -> f64,
    tolerance: f64,
) -> Option<(f64, DVec3)> {
    let (vertices, _) = check_mesh(solid);
    vertices
        .into_iter()
        .map(|p| (outside_by(p), p))
        .filter(|(d, _)| *d > tolerance)
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// A point where the surface passes through itself (where an edge of its check mesh crosses
/// a triangle that shares no vertex with it), or `None`.
pub fn self_crossing(solid: &PatternSolid) -> Option<DVec3> {
    let (vertices, triangles) = check_mesh(solid);
    let boxes: Vec<[DVec3; 2]> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| vertices[k as usize]);
            [a.min(b).min(c), a.max(b).max(c)]
        })
        .collect();
    // Sweep along x: each triangle meets only those whose x-range starts within its own.
    let mut order: Vec<usize> = (0..triangles.len()).collect();
    order.sort_by(|&a, &b| boxes[a][0].x.total_cmp(&boxes[b][0].x));
    for (k, &s) in order.iter().enumerate() {
        for &t in &order[k + 1..] {
            if boxes[t][0].x > boxes[s][1].x {
                break;
            }
            let overlap =
                boxes[s][0].cmple(boxes[t][1]).all() && boxes[t][0].cmple(boxes[s][1]).all();
            if !overlap || triangles[s].iter().any(|v| triangles[t].contains(v)) {
                continue;
            }
            let corners = |i: usize| triangles[i].map(|k| vertices[k as usize]);
            if let Some(p) = triangles_cross(corners(s), corners(t)) {
                return Some(p);
            }
        }
    }
    None
}

fn coord(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Where an edge of one triangle passes through the inside of the other (exact signs, by
/// `orient3d`; touching and coplanar cases do not count).
fn triangles_cross(a: [DVec3; 3], b: [DVec3; 3]) -> Option<DVec3> {
    for (tri, other) in [(a, b), (b, a)] {
        for e in 0..3 {
            let (p, q) = (tri[e], tri[(e + 1) % 3]);
            if segment_crosses(p, q, other) {
                return Some(0.5 * (p + q));
            }
        }
    }
    None
}

/// Whether the segment pq passes through the inside of triangle t.
fn segment_crosses(p: DVec3, q: DVec3, t: [DVec3; 3]) -> bool {
    let [a, b, c] = t.map(coord);
    let (p, q) = (coord(p), coord(q));
    let sp = orient3d(a, b, c, p);
    let sq = orient3d(a, b, c, q);
    if sp == 0.0 || sq == 0.0 || (sp > 0.0) == (sq > 0.0) {
        return false;
    }
    let s = [
        orient3d(p, q, a, b),
        orient3d(p, q, b, c),
        orient3d(p, q, c, a),
    ];
    s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_through_a_triangle_crosses_it_and_one_beside_it_does_not() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let (p, q) = (DVec3::new(0.2, 0.2, -1.0), DVec3::new(0.2, 0.2, 1.0));
        assert!(segment_crosses(p, q, t));
        assert!(!segment_crosses(p + DVec3::X, q + DVec3::X, t));
        // Ending on the plane is touching, not crossing.
        assert!(!segment_crosses(p, DVec3::new(0.2, 0.2, 0.0), t));
        let pierced = [p, q, DVec3::new(0.3, 0.3, 1.0)];
        assert!(triangles_cross(t, pierced).is_some());
    }
}
