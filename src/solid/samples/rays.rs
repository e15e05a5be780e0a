//! Exact ray crossings of a sample solid's surface: the roots of
//! F(t) = W(u(t)) − (s(t) − c(u(t)))² along the ray (DESIGN.md §8, the reference engine).
//!
//! The ray walks the support grid cell by cell (Amanatides–Woo in the domain plane); in each
//! active cell it is clipped to the cell's certified s-range (elsewhere F < 0 for sure), F is
//! sampled, sign changes are refined by the Illinois method to 1e-12 of the ray's length unit
//! and near-zero extrema (a ray grazing the surface) are searched for a hidden pair of roots.

use glam::{DVec2, DVec3};

use super::ClusterSolid;

/// Samples of F per cell crossing, and per cell width of domain travel.
const SAMPLES_PER_CELL: f64 = 12.0;
/// Root accuracy in units of |direction| (prism units for a unit direction).
const ROOT_TOLERANCE: f64 = 1e-12;

pub(super) fn crossings(solid: &ClusterSolid, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
    let frame = solid.frame();
    let (u0, s0) = frame.to_domain(origin);
    let (du, ds) = frame.vector_to_domain(direction);
    let len = direction.length();
    if len.is_nan() || len <= 0.0 || !origin.is_finite() || !direction.is_finite() {
        return vec![];
    }
    let f = |t: f64| solid.field(u0 + du * t).f(s0 + ds * t);
    let mut out = Vec::new();
    // Contiguous runs of t inside certified boxes; F ≤ 0 between runs.
    let mut previous: Option<(f64, f64)> = None;
    for (ta, tb, s_min, s_max) in cell_spans(solid, u0, du) {
        // Clip to the s-slab of the cell.
        let (mut lo, mut hi) = (ta, tb);
        if ds != 0.0 {
            let (a, b) = ((s_min - s0) / ds, (s_max - s0) / ds);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        } else if !(s_min <= s0 && s0 <= s_max) {
            hi = lo - 1.0;
        }
        lo = lo.max(0.0);
        if hi.is_nan() || lo.is_nan() || hi <= lo {
            previous = None;
            continue;
        }
        if previous.is_some_and(|(t, _)| t < lo) {
            previous = None; // a gap: the run restarts outside
        }
        let cell = solid.space().grid().cell;
        let travel = du.length() * (hi - lo) / cell;
        let n = (SAMPLES_PER_CELL * travel.max(1.0)).ceil() as usize;
        let mut samples: Vec<(f64, f64)> = Vec::with_capacity(n + 2);
        if let Some(p) = previous {
            samples.push(p);
        }
        for k in 0..=n {
            let t = lo + (hi - lo) * k as f64 / n as f64;
            if samples.last().is_some_and(|p| p.0 >= t) {
                continue;
            }
            samples.push((t, f(t)));
        }
        for w in samples.windows(2) {
            let ((ta, fa), (tb, fb)) = (w[0], w[1]);
            if (fa > 0.0) != (fb > 0.0) {
                out.push((illinois(&f, ta, fa, tb, fb, len), fb > 0.0));
            }
        }
        for w in samples.windows(3) {
            grazing(&f, w, len, &mut out);
        }
        previous = samples.last().copied();
    }
    out.retain(|(t, _)| *t > 0.0);
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The union of several solids' crossings of one ray (each sorted, as [`crossings`] gives
/// them): the crossings where the ray enters or leaves the union, sorted.
pub(super) fn union(lists: Vec<Vec<(f64, bool)>>) -> Vec<(f64, bool)> {
    if lists.len() == 1 {
        return lists.into_iter().next().unwrap_or_default();
    }
    // Solids the ray starts in: their first crossing leaves.
    let mut depth: i64 = lists
        .iter()
        .filter(|l| l.first().is_some_and(|c| !c.1))
        .count() as i64;
    let mut events: Vec<(f64, bool)> = lists.into_iter().flatten().collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut out = Vec::new();
    for (t, entering) in events {
        let was = depth > 0;
        depth += if entering { 1 } else { -1 };
        if (depth > 0) != was {
            out.push((t, entering));
        }
    }
    out
}

/// Cells of the support grid along the domain ray u0 + t·du, t ≥ 0, as (t_in, t_out, s_min,
/// s_max) for active cells only, in order.
fn cell_spans(solid: &ClusterSolid, u0: DVec2, du: DVec2) -> Vec<(f64, f64, f64, f64)> {
    let g = solid.space().grid();
    let (lo, hi) = (
        g.origin,
        g.origin + DVec2::new(g.nx as f64, g.ny as f64) * g.cell,
    );
    // The ray's t-range inside the grid rectangle.
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..2 {
        if du[k] == 0.0 {
            if u0[k] < lo[k] || u0[k] > hi[k] {
                return vec![];
            }
        } else {
            let (a, b) = ((lo[k] - u0[k]) / du[k], (hi[k] - u0[k]) / du[k]);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    if t1.is_nan() || t0.is_nan() || t1 < t0 {
        return vec![];
    }
    let mut out = Vec::new();
    let start = u0 + du * t0;
    let clamp = |q: f64, n: usize| (q.floor().max(0.0) as usize).min(n - 1);
    let (mut i, mut j) = (
        clamp((start.x - g.origin.x) / g.cell, g.nx),
        clamp((start.y - g.origin.y) / g.cell, g.ny),
    );
    let step = |d: f64| if d > 0.0 { 1i64 } else { -1 };
    let next = |idx: usize, k: usize| {
        let edge = g.origin[k] + (idx as f64 + if du[k] > 0.0 { 1.0 } else { 0.0 }) * g.cell;
        if du[k] == 0.0 {
            f64::INFINITY
        } else {
            (edge - u0[k]) / du[k]
        }
    };
    let mut t = t0;
    loop {
        let (tx, ty) = (next(i, 0), next(j, 1));
        let t_out = tx.min(ty).min(t1);
        if let Some(b) = solid.cell_bound(i, j) {
            if b.active() {
                out.push((t, t_out, b.s_min, b.s_max));
            }
        }
        if t_out >= t1 {
            break;
        }
        t = t_out;
        if tx <= ty {
            let ni = i as i64 + step(du.x);
            if ni < 0 || ni as usize >= g.nx {
                break;
            }
            i = ni as usize;
        } else {
            let nj = j as i64 + step(du.y);
            if nj < 0 || nj as usize >= g.ny {
                break;
            }
            j = nj as usize;
        }
    }
    out
}

/// The root of f in [a, b] (f(a), f(b) of opposite signs) by the Illinois method.
fn illinois(f: &impl Fn(f64) -> f64, a: f64, fa: f64, b: f64, fb: f64, len: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let mut side = 0;
    for _ in 0..200 {
        if (b - a).abs() * len <= ROOT_TOLERANCE {
            break;
        }
        let mut t = a - fa * (b - a) / (fb - fa);
        if !(t > a.min(b) && t < a.max(b)) {
            t = 0.5 * (a + b);
        }
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if (ft > 0.0) == (fb > 0.0) {
            b = t;
            fb = ft;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = t;
            fa = ft;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b)
}

/// Three samples of one sign whose middle is an extremum close to zero: the ray may graze the
/// surface between them. Golden-section search for the extremum; a sign change there gives
/// two roots.
fn grazing(f: &impl Fn(f64) -> f64, w: &[(f64, f64)], len: f64, out: &mut Vec<(f64, bool)>) {
    let [(ta, fa), (_, fm), (tb, fb)] = [w[0], w[1], w[2]];
    let positive = fm > 0.0;
    if (fa > 0.0) != positive || (fb > 0.0) != positive {
        return;
    }
    // Looking for a maximum of F below zero, or a minimum above it.
    let sg = if positive { -1.0 } else { 1.0 };
    let (ga, gm, gb) = (sg * fa, sg * fm, sg * fb);
    if !(gm > ga && gm > gb) || -gm > (gm - ga) + (gm - gb) {
        return;
    }
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (ta, tb);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (sg * f(c), sg * f(d));
    for _ in 0..60 {
        if fc.max(fd) > 0.0 || (b - a) * len <= ROOT_TOLERANCE {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = sg * f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = sg * f(d);
        }
    }
    let (tp, fp) = if fc > fd { (c, fc) } else { (d, fd) };
    if fp > 0.0 {
        let real = |t: f64| f(t);
        let (fa_real, fp_real, fb_real) = (sg * ga, sg * fp, sg * gb);
        let first = illinois(&real, ta, fa_real, tp, fp_real, len);
        let second = illinois(&real, tp, fp_real, tb, fb_real, len);
        // Entering where F turns positive along the ray.
        out.push((first, !positive));
        out.push((second, positive));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_union_of_disjoint_and_nested_stretches() {
        // [1, 2] and [3, 4]; a ray starting inside one ([0, 0.5]) and [1.5, 2.5].
        let u = union(vec![
            vec![(1.0, true), (2.0, false)],
            vec![(3.0, true), (4.0, false)],
        ]);
        assert_eq!(
            u,
            vec![(1.0, true), (2.0, false), (3.0, true), (4.0, false)]
        );
        let u = union(vec![
            vec![(0.5, false), (1.0, true), (2.0, false)],
            vec![(1.5, true), (2.5, false)],
        ]);
        assert_eq!(u, vec![(0.5, false), (1.0, true), (2.5, false)]);
        assert!(union(vec![vec![], vec![]]).is_empty());
    }
}
