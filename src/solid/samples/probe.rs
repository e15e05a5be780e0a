//! Exact-surface probes for the tessellation of a sample solid (DESIGN.md §4, §5): rim
//! vertices on W = 0, and upper bounds on the distance from a mesh point to the surface
//! F(u, s) = W(u) − (s − c(u))² = 0, in domain coordinates (the frame is orthonormal, so these
//! are prism distances too).

use glam::{DVec2, DVec3};

use super::{ClusterSolid, Field};

/// A rim root is accepted once the next Newton step along the edge would move it less than
/// this (domain units): far below any chordal error, and since the surface is vertical on
/// the rim, also the rim vertex's distance from the surface.
const RIM_TOLERANCE: f64 = 1e-13;
/// Most field evaluations per rim root (the safeguarded Newton iteration needs two or three).
const RIM_ITERATIONS: usize = 60;
/// A Newton projection stops once the first-order distance left is below this fraction of
/// the requested error (the bound then overstates the distance by at most that much).
const PROJECTION_TOLERANCE: f64 = 0.02;
/// Most Newton steps of a projection.
const PROJECTION_ITERATIONS: usize = 12;

/// A point of the rim W = 0 with the fields there.
#[derive(Debug, Clone, Copy)]
pub(super) struct Rim {
    pub u: DVec2,
    pub field: Field,
}

/// The root of W on the segment ua–ub, where exactly one end has W > 0 (`fa`, `fb` are the
/// fields at the ends): Newton steps along the segment, kept inside the sign bracket (a
/// bisection step replaces any that leaves it), from the secant point.
pub(super) fn rim_root(solid: &ClusterSolid, ua: DVec2, fa: &Field, ub: DVec2, fb: &Field) -> Rim {
    let edge = ub - ua;
    let length = edge.length();
    // W(t0) > 0 exactly when W(0) > 0; W(t1) the other way.
    let inside0 = fa.w > 0.0;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let mut t = if fb.w != fa.w {
        (fa.w / (fa.w - fb.w)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mut best = if fa.w.abs() <= fb.w.abs() {
        (0.0, *fa)
    } else {
        (1.0, *fb)
    };
    for _ in 0..RIM_ITERATIONS {
        let field = solid.field(ua.lerp(ub, t));
        let w = field.w;
        best = (t, field);
        if w == 0.0 || !w.is_finite() {
            break;
        }
        if (w > 0.0) == inside0 {
            t0 = t;
        } else {
            t1 = t;
        }
        let slope = field.grad_w.dot(edge);
        let newton = t - w / slope;
        let (lo, hi) = (t0.min(t1), t0.max(t1));
        let next = if slope != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (t0 + t1)
        };
        if (next - t).abs() * length <= RIM_TOLERANCE || hi - lo <= f64::EPSILON {
            break;
        }
        t = next;
    }
    Rim {
        u: ua.lerp(ub, best.0),
        field: best.1,
    }
}

/// An upper bound on the distance from the mesh point (u, s) to the exact surface, given
/// the fields at u and the mesh vertices `verts` near it (on the surface, as (u₁, u₂, s)):
/// the nearest of them, the surface point on the same vertical on the same `sheet` (+1 top,
/// −1 bottom) and, when those are over `max_error`, the end of a Newton projection onto
/// F = 0. Bounds at or below `max_error` are not tightened (a mesh's error is reported as the
/// largest bound, which then stays within the request).
pub(super) fn distance_bound(
    solid: &ClusterSolid,
    u: DVec2,
    s: f64,
    field: &Field,
    sheet: f64,
    verts: &[DVec3],
    max_error: f64,
) -> f64 {
    let p = DVec3::new(u.x, u.y, s);
    let mut best = verts
        .iter()
        .map(|v| v.distance(p))
        .fold(f64::INFINITY, f64::min);
    if field.w > 0.0 {
        best = best.min((s - (field.c + sheet * field.w.sqrt())).abs());
    }
    if best > max_error {
        if let Some(d) = projected_distance(solid, u, s, *field, PROJECTION_TOLERANCE * max_error) {
            best = best.min(d);
        }
    }
    best
}

/// Newton projection of (u, s) onto F = 0 along ∇F; returns the distance travelled plus the
/// first-order distance |F|/|∇F| left, once that is below `tolerance` (an upper bound to
/// that order), or `None` if it does not settle.
fn projected_distance(
    solid: &ClusterSolid,
    u0: DVec2,
    s0: f64,
    mut field: Field,
    tolerance: f64,
) -> Option<f64> {
    let (mut u, mut s) = (u0, s0);
    for _ in 0..PROJECTION_ITERATIONS {
        let f = field.f(s);
        let (gu, gs) = field.grad_f(s);
        let g = (gu.length_squared() + gs * gs).sqrt();
        if g.is_nan() || g <= 0.0 {
            return None;
        }
        let left = f.abs() / g;
        if left <= tolerance.max(1e-13) {
            return Some(DVec3::new(u.x - u0.x, u.y - u0.y, s - s0).length() + left);
        }
        u -= gu * (f / (g * g));
        s -= gs * (f / (g * g));
        field = solid.field(u);
    }
    None
}
