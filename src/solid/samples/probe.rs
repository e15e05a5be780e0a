//! Exact-surface probes for the tessellation of a sample solid (DESIGN.md §4, §5): rim
//! vertices on W = 0, and upper bounds on the distance from a mesh point to the surface
//! F(u, s) = W(u) − (s − c(u))² = 0, in domain coordinates (the frame is orthonormal, so these
//! are prism distances too).

use glam::{DVec2, DVec3};

use super::{ClusterSolid, Field};

/// A rim root is accepted once the next Newton step along the edge would move it less than
/// this fraction of the requested chordal error (or [`RIM_TOLERANCE_FLOOR`] domain units,
/// whichever is larger). The surface is vertical on the rim, so this also bounds the rim
/// vertex's distance from the surface: a ten-thousandth of the error the mesh may have.
const RIM_TOLERANCE: f64 = 1e-4;
/// The smallest tolerance of a rim root, domain units (for requests of about 0).
const RIM_TOLERANCE_FLOOR: f64 = 1e-13;
/// Most steps on the cubic that starts a rim root's Newton iteration (no field is evaluated).
const HERMITE_ITERATIONS: usize = 40;
/// Most field evaluations per rim root (from the cubic's root, one or two are needed).
const RIM_ITERATIONS: usize = 60;
/// A Newton projection stops once the first-order distance left is below this fraction of
/// the requested error (the bound then overstates the distance by at most that much).
const PROJECTION_TOLERANCE: f64 = 0.02;
/// A Newton projection whose bound already meets the request stops once the first-order
/// distance left is below this fraction of it: the bound's second-order term, about that
/// distance squared over the surface's radius of curvature, is then negligible.
const PROJECTION_SETTLED: f64 = 0.25;
/// Most Newton steps of a projection.
const PROJECTION_ITERATIONS: usize = 12;

/// A point of the rim W = 0 with the fields there.
#[derive(Debug, Clone, Copy)]
pub(super) struct Rim {
    pub u: DVec2,
    pub field: Field,
}

/// The root of W on the segment ua–ub, where exactly one end has W > 0 (each end given with
/// its fields), to within [`RIM_TOLERANCE`] of `max_error`: Newton steps along the segment,
/// kept inside the sign bracket (a bisection step replaces any that leaves it), from the root
/// of the cubic with W's values and slopes at both ends ([`hermite_root`]) — exact where W is
/// one quadratic piece along the segment, so that one or two steps are left.
pub(super) fn rim_root(
    solid: &ClusterSolid,
    (ua, fa): (DVec2, &Field),
    (ub, fb): (DVec2, &Field),
    max_error: f64,
) -> Rim {
    let edge = ub - ua;
    let length = edge.length();
    let tolerance = (RIM_TOLERANCE * max_error).max(RIM_TOLERANCE_FLOOR);
    // W(t0) > 0 exactly when W(0) > 0; W(t1) the other way.
    let inside0 = fa.w > 0.0;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let mut t = hermite_root(fa.w, fa.grad_w.dot(edge), fb.w, fb.grad_w.dot(edge));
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
        if (next - t).abs() * length <= tolerance || hi - lo <= f64::EPSILON {
            break;
        }
        t = next;
    }
    Rim {
        u: ua.lerp(ub, best.0),
        field: best.1,
    }
}

