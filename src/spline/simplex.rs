//! Bivariate simplex splines M(u|V) by Micchelli's recurrence (DESIGN.md §4).
//!
//! For a knot set V of n+3 points in the plane, M(·|V) is a piecewise polynomial of degree n
//! supported on the convex hull of V, with ∫M = 1/((n+1)(n+2)):
//! - three knots: M(u|a,b,c) = 1/|d(a,b,c)| on the half-open triangle [a,b,c), 0 elsewhere
//!   (d = twice the signed area);
//! - more knots: M(u|V) = Σⱼ λⱼ(u|W) M(u|V∖{wⱼ}) for a non-collinear W = {w₀,w₁,w₂} ⊂ V, λ the
//!   barycentric coordinates of u in W. W is a triangle of V that contains u (the one of largest
//!   |d|), so every term is non-negative and nothing cancels.
//!
//! **Half-open rule.** A point belongs to a triangle when `u + ε·(1, η)` lies in its interior
//! for all small ε ≫ η > 0. Every side test goes through the exact orientation predicate
//! (`robust::orient2d`), and ties on a knot line are broken by that fixed direction, so every
//! point of the plane is assigned to exactly one side of every knot line. Consequently the
//! recurrence returns the limit of M from that direction, which is M itself wherever M is
//! continuous (degree ≥ 1 with knots in general position), and identities such as partition of
//! unity hold exactly on knot lines, at knots and at vertices.
//!
//! **Memoization.** Sub-results are keyed by knot subset (a bitmask over at most
//! [`MAX_KNOTS`] knots) in a [`SimplexScratch`], reset per evaluation point by a generation
//! stamp, so a family of knot sets over the same knots (a DMS triangle's β sets) shares them.

use glam::{DMat2, DVec2};

/// Largest number of knots in one [`KnotFrame`] (three degree-3 clouds).
pub const MAX_KNOTS: usize = 12;

/// Twice the signed area of (a, b, c), positive counter-clockwise; exact in sign.
#[inline]
pub fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(coord(a), coord(b), coord(c))
}

#[inline]
fn coord(p: DVec2) -> robust::Coord<f64> {
    robust::Coord { x: p.x, y: p.y }
}

/// Index of the triple i < j < l in the combinatorial number system.
#[inline]
fn triple_index(i: usize, j: usize, l: usize) -> usize {
    l * (l - 1) * (l - 2) / 6 + j * (j - 1) / 2 + i
}

/// Sign, in the half-open rule, of moving off the directed line a→b in direction (1, η):
/// the sign of (b − a) × (1, η). Exact: only signs of coordinate differences are used.
#[inline]
fn tie_break(a: DVec2, b: DVec2) -> f64 {
    if b.y != a.y {
        -(b.y - a.y).signum()
    } else {
        (b.x - a.x).signum()
    }
}

/// Knots shared by many evaluations, with the data that does not depend on the point.
///
/// # Guarantees
/// At most [`MAX_KNOTS`] knots; `d(i, j, l)` is `orient(kᵢ, kⱼ, kₗ)` with exact sign.
#[derive(Debug, Clone)]
pub struct KnotFrame {
    knots: Vec<DVec2>,
    /// d(kᵢ, kⱼ, kₗ) for i < j < l, by [`triple_index`].
    d: Vec<f64>,
    /// Prepared knot subsets (sorted by mask) with their non-degenerate triples by
    /// decreasing |d|, ties in enumeration order, so the first that contains the point is
    /// the one [`KnotFrame::containing_triangle`] wants.
    orders: Vec<(u16, Vec<[u8; 3]>)>,
}

impl KnotFrame {
    /// A frame over `knots` (at most [`MAX_KNOTS`]; extra knots are an error of the caller and
    /// are dropped).
    pub fn new(knots: &[DVec2]) -> KnotFrame {
        let knots: Vec<DVec2> = knots.iter().copied().take(MAX_KNOTS).collect();
        let k = knots.len();
        let mut d = vec![
            0.0;
            if k >= 3 {
                triple_index(k - 3, k - 2, k - 1) + 1
            } else {
                0
            }
        ];
        for l in 2..k {
            for j in 1..l {
                for i in 0..j {
                    d[triple_index(i, j, l)] = orient(knots[i], knots[j], knots[l]);
                }
            }
        }
        KnotFrame {
            knots,
            d,
            orders: vec![],
        }
    }

