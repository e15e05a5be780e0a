//! The demo samples (data/demo-samples.csv, read by the composition reader): a tight solid
//! (its rim within about a knot spacing of the samples, DESIGN.md §4) that tessellates to
//! the renderer's errors with few triangles (§5).

mod common;

use glam::{DVec2, DVec3};
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::samples::{SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;

fn demo_points() -> Vec<DVec3> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-samples.csv");
    let table = read_samples(std::path::Path::new(path), &ReadOptions::default()).unwrap();
    table.rows.iter().map(|r| r.prism).collect()
}

#[test]
fn demo_solid_is_tight_and_cheap_to_mesh() {
    let points = demo_points();
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    let h = solid.report().spacing;
    assert!(points.iter().all(|p| solid.contains(*p)));
    // Where W > 0 on a fine grid, the nearest sample is within about a spacing (all but a
    // few points: a small spurious island far out among the outer ghosts remains).
    let us: Vec<DVec2> = points
        .iter()
        .map(|p| solid.frame().to_domain(*p).0)
        .collect();
    let (lo, hi) = us
        .iter()
        .fold((DVec2::splat(9.0), DVec2::splat(-9.0)), |(a, b), u| {
            (a.min(*u), b.max(*u))
        });
    let (lo, hi) = (lo - 4.0 * h, hi + 4.0 * h);
    let (mut positive, mut far, mut worst) = (0, 0, 0.0f64);
    for j in 0..150 {
        for i in 0..150 {
            let u = lo + (hi - lo) * DVec2::new(i as f64 + 0.5, j as f64 + 0.5) / 150.0;
            if solid.centre_and_width(u).1 > 0.0 {
                positive += 1;
                let d = us
                    .iter()
                    .map(|v| v.distance(u))
                    .fold(f64::INFINITY, f64::min)
                    / h;
                far += usize::from(d > 1.0);
                worst = worst.max(d);
            }
        }
    }
    let counts: Vec<usize> = [1e-2, 2e-3]
        .iter()
        .map(|&e| {
            let t = solid.tessellate(e);
            t.mesh.check().expect("closed, outward");
            assert!(t.chordal_error <= e);
            t.mesh.triangles.len()
        })
        .collect();
    println!(
        "W > 0 at {positive} grid points, {far} farther than h = {h} from the samples, \
         worst {worst:.2} h; triangles at 1e-2 and 2e-3: {counts:?}"
    );
    assert!((far as f64) < 0.02 * positive as f64, "{far} of {positive}");
    assert!(counts[0] < 3_000 && counts[1] < 20_000, "{counts:?}");
}