/// The root in [0, 1] of the cubic with values `w0`, `w1` and slopes `m0`, `m1` at 0 and 1,
/// whose end values differ in sign (one may be 0): safeguarded Newton steps from the secant
/// root, bisection where a step leaves the bracket.
fn hermite_root(w0: f64, m0: f64, w1: f64, m1: f64) -> f64 {
    let cubic = |t: f64| {
        let (t2, t3) = (t * t, t * t * t);
        let value = w0 * (2.0 * t3 - 3.0 * t2 + 1.0)
            + m0 * (t3 - 2.0 * t2 + t)
            + w1 * (3.0 * t2 - 2.0 * t3)
            + m1 * (t3 - t2);
        let slope = w0 * (6.0 * t2 - 6.0 * t)
            + m0 * (3.0 * t2 - 4.0 * t + 1.0)
            + w1 * (6.0 * t - 6.0 * t2)
            + m1 * (3.0 * t2 - 2.0 * t);
        (value, slope)
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut t = if w0 != w1 {
        (w0 / (w0 - w1)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    for _ in 0..HERMITE_ITERATIONS {
        let (h, dh) = cubic(t);
        if h == 0.0 || !h.is_finite() {
            break;
        }
        // `lo` keeps the sign of w0, `hi` the other.
        if (h > 0.0) == (w0 > 0.0) {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t - h / dh;
        let next = if dh != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-12 {
            return next;
        }
        t = next;
    }
    t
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
        if let Some(d) = projected_distance(solid, u, s, *field, max_error) {
            best = best.min(d);
        }
    }
    best
}

/// Newton projection of (u, s) onto F = 0 along ∇F; returns the distance travelled plus the
/// first-order distance |F|/|∇F| left (an upper bound to that order) once what is left is
/// below [`PROJECTION_TOLERANCE`] of `max_error` — or below [`PROJECTION_SETTLED`] of it when
/// the bound already meets `max_error` — or `None` if it does not settle.
fn projected_distance(
    solid: &ClusterSolid,
    u0: DVec2,
    s0: f64,
    mut field: Field,
    max_error: f64,
) -> Option<f64> {
    let tolerance = (PROJECTION_TOLERANCE * max_error).max(1e-13);
    let settled = PROJECTION_SETTLED * max_error;
    let (mut u, mut s) = (u0, s0);
    for _ in 0..PROJECTION_ITERATIONS {
        let f = field.f(s);
        let (gu, gs) = field.grad_f(s);
        let g = (gu.length_squared() + gs * gs).sqrt();
        if g.is_nan() || g <= 0.0 {
            return None;
        }
        let left = f.abs() / g;
        let bound = DVec3::new(u.x - u0.x, u.y - u0.y, s - s0).length() + left;
        if left <= tolerance || (left <= settled && bound <= max_error) {
            return Some(bound);
        }
        u -= gu * (f / (g * g));
        s -= gs * (f / (g * g));
        field = solid.field(u);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::hermite_root;

    /// W(t) and W′(t) of a polynomial with coefficients `c` (constant first).
    fn poly(c: &[f64], t: f64) -> (f64, f64) {
        let value = c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
        let slope = c
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, &ck)| acc * t + k as f64 * ck);
        (value, slope)
    }

    #[test]
    fn the_cubic_root_is_exact_for_one_quadratic_or_cubic_piece() {
        // One root in (0, 1) each: a quadratic (either end inside), a line, a cubic.
        let cases: [&[f64]; 4] = [
            &[0.09, -0.8, 0.5],      // roots 0.122 and 1.478
            &[-0.09, 0.8, -0.5],     // the same, negated
            &[0.71, -1.0, 0.0, 0.0], // linear
            &[0.2, -1.5, 1.0, 0.2],  // 0.2 t³ + t² − 1.5 t + 0.2
        ];
        for c in cases {
            let (w0, m0) = poly(c, 0.0);
            let (w1, m1) = poly(c, 1.0);
            assert!(w0 * w1 < 0.0, "{c:?}");
            let t = hermite_root(w0, m0, w1, m1);
            assert!(
                poly(c, t).0.abs() < 1e-12,
                "{c:?}: W({t}) = {}",
                poly(c, t).0
            );
        }
    }

    #[test]
    fn the_cubic_root_stays_in_the_bracket_whatever_the_slopes() {
        // Slopes that do not fit the values (W is not one piece): the answer is still a point
        // of the segment where the cubic changes sign, never a step outside it.
        for (w0, m0, w1, m1) in [
            (1.0, 50.0, -1.0, 50.0),
            (1.0, -50.0, -1.0, -50.0),
            (0.0, 1.0, -1.0, 0.0),
            (1e-300, 0.0, -1e-300, 0.0),
            (2.0, 0.0, -0.5, 0.0),
        ] {
            let t = hermite_root(w0, m0, w1, m1);
            assert!((0.0..=1.0).contains(&t), "{t}");
        }
    }
}