    /// Sorts the triples of `masks` and of all their subsets of four or more knots once, so
    /// that evaluations there test triples largest first and stop at the first hit (the
    /// search dominated evaluation time). Results are the same as without.
    pub fn prepare(&mut self, masks: &[u16]) {
        let mut todo: Vec<u16> = masks.to_vec();
        let mut done = std::collections::BTreeMap::new();
        while let Some(mask) = todo.pop() {
            if mask.count_ones() < 4 || done.contains_key(&mask) {
                continue;
            }
            let idx = bits(mask);
            let mut triples: Vec<([u8; 3], f64)> = vec![];
            for c in 2..idx.len() {
                for b in 1..c {
                    for a in 0..b {
                        let (i, j, l) = (idx[a], idx[b], idx[c]);
                        let d = self.d[triple_index(i, j, l)];
                        if d != 0.0 {
                            triples.push(([i as u8, j as u8, l as u8], d.abs()));
                        }
                    }
                }
            }
            triples.sort_by(|x, y| y.1.total_cmp(&x.1));
            done.insert(mask, triples.into_iter().map(|t| t.0).collect());
            for &k in &idx {
                todo.push(mask & !(1u16 << k));
            }
        }
        self.orders.extend(done);
        self.orders.sort_by_key(|o| o.0);
        self.orders.dedup_by_key(|o| o.0);
    }

    pub fn knots(&self) -> &[DVec2] {
        &self.knots
    }

    /// d(kᵢ, kⱼ, kₗ) for any distinct i, j, l (sign follows the permutation).
    pub fn d(&self, i: usize, j: usize, l: usize) -> f64 {
        let (mut a, mut b, mut c) = (i, j, l);
        let mut sign = 1.0;
        if a > b {
            std::mem::swap(&mut a, &mut b);
            sign = -sign;
        }
        if b > c {
            std::mem::swap(&mut b, &mut c);
            sign = -sign;
        }
        if a > b {
            std::mem::swap(&mut a, &mut b);
            sign = -sign;
        }
        sign * self.d[triple_index(a, b, c)]
    }

    /// Mask of all knots.
    pub fn full_mask(&self) -> u16 {
        ((1u32 << self.knots.len()) - 1) as u16
    }

    /// Prepares `scratch` for evaluations at `u`: side tests against every knot line.
    pub fn locate(&self, u: DVec2, scratch: &mut SimplexScratch) {
        let k = self.knots.len();
        scratch.next_generation();
        scratch.u = u;
        for i in 0..k {
            for j in (i + 1)..k {
                let o = orient(self.knots[i], self.knots[j], u);
                scratch.side[i * MAX_KNOTS + j] = o;
                scratch.side[j * MAX_KNOTS + i] = -o;
            }
        }
    }

    /// M(u|S) and its gradient for the knot subset `mask`, at the point last passed to
    /// [`KnotFrame::locate`].
    pub fn value_gradient(&self, mask: u16, s: &mut SimplexScratch) -> (f64, DVec2) {
        let m = mask as usize;
        if s.stamp[m] == s.generation {
            return (s.value[m], s.gradient[m]);
        }
        let r = self.compute(mask, s);
        s.stamp[m] = s.generation;
        s.value[m] = r.0;
        s.gradient[m] = r.1;
        r
    }

    /// The Hessian of M(·|S) at the located point: n Σⱼ ∇λⱼ ⊗ ∇M(u|S∖wⱼ), symmetrized.
    pub fn hessian(&self, mask: u16, s: &mut SimplexScratch) -> DMat2 {
        let n = mask.count_ones() as i32 - 3;
        if n < 2 {
            return DMat2::ZERO;
        }
        let Some(w) = self.containing_triangle(mask, s) else {
            return DMat2::ZERO;
        };
        let mut h = DMat2::ZERO;
        for (j, gl) in self.lambda_gradients(w).into_iter().enumerate() {
            let (_, g) = self.value_gradient(mask & !(1 << w[j]), s);
            h += DMat2::from_cols(gl * g.x, gl * g.y);
        }
        let h = h * n as f64;
        (h + h.transpose()) * 0.5
    }

