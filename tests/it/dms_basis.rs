//! DMS B-splines: partition of unity, polynomial reproduction, continuity (DESIGN.md §4, §13).

use crate::common;

use crate::common::{basis_sum, space, Rng};
use glam::DVec2;

#[test]
fn partition_of_unity_at_random_points() {
    for degree in 1..=3 {
        let s = space(degree, 40, 7);
        let mut rng = Rng(11);
        let mut worst: f64 = 0.0;
        for _ in 0..400 {
            let u = rng.point(0.0, 1.0);
            worst = worst.max((basis_sum(&s, u) - 1.0).abs());
        }
        println!("degree {degree}: max |ΣN − 1| = {worst:e}");
        assert!(worst < 1e-13, "degree {degree}: {worst:e}");
    }
}

#[test]
fn gradients_match_finite_differences() {
    for degree in 1..=3 {
        let s = space(degree, 40, 3);
        let mut rng = Rng(5);
        let coeffs: Vec<f64> = (0..s.len()).map(|_| rng.range(-1.0, 1.0)).collect();
        let mut scratch = Default::default();
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let u = rng.point(0.05, 0.95);
            let [(_, g)] = s.evaluate(u, [&coeffs], &mut scratch);
            let e = 1e-6;
            let mut fd = |d: DVec2| {
                (s.evaluate(u + d, [&coeffs], &mut scratch)[0].0
                    - s.evaluate(u - d, [&coeffs], &mut scratch)[0].0)
                    / (2.0 * e)
            };
            let num = DVec2::new(fd(DVec2::new(e, 0.0)), fd(DVec2::new(0.0, e)));
            worst = worst.max((num - g).length() / g.length().max(1.0));
        }
        println!("degree {degree}: gradient vs differences {worst:e}");
        assert!(worst < 1e-4, "degree {degree}: {worst:e}");
    }
}

/// A space whose vertices and cloud knots are dyadic (multiples of 2⁻²⁰), so midpoints of
/// knot pairs are exactly on their knot line.
fn dyadic_space(degree: usize) -> prismview::spline::dms::DmsSpace {
    use prismview::spline::dms::{delaunay, DmsSpace};
    use prismview::spline::knots::KnotClouds;
    let round = |p: DVec2| (p * 1048576.0).round() / 1048576.0;
    let vertices: Vec<DVec2> = common::scattered_vertices(30, 19)
        .into_iter()
        .map(round)
        .collect();
    let triangles = delaunay(&vertices).unwrap();
    let golden = KnotClouds::golden(&vertices, &triangles, degree);
    let clouds = KnotClouds::from_knots(degree, golden.knots().iter().map(|&k| round(k)).collect());
    assert_eq!(clouds.validate(&triangles), vec![]);
    DmsSpace::with_clouds(vertices, triangles, clouds, None).unwrap()
}

#[test]
fn partition_of_unity_on_knot_lines_at_knots_and_vertices() {
    for degree in 1..=3 {
        let s = dyadic_space(degree);
        let inside = |p: DVec2| p.x >= 0.0 && p.y >= 0.0 && p.x <= 1.0 && p.y <= 1.0;
        let mut points: Vec<DVec2> = s
            .clouds()
            .knots()
            .iter()
            .copied()
            .filter(|p| inside(*p))
            .collect();
        let vertex_count = points.len();
        // Midpoints and quarter points of knot pairs of each triangle: exactly on knot lines.
        for t in s.triangles() {
            let knots: Vec<DVec2> = t
                .iter()
                .flat_map(|&i| s.clouds().cloud(i as usize).to_vec())
                .collect();
            for a in 0..knots.len() {
                for b in a + 1..knots.len() {
                    for f in [0.5, 0.25] {
                        let p = knots[a] + (knots[b] - knots[a]) * f;
                        if inside(p) {
                            points.push(p);
                        }
                    }
                }
            }
        }
        let worst = points
            .iter()
            .map(|&p| (basis_sum(&s, p) - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "degree {degree}: {} points ({vertex_count} knots), max |ΣN − 1| = {worst:e}",
            points.len()
        );
        assert!(points.len() > 1000);
        assert!(worst < 1e-13, "degree {degree}: {worst:e}");
    }
}

/// The blossom of x^a y^b with n arguments: the average over ways to give a arguments to x
/// and b to y of the product.
fn blossom(args: &[DVec2], a: usize, b: usize) -> f64 {
    fn rec(args: &[DVec2], a: usize, b: usize) -> (f64, f64) {
        let Some((first, rest)) = args.split_first() else {
            return if a == 0 && b == 0 {
                (1.0, 1.0)
            } else {
                (0.0, 0.0)
            };
        };
        let mut sum = 0.0;
        let mut count = 0.0;
        if a > 0 {
            let (s, c) = rec(rest, a - 1, b);
            sum += first.x * s;
            count += c;
        }
        if b > 0 {
            let (s, c) = rec(rest, a, b - 1);
            sum += first.y * s;
            count += c;
        }
        if rest.len() >= a + b {
            let (s, c) = rec(rest, a, b);
            sum += s;
            count += c;
        }
        (sum, count)
    }
    let (s, c) = rec(args, a, b);
    s / c
}

#[test]
fn reproduces_polynomials_from_blossoms() {
    for degree in 1..=3usize {
        let s = space(degree, 40, 23);
        let mut rng = Rng(99);
        let mut points: Vec<DVec2> = (0..200).map(|_| rng.point(0.0, 1.0)).collect();
        points.extend(
            s.vertices()
                .iter()
                .copied()
                .filter(|p| p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0),
        );
        let mut scratch = Default::default();
        for a in 0..=degree {
            for b in 0..=(degree - a) {
                let coeffs: Vec<f64> = (0..s.len())
                    .map(|k| blossom(&s.blossom_arguments(k), a, b))
                    .collect();
                let worst = points
                    .iter()
                    .map(|&p| {
                        let [(v, _)] = s.evaluate(p, [&coeffs], &mut scratch);
                        (v - p.x.powi(a as i32) * p.y.powi(b as i32)).abs()
                    })
                    .fold(0.0, f64::max);
                println!("degree {degree}: x^{a} y^{b} reproduced to {worst:e}");
                assert!(worst < 1e-12, "degree {degree}, x^{a} y^{b}: {worst:e}");
            }
        }
    }
}

#[test]
fn slivers_forced_on_the_hull_are_peeled() {
    use prismview::spline::dms::{delaunay, DmsSpace};
    // A long bottom edge of points, one a rounding error inside the hull: the triangulation
    // must fill the hull with a triangle of area ~1e-17 through it, which no cloud fits in.
    let mut v: Vec<DVec2> = (0..=10).map(|i| DVec2::new(0.1 * i as f64, 0.0)).collect();
    v[5].y = 1e-17;
    v.extend([
        DVec2::new(0.5, 0.8),
        DVec2::new(0.2, 0.5),
        DVec2::new(0.8, 0.5),
    ]);
    let flat = |t: &[u32; 3]| {
        let p = t.map(|i| v[i as usize]);
        (p[1] - p[0]).perp_dot(p[2] - p[0]).abs() < 1e-12
    };
    let triangles = delaunay(&v).unwrap();
    assert!(!triangles.iter().any(flat), "{triangles:?}");
    for degree in 1..=3 {
        assert!(DmsSpace::new(v.clone(), degree, None).is_ok());
    }
}
