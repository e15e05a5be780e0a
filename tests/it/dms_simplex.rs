//! Simplex splines: the recurrence against an exact-rational oracle, ∫M, invariance under
//! knot permutation and affine maps, continuity across knot lines (DESIGN.md §4, §13).

use crate::common::Rng;
use glam::DVec2;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, Zero};
use prismview::spline::simplex::{simplex_spline, simplex_spline_gradient};

type Q = BigRational;

fn q(x: f64) -> Q {
    Q::from_float(x).expect("finite")
}

fn d(a: &(Q, Q), b: &(Q, Q), c: &(Q, Q)) -> Q {
    (&b.0 - &a.0) * (&c.1 - &a.1) - (&b.1 - &a.1) * (&c.0 - &a.0)
}

/// The half-open rule of the f64 code in exact arithmetic: ties broken towards (1, η).
fn half_open(w: [&(Q, Q); 3], u: &(Q, Q)) -> bool {
    let area = d(w[0], w[1], w[2]);
    let sg = if area.is_positive() { 1 } else { -1 };
    (0..3).all(|e| {
        let (a, b) = (w[(e + 1) % 3], w[(e + 2) % 3]);
        let side = d(a, b, u) * BigInt::from(sg);
        if side.is_positive() {
            return true;
        }
        if side.is_negative() {
            return false;
        }
        let tie = if b.1 != a.1 {
            if b.1 > a.1 {
                -1
            } else {
                1
            }
        } else if b.0 > a.0 {
            1
        } else {
            -1
        };
        tie * sg > 0
    })
}

/// M(u|V) by the recurrence in exact rationals, W = the first non-collinear triple (any W
/// is valid in exact arithmetic).
fn oracle(v: &[(Q, Q)], u: &(Q, Q)) -> Q {
    if v.len() == 3 {
        let area = d(&v[0], &v[1], &v[2]);
        if area.is_zero() || !half_open([&v[0], &v[1], &v[2]], u) {
            return Q::zero();
        }
        return Q::from_integer(1.into()) / area.abs();
    }
    let n = v.len();
    for c in 2..n {
        for b in 1..c {
            for a in 0..b {
                let area = d(&v[a], &v[b], &v[c]);
                if area.is_zero() {
                    continue;
                }
                let lambda = [
                    d(u, &v[b], &v[c]) / &area,
                    d(&v[a], u, &v[c]) / &area,
                    d(&v[a], &v[b], u) / &area,
                ];
                let mut sum = Q::zero();
                for (k, drop) in [a, b, c].into_iter().enumerate() {
                    if lambda[k].is_zero() {
                        continue;
                    }
                    let rest: Vec<(Q, Q)> = v
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| *i != drop)
                        .map(|(_, p)| p.clone())
                        .collect();
                    sum += &lambda[k] * oracle(&rest, u);
                }
                return sum;
            }
        }
    }
    Q::zero()
}

fn dyadic(rng: &mut Rng, denominator: f64) -> DVec2 {
    DVec2::new(
        (rng.range(0.0, denominator)).floor() / denominator,
        (rng.range(0.0, denominator)).floor() / denominator,
    )
}

#[test]
fn recurrence_agrees_with_the_exact_oracle() {
    let mut rng = Rng(2024);
    let mut worst: f64 = 0.0;
    let mut nonzero = 0;
    for degree in 0..=3 {
        for _ in 0..25 {
            let knots: Vec<DVec2> = (0..degree + 3).map(|_| dyadic(&mut rng, 64.0)).collect();
            let qk: Vec<(Q, Q)> = knots.iter().map(|k| (q(k.x), q(k.y))).collect();
            // Points on a finer dyadic grid: some fall exactly on knot lines and at knots.
            let mut points: Vec<DVec2> = (0..12).map(|_| dyadic(&mut rng, 256.0)).collect();
            points.extend(knots.iter().copied());
            points.push((knots[0] + knots[1]) * 0.5);
            for u in points {
                let exact = oracle(&qk, &(q(u.x), q(u.y)));
                let exact_f = num_traits::ToPrimitive::to_f64(&exact).unwrap();
                let got = simplex_spline(&knots, u);
                let err = (got - exact_f).abs();
                if exact_f != 0.0 {
                    nonzero += 1;
                    worst = worst.max(err / exact_f.abs());
                } else {
                    assert!(err < 1e-300, "exact 0, got {got:e} (degree {degree})");
                }
            }
        }
    }
    println!("worst relative error {worst:e} over {nonzero} non-zero values");
    assert!(nonzero > 200, "too few non-zero cases: {nonzero}");
    assert!(worst < 1e-13, "{worst:e}");
}

/// A convex polygon split by the line through a and b: (left part, right part).
fn split(poly: &[DVec2], a: DVec2, b: DVec2) -> (Vec<DVec2>, Vec<DVec2>) {
    let side = |p: DVec2| (b - a).perp_dot(p - a);
    let (mut l, mut r) = (vec![], vec![]);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            l.push(p);
        }
        if sp <= 0.0 {
            r.push(p);
        }
        if (sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0) {
            let x = p + (q - p) * (sp / (sp - sq));
            l.push(x);
            r.push(x);
        }
    }
    (l, r)
}