    fn compute(&self, mask: u16, s: &mut SimplexScratch) -> (f64, DVec2) {
        let count = mask.count_ones();
        if count < 3 {
            return (0.0, DVec2::ZERO);
        }
        if count == 3 {
            let w = bits3(mask);
            let d = self.d(w[0], w[1], w[2]);
            let inside = d != 0.0 && self.half_open_contains(w, d, s);
            return (if inside { 1.0 / d.abs() } else { 0.0 }, DVec2::ZERO);
        }
        let Some(w) = self.containing_triangle(mask, s) else {
            return (0.0, DVec2::ZERO);
        };
        let d = self.d(w[0], w[1], w[2]);
        let lambda = [
            s.side(w[1], w[2]) / d,
            s.side(w[2], w[0]) / d,
            s.side(w[0], w[1]) / d,
        ];
        let grads = self.lambda_gradients(w);
        let n = (count - 3) as f64;
        let (mut value, mut gradient) = (0.0, DVec2::ZERO);
        for j in 0..3 {
            let (v, _) = self.value_gradient(mask & !(1 << w[j]), s);
            // λ ≥ 0: its sign comes from exact predicates, so no term is negative.
            value += lambda[j] * v;
            gradient += grads[j] * v;
        }
        (value, gradient * n)
    }

    /// Gradients of the barycentric coordinates in triangle `w` (constant in u).
    fn lambda_gradients(&self, w: [usize; 3]) -> [DVec2; 3] {
        let d = self.d(w[0], w[1], w[2]);
        let k = &self.knots;
        let perp = |a: DVec2, b: DVec2| DVec2::new(-(b - a).y, (b - a).x) / d;
        [
            perp(k[w[1]], k[w[2]]),
            perp(k[w[2]], k[w[0]]),
            perp(k[w[0]], k[w[1]]),
        ]
    }

    /// The triangle of knots in `mask` that contains the located point (closed) with the
    /// largest |d|, or `None` when the point is outside the hull of those knots.
    fn containing_triangle(&self, mask: u16, s: &SimplexScratch) -> Option<[usize; 3]> {
        if let Ok(k) = self.orders.binary_search_by_key(&mask, |o| o.0) {
            return self.orders[k]
                .1
                .iter()
                .map(|t| t.map(usize::from))
                .find(|&[i, j, l]| {
                    let sg = self.d[triple_index(i, j, l)].signum();
                    sg * s.side(j, l) >= 0.0 && sg * s.side(l, i) >= 0.0 && sg * s.side(i, j) >= 0.0
                });
        }
        let mut idx = [0usize; MAX_KNOTS];
        let mut k = 0;
        let mut m = mask;
        while m != 0 {
            idx[k] = m.trailing_zeros() as usize;
            m &= m - 1;
            k += 1;
        }
        let mut best: Option<([usize; 3], f64)> = None;
        for c in 2..k {
            for b in 1..c {
                for a in 0..b {
                    let (i, j, l) = (idx[a], idx[b], idx[c]);
                    let d = self.d[triple_index(i, j, l)];
                    if d == 0.0 || best.is_some_and(|(_, bd)| d.abs() <= bd) {
                        continue;
                    }
                    let sg = d.signum();
                    if sg * s.side(j, l) >= 0.0
                        && sg * s.side(l, i) >= 0.0
                        && sg * s.side(i, j) >= 0.0
                    {
                        best = Some(([i, j, l], d.abs()));
                    }
                }
            }
        }
        best.map(|(w, _)| w)
    }

    /// The half-open rule for the triangle `w` (d = its signed double area, non-zero).
    fn half_open_contains(&self, w: [usize; 3], d: f64, s: &SimplexScratch) -> bool {
        let sg = d.signum();
        (0..3).all(|e| {
            let (a, b) = (w[(e + 1) % 3], w[(e + 2) % 3]);
            let side = sg * s.side(a, b);
            side > 0.0 || (side == 0.0 && sg * tie_break(self.knots[a], self.knots[b]) > 0.0)
        })
    }
}

/// The indices of the set bits of `mask`, ascending.
fn bits(mask: u16) -> Vec<usize> {
    (0..16).filter(|k| mask & (1 << k) != 0).collect()
}

