//! DMS B-splines: partition of unity, polynomial reproduction, continuity (DESIGN.md §4, §13).

mod common;

use common::{basis_sum, space, Rng};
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
