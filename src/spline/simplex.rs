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
//! **Compilation and memoization.** A [`KnotFrame`] compiles a family of knot subsets over
//! at most [`MAX_KNOTS`] knots (a DMS triangle's β sets) into one graph of every subset the
//! recurrence can reach, each with its triples sorted by |d| and their barycentric gradients
//! and sub-subsets resolved. Sub-results are memoized per subset in a [`SimplexScratch`],
//! reset per evaluation point by a generation stamp, so the family shares them; a point
//! strictly outside the knots' hull is rejected before any side test but the hull's.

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

/// Knots shared by many evaluations, compiled for a family of knot subsets: every subset the
/// recurrence can reach from them is a node, with its triples pre-sorted and their
/// barycentric gradients and sub-results' nodes resolved, so evaluation only tests sides.
///
/// # Guarantees
/// At most [`MAX_KNOTS`] knots; `d(i, j, l)` is `orient(kᵢ, kⱼ, kₗ)` with exact sign. Values
/// do not depend on which other subsets were compiled alongside.
#[derive(Debug, Clone)]
pub struct KnotFrame {
    knots: Vec<DVec2>,
    /// d(kᵢ, kⱼ, kₗ) for i < j < l, by [`triple_index`].
    d: Vec<f64>,
    /// The knots' convex hull as counter-clockwise edges; empty when the knots are collinear.
    /// Every M(·|S) vanishes strictly outside it.
    hull: Vec<[u8; 2]>,
    nodes: Vec<Node>,
    candidates: Vec<Candidate>,
    /// Per candidate, the three side entries (offsets into [`SimplexScratch`]'s sides, oriented
    /// by the sign of d) that are all ≥ 0 exactly when the candidate contains the point:
    /// kept apart from the candidates so the search reads few cache lines.
    tests: Vec<[u8; 3]>,
    /// The knot pairs (i < j) whose side tests some node reads: [`KnotFrame::locate`]
    /// computes only these.
    pairs: Vec<[u8; 2]>,
    /// The node of each subset passed to [`KnotFrame::new`], in order.
    roots: Vec<u32>,
}

/// One knot subset S.
#[derive(Debug, Clone, Copy)]
enum Node {
    /// Fewer than three knots, or three collinear ones: M(·|S) = 0.
    Zero,
    /// Three knots: 1/|d| on the half-open triangle w (d its signed double area).
    Triangle { w: [u8; 3], d: f64 },
    /// More knots: the recurrence over `candidates[first..first + count]`, the
    /// non-degenerate triples of S by decreasing |d| (ties in enumeration order), so the
    /// first that contains the point is the one the recurrence wants; `degree` = |S| − 3.
    Recurrence { first: u32, count: u32, degree: u8 },
}

/// A triple w of a subset S with what the recurrence needs there.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// Knot indices, ascending.
    w: [u8; 3],
    d: f64,
    /// 1/d.
    inverse: f64,
    /// ∇λⱼ, the gradients of the barycentric coordinates in w (constant in u).
    grads: [DVec2; 3],
    /// The node of S ∖ {wⱼ}.
    children: [u32; 3],
}

impl KnotFrame {
    /// A frame over `knots` (at most [`MAX_KNOTS`]; extra knots are an error of the caller and
    /// are dropped) compiled for the subsets `masks` (bit i = knot i), which
    /// [`KnotFrame::value_gradient`] then addresses by position.
    pub fn new(knots: &[DVec2], masks: &[u16]) -> KnotFrame {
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
        // Room for what a DMS triangle's subsets reach (degree 2: about 40 nodes and 130
        // candidates), so compiling does not spend its time growing vectors.
        let reach = masks.len() * 8 + 16;
        let mut frame = KnotFrame {
            hull: convex_hull(&knots),
            knots,
            d,
            nodes: Vec::with_capacity(reach),
            candidates: Vec::with_capacity(4 * reach),
            tests: Vec::with_capacity(4 * reach),
            pairs: vec![],
            roots: vec![],
        };
        let all = frame.full_mask();
        let mut index = vec![u32::MAX; 1 << k];
        frame.roots = masks
            .iter()
            .map(|&m| frame.compile(m & all, &mut index))
            .collect();
        // Every side a node reads is between two knots of one of its triples.
        let mut used = [false; MAX_KNOTS * MAX_KNOTS];
        let triples = frame
            .candidates
            .iter()
            .map(|c| c.w)
            .chain(frame.nodes.iter().filter_map(|n| match n {
                Node::Triangle { w, .. } => Some(*w),
                _ => None,
            }));
        for w in triples.collect::<Vec<_>>() {
            for (a, b) in [(w[0], w[1]), (w[1], w[2]), (w[0], w[2])] {
                used[a as usize * MAX_KNOTS + b as usize] = true;
            }
        }
        frame.pairs = (0..k)
            .flat_map(|i| ((i + 1)..k).map(move |j| (i, j)))
            .filter(|&(i, j)| used[i * MAX_KNOTS + j])
            .map(|(i, j)| [i as u8, j as u8])
            .collect();
        frame
    }

