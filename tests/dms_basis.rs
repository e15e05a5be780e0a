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