/// ∫ f over a triangle by the degree-5 Dunavant rule (7 points).
fn dunavant(a: DVec2, b: DVec2, c: DVec2, f: &impl Fn(DVec2) -> f64) -> f64 {
    let area = 0.5 * (b - a).perp_dot(c - a).abs();
    let w = [0.225, 0.132_394_152_788_506, 0.125_939_180_544_827];
    let (a1, b1) = (0.059_715_871_789_770, 0.470_142_064_105_115);
    let (a2, b2) = (0.797_426_985_353_087, 0.101_286_507_323_456);
    let mut s = w[0] * f((a + b + c) / 3.0);
    for (wk, x, y) in [(w[1], a1, b1), (w[2], a2, b2)] {
        for (p, q, r) in [(a, b, c), (b, c, a), (c, a, b)] {
            s += wk * f(p * x + q * y + r * y);
        }
    }
    s * area
}

#[test]
fn integral_is_one_over_n_plus_one_n_plus_two() {
    let mut rng = Rng(77);
    for degree in 0..=3usize {
        for _ in 0..3 {
            let knots: Vec<DVec2> = (0..degree + 3).map(|_| rng.point(0.0, 1.0)).collect();
            // Cut the unit square along every knot line: M is one polynomial on each cell, so
            // a degree-5 rule on each cell's fan is exact.
            let mut cells = vec![vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]];
            for i in 0..knots.len() {
                for j in i + 1..knots.len() {
                    cells = cells
                        .into_iter()
                        .flat_map(|c| {
                            let (l, r) = split(&c, knots[i], knots[j]);
                            [l, r]
                        })
                        .filter(|c| c.len() >= 3)
                        .collect();
                }
            }
            let m = |u: DVec2| simplex_spline(&knots, u);
            let integral: f64 = cells
                .iter()
                .map(|c| {
                    (1..c.len() - 1)
                        .map(|k| dunavant(c[0], c[k], c[k + 1], &m))
                        .sum::<f64>()
                })
                .sum();
            let want = 1.0 / ((degree + 1) * (degree + 2)) as f64;
            println!("degree {degree}: ∫M = {integral} (want {want})");
            assert!((integral - want).abs() < 1e-12, "{integral} vs {want}");
        }
    }
}

#[test]
fn invariant_under_permutation_and_affine_maps() {
    let mut rng = Rng(9);
    for degree in 1..=3usize {
        for _ in 0..20 {
            let knots: Vec<DVec2> = (0..degree + 3).map(|_| rng.point(0.0, 1.0)).collect();
            let mut shuffled = knots.clone();
            for i in (1..shuffled.len()).rev() {
                let j = (rng.next() * (i + 1) as f64) as usize;
                shuffled.swap(i, j);
            }
            let (a, b, c, e) = (
                rng.range(0.5, 2.0),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(0.5, 2.0),
            );
            let t = rng.point(-3.0, 3.0);
            let map = |p: DVec2| DVec2::new(a * p.x + b * p.y, c * p.x + e * p.y) + t;
            let det = (a * e - b * c).abs();
            let mapped: Vec<DVec2> = knots.iter().map(|&k| map(k)).collect();
            for _ in 0..10 {
                let u = rng.point(0.0, 1.0);
                let m = simplex_spline(&knots, u);
                let scale = m.abs().max(1e-3);
                assert!((simplex_spline(&shuffled, u) - m).abs() < 1e-13 * scale.max(1.0));
                let ma = simplex_spline(&mapped, map(u)) * det;
                assert!((ma - m).abs() < 1e-12 * scale.max(1.0), "{ma} vs {m}");
            }
        }
    }
}

#[test]
fn continuous_across_knot_lines() {
    let mut rng = Rng(31);
    for degree in 1..=3usize {
        let mut worst_value: f64 = 0.0;
        let mut worst_gradient: f64 = 0.0;
        for _ in 0..20 {
            let knots: Vec<DVec2> = (0..degree + 3).map(|_| rng.point(0.0, 1.0)).collect();
            for i in 0..knots.len() {
                for j in i + 1..knots.len() {
                    let p = knots[i].lerp(knots[j], rng.range(0.1, 0.9));
                    let n = (knots[j] - knots[i]).perp().normalize();
                    let e = 1e-9;
                    let (m0, g0) = simplex_spline_gradient(&knots, p - n * e);
                    let (m1, g1) = simplex_spline_gradient(&knots, p + n * e);
                    let (_, gm) = simplex_spline_gradient(&knots, p);
                    let scale = 1.0 + gm.length();
                    worst_value = worst_value.max((m1 - m0).abs() / scale);
                    if degree >= 2 {
                        worst_gradient = worst_gradient.max((g1 - g0).length() / scale);
                    }
                }
            }
        }
        println!("degree {degree}: jump in M {worst_value:e}, in ∇M {worst_gradient:e}");
        // C^(n−1): values continuous for n ≥ 1, gradients for n ≥ 2 (differences O(ε)).
        assert!(worst_value < 1e-6, "{worst_value:e}");
        assert!(worst_gradient < 1e-4, "{worst_gradient:e}");
    }
}