    /// The node of `mask`, compiling it and every subset it can reach first.
    fn compile(&mut self, mask: u16, index: &mut [u32]) -> u32 {
        if index[mask as usize] != u32::MAX {
            return index[mask as usize];
        }
        let idx = bits(mask);
        let node = match idx.len() {
            0..=2 => Node::Zero,
            3 => {
                let d = self.d(idx[0], idx[1], idx[2]);
                if d == 0.0 {
                    Node::Zero
                } else {
                    Node::Triangle {
                        w: [idx[0] as u8, idx[1] as u8, idx[2] as u8],
                        d,
                    }
                }
            }
            count => {
                let mut triples: Vec<([usize; 3], f64)> =
                    Vec::with_capacity(count * (count - 1) * (count - 2) / 6);
                for c in 2..count {
                    for b in 1..c {
                        for a in 0..b {
                            let w = [idx[a], idx[b], idx[c]];
                            let d = self.d[triple_index(w[0], w[1], w[2])];
                            if d != 0.0 {
                                triples.push((w, d));
                            }
                        }
                    }
                }
                triples.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
                let list: Vec<Candidate> = triples
                    .into_iter()
                    .map(|(w, d)| Candidate {
                        w: w.map(|i| i as u8),
                        d,
                        inverse: 1.0 / d,
                        grads: self.lambda_gradients(w, d),
                        children: w.map(|i| self.compile(mask & !(1 << i), index)),
                    })
                    .collect();
                let first = self.candidates.len() as u32;
                self.tests.extend(list.iter().map(|c| {
                    let [i, j, l] = c.w.map(usize::from);
                    let side = |a: usize, b: usize| {
                        let (a, b) = if c.d > 0.0 { (a, b) } else { (b, a) };
                        (a * MAX_KNOTS + b) as u8
                    };
                    [side(j, l), side(l, i), side(i, j)]
                }));
                self.candidates.extend(list);
                Node::Recurrence {
                    first,
                    count: self.candidates.len() as u32 - first,
                    degree: (count - 3) as u8,
                }
            }
        };
        self.nodes.push(node);
        let n = self.nodes.len() as u32 - 1;
        index[mask as usize] = n;
        n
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

    /// Prepares `scratch` for evaluations at `u`: side tests against every knot line the
    /// compiled subsets read.
    /// Returns `false` (and every M is then 0) when `u` is strictly outside the knots' hull.
    pub fn locate(&self, u: DVec2, scratch: &mut SimplexScratch) -> bool {
        scratch.next_generation(self.nodes.len());
        scratch.u = u;
        let outside = self
            .hull
            .iter()
            .any(|&[a, b]| orient(self.knots[a as usize], self.knots[b as usize], u) < 0.0);
        scratch.outside = outside;
        if outside {
            return false;
        }
        for &[i, j] in &self.pairs {
            let (i, j) = (i as usize, j as usize);
            let o = orient(self.knots[i], self.knots[j], u);
            scratch.side[i * MAX_KNOTS + j] = o;
            scratch.side[j * MAX_KNOTS + i] = -o;
        }
        true
    }

    /// M(u|S) and its gradient for the `root`-th subset given to [`KnotFrame::new`], at the
    /// point last passed to [`KnotFrame::locate`].
    pub fn value_gradient(&self, root: usize, s: &mut SimplexScratch) -> (f64, DVec2) {
        if s.outside {
            return (0.0, DVec2::ZERO);
        }
        self.node_value(self.roots[root], s)
    }

    /// The Hessian of M(·|S) at the located point for the `root`-th subset:
    /// n Σⱼ ∇λⱼ ⊗ ∇M(u|S∖wⱼ), symmetrized.
    pub fn hessian(&self, root: usize, s: &mut SimplexScratch) -> DMat2 {
        if s.outside {
            return DMat2::ZERO;
        }
        let Node::Recurrence {
            first,
            count,
            degree,
        } = self.nodes[self.roots[root] as usize]
        else {
            return DMat2::ZERO;
        };
        if degree < 2 {
            return DMat2::ZERO;
        }
        let Some(c) = self.containing(first, count, s) else {
            return DMat2::ZERO;
        };
        let mut h = DMat2::ZERO;
        for j in 0..3 {
            let (_, g) = self.node_value(c.children[j], s);
            let gl = c.grads[j];
            h += DMat2::from_cols(gl * g.x, gl * g.y);
        }
        let h = h * degree as f64;
        (h + h.transpose()) * 0.5
    }

    fn node_value(&self, node: u32, s: &mut SimplexScratch) -> (f64, DVec2) {
        let m = node as usize;
        if s.stamp[m] == s.generation {
            return (s.value[m], s.gradient[m]);
        }
        let r = self.compute(self.nodes[m], s);
        s.stamp[m] = s.generation;
        s.value[m] = r.0;
        s.gradient[m] = r.1;
        r
    }

    fn compute(&self, node: Node, s: &mut SimplexScratch) -> (f64, DVec2) {
        match node {
            Node::Zero => (0.0, DVec2::ZERO),
            Node::Triangle { w, d } => {
                let w = w.map(usize::from);
                let inside = self.half_open_contains(w, d, s);
                (if inside { 1.0 / d.abs() } else { 0.0 }, DVec2::ZERO)
            }
            Node::Recurrence {
                first,
                count,
                degree,
            } => {
                let Some(c) = self.containing(first, count, s) else {
                    return (0.0, DVec2::ZERO);
                };
                let w = c.w.map(usize::from);
                let lambda = [
                    s.side(w[1], w[2]) * c.inverse,
                    s.side(w[2], w[0]) * c.inverse,
                    s.side(w[0], w[1]) * c.inverse,
                ];
                let (mut value, mut gradient) = (0.0, DVec2::ZERO);
                for ((&child, l), g) in c.children.iter().zip(lambda).zip(c.grads) {
                    let (v, _) = self.node_value(child, s);
                    // λ ≥ 0: its sign comes from exact predicates, so no term is negative.
                    value += l * v;
                    gradient += g * v;
                }
                (value, gradient * degree as f64)
            }
        }
    }

    /// The first candidate triangle (largest |d|) that contains the located point (closed),
    /// or `None` when the point is outside the hull of the subset.
    fn containing(&self, first: u32, count: u32, s: &SimplexScratch) -> Option<&Candidate> {
        let (first, count) = (first as usize, count as usize);
        self.tests[first..first + count]
            .iter()
            .position(|t| t.iter().all(|&o| s.side[o as usize] >= 0.0))
            .map(|k| &self.candidates[first + k])
    }

    /// Gradients of the barycentric coordinates in triangle `w` of signed double area `d`.
    fn lambda_gradients(&self, w: [usize; 3], d: f64) -> [DVec2; 3] {
        let k = &self.knots;
        let perp = |a: DVec2, b: DVec2| DVec2::new(-(b - a).y, (b - a).x) / d;
        [
            perp(k[w[1]], k[w[2]]),
            perp(k[w[2]], k[w[0]]),
            perp(k[w[0]], k[w[1]]),
        ]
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

/// The convex hull of `points` as counter-clockwise edges (index pairs) without collinear
/// vertices, by Andrew's monotone chain with exact orientation; empty when the points are
/// collinear or fewer than three.
fn convex_hull(points: &[DVec2]) -> Vec<[u8; 2]> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        (points[a].x, points[a].y)
            .partial_cmp(&(points[b].x, points[b].y))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut chain: Vec<usize> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = chain.len();
        for &p in order.iter() {
            while chain.len() >= start + 2
                && orient(
                    points[chain[chain.len() - 2]],
                    points[chain[chain.len() - 1]],
                    points[p],
                ) <= 0.0
            {
                chain.pop();
            }
            chain.push(p);
        }
        chain.pop();
        if pass == 0 {
            order.reverse();
        }
    }
    if chain.len() < 3 {
        return vec![];
    }
    (0..chain.len())
        .map(|i| [chain[i] as u8, chain[(i + 1) % chain.len()] as u8])
        .collect()
}

/// The indices of the set bits of `mask`, ascending.
fn bits(mask: u16) -> Vec<usize> {
    let mut out = Vec::with_capacity(mask.count_ones() as usize);
    out.extend((0..16).filter(|k| mask & (1 << k) != 0));
    out
}

/// Per-thread working memory for [`KnotFrame`] evaluations: memos per node, reset per
/// located point by a generation stamp.
#[derive(Default)]
pub struct SimplexScratch {
    generation: u32,
    u: DVec2,
    outside: bool,
    stamp: Vec<u32>,
    value: Vec<f64>,
    gradient: Vec<DVec2>,
    /// orient(kᵢ, kⱼ, u), antisymmetric.
    side: Vec<f64>,
}

impl SimplexScratch {
    fn next_generation(&mut self, nodes: usize) {
        if self.stamp.len() < nodes {
            self.stamp.resize(nodes, 0);
            self.value.resize(nodes, 0.0);
            self.gradient.resize(nodes, DVec2::ZERO);
        }
        if self.side.is_empty() {
            self.side = vec![0.0; MAX_KNOTS * MAX_KNOTS];
        }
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
    let all = ((1u32 << knots.len().min(MAX_KNOTS)) - 1) as u16;
    let frame = KnotFrame::new(knots, &[all]);
    let mut s = SimplexScratch::default();
    frame.locate(u, &mut s);
    frame.value_gradient(0, &mut s)
}

/// Whether `u` lies in the half-open triangle [a, b, c) (false for a degenerate triangle).
pub fn half_open_triangle_contains(a: DVec2, b: DVec2, c: DVec2, u: DVec2) -> bool {
    let frame = KnotFrame::new(&[a, b, c], &[0b111]);
    let mut s = SimplexScratch::default();
    frame.locate(u, &mut s) && frame.value_gradient(0, &mut s).0 > 0.0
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