fn bits3(mask: u16) -> [usize; 3] {
    let a = mask.trailing_zeros() as usize;
    let m = mask & (mask - 1);
    let b = m.trailing_zeros() as usize;
    let m = m & (m - 1);
    [a, b, m.trailing_zeros() as usize]
}

/// Per-thread working memory for [`KnotFrame`] evaluations (about 110 KB).
pub struct SimplexScratch {
    generation: u32,
    u: DVec2,
    stamp: Vec<u32>,
    value: Vec<f64>,
    gradient: Vec<DVec2>,
    /// orient(kᵢ, kⱼ, u), antisymmetric.
    side: Vec<f64>,
}

impl Default for SimplexScratch {
    fn default() -> Self {
        SimplexScratch {
            generation: 0,
            u: DVec2::ZERO,
            stamp: vec![0; 1 << MAX_KNOTS],
            value: vec![0.0; 1 << MAX_KNOTS],
            gradient: vec![DVec2::ZERO; 1 << MAX_KNOTS],
            side: vec![0.0; MAX_KNOTS * MAX_KNOTS],
        }
    }
}

impl SimplexScratch {
    fn next_generation(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
    }

    #[inline]
    fn side(&self, i: usize, j: usize) -> f64 {
        self.side[i * MAX_KNOTS + j]
    }

    /// The point of the current evaluation.
    pub fn point(&self) -> DVec2 {
        self.u
    }
}

/// M(u|V) for one knot set (3 ≤ |V| ≤ [`MAX_KNOTS`]); 0 for fewer knots.
pub fn simplex_spline(knots: &[DVec2], u: DVec2) -> f64 {
    simplex_spline_gradient(knots, u).0
}

/// M(u|V) and its gradient ∇M(u|V) = n Σⱼ ∇λⱼ M(u|V∖{wⱼ}).
pub fn simplex_spline_gradient(knots: &[DVec2], u: DVec2) -> (f64, DVec2) {
    let frame = KnotFrame::new(knots);
    if frame.knots().len() < 3 {
        return (0.0, DVec2::ZERO);
    }
    let mut s = SimplexScratch::default();
    frame.locate(u, &mut s);
    frame.value_gradient(frame.full_mask(), &mut s)
}

/// Whether `u` lies in the half-open triangle [a, b, c) (false for a degenerate triangle).
pub fn half_open_triangle_contains(a: DVec2, b: DVec2, c: DVec2, u: DVec2) -> bool {
    let frame = KnotFrame::new(&[a, b, c]);
    let d = frame.d(0, 1, 2);
    if d == 0.0 {
        return false;
    }
    let mut s = SimplexScratch::default();
    frame.locate(u, &mut s);
    frame.half_open_contains([0, 1, 2], d, &s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degree_zero_is_the_half_open_indicator() {
        let (a, b, c) = (DVec2::ZERO, DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0));
        assert_eq!(simplex_spline(&[a, b, c], DVec2::new(0.5, 0.5)), 0.25);
        assert_eq!(simplex_spline(&[a, b, c], DVec2::new(3.0, 0.5)), 0.0);
        // The bottom edge (y = 0) belongs to the triangle, the left edge (x = 0) does too
        // (moving in +x enters), the hypotenuse does not.
        assert!(half_open_triangle_contains(a, b, c, DVec2::new(1.0, 0.0)));
        assert!(half_open_triangle_contains(a, b, c, DVec2::new(0.0, 1.0)));
        assert!(!half_open_triangle_contains(a, b, c, DVec2::new(1.0, 1.0)));
        // Two triangles sharing an edge split its points between them.
        let d = DVec2::new(2.0, 2.0);
        for t in [0.25, 0.5, 0.75] {
            let p = b.lerp(c, t);
            let n = [
                half_open_triangle_contains(a, b, c, p),
                half_open_triangle_contains(b, d, c, p),
            ];
            assert_eq!(n.iter().filter(|&&x| x).count(), 1, "{t}");
        }
    }

    #[test]
    fn triple_index_is_dense() {
        let mut seen = vec![false; 220];
        for l in 2..12 {
            for j in 1..l {
                for i in 0..j {
                    seen[triple_index(i, j, l)] = true;
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
    }
}
