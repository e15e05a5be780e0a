//! The demo samples (data/demo-samples.csv, read by the composition reader): a tight solid
//! (its rim within the reach of the samples, DESIGN.md §4) that tessellates to
//! the renderer's errors with few triangles (§5).

use crate::common;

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
    let reach = solid.report().reach;
    // Where W > 0 on a fine grid over each cluster's domain, the nearest of the cluster's
    // samples is within the reach (all but a few points on the lattice's scale).
    let (mut positive, mut far, mut worst) = (0, 0, 0.0f64);
    for cluster in solid.clusters() {
        let us: Vec<DVec2> = cluster
            .members()
            .iter()
            .map(|&k| cluster.frame().to_domain(solid.distinct_points()[k]).0)
            .collect();
        let (lo, hi) = us
            .iter()
            .fold((DVec2::splat(9.0), DVec2::splat(-9.0)), |(a, b), u| {
                (a.min(*u), b.max(*u))
            });
        let (lo, hi) = (lo - 3.0 * reach, hi + 3.0 * reach);
        for j in 0..150 {
            for i in 0..150 {
                let u = lo + (hi - lo) * DVec2::new(i as f64 + 0.5, j as f64 + 0.5) / 150.0;
                if cluster.centre_and_width(u).1 > 0.0 {
                    positive += 1;
                    let d = us
                        .iter()
                        .map(|v| v.distance(u))
                        .fold(f64::INFINITY, f64::min)
                        / reach;
                    far += usize::from(d > 1.0);
                    worst = worst.max(d);
                }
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
        "W > 0 at {positive} grid points, {far} farther than R = {reach} from the samples, \
         worst {worst:.2} R; triangles at 1e-2 and 2e-3: {counts:?}"
    );
    assert!((far as f64) < 0.02 * positive as f64, "{far} of {positive}");
    // A blob's sheets and rim at 2e-3 need a few thousand triangles (the fit once hid steps
    // in the knot-line bundles and the mesh needed four times as many). The reach-limited
    // solid is thinner, its rims more curved, so it takes more than the old fat one (under
    // 2,000 and 7,000): 4,204 and 7,060 when this bound was set.
    assert!(counts[0] < 5_000 && counts[1] < 9_000, "{counts:?}");
}

/// The reported chordal error is honest: at random points of every triangle (not the probes
/// the mesher measures), the exact surface is within about that distance — along the
/// triangle's normal or along ∇F (exact ray crossings, accurate to 1e-9), or at a vertex
/// (vertices are on the surface), each an upper bound on the distance.
#[test]
fn reported_error_bounds_the_distance_to_the_surface() {
    let solid = SampleSolid::build(&demo_points(), &SampleSolidOptions::default()).unwrap();
    let mut rng = common::Rng(5);
    for max_error in [1e-2, 2e-3] {
        let t = solid.tessellate(max_error);
        t.mesh.check().expect("closed, outward");
        assert!(
            t.chordal_error <= max_error,
            "{} > {max_error}",
            t.chordal_error
        );
        let mut worst: f64 = 0.0;
        let mut over = 0;
        for tri in &t.mesh.triangles {
            let [a, b, c] = tri.map(|i| t.mesh.positions[i as usize]);
            let Some(n) = (b - a).cross(c - a).try_normalize() else {
                continue;
            };
            for _ in 0..2 {
                let (x, y) = (rng.next(), rng.next());
                let (x, y) = if x + y > 1.0 {
                    (1.0 - x, 1.0 - y)
                } else {
                    (x, y)
                };
                let p = a + (b - a) * x + (c - a) * y;
                // Along the triangle's normal and along ∇F (by central differences).
                let grad = DVec3::from_array(std::array::from_fn(|k| {
                    let mut e = DVec3::ZERO;
                    e[k] = 1e-7;
                    (solid.implicit(p + e) - solid.implicit(p - e)) / 2e-7
                }));
                let mut nearest = a.distance(p).min(b.distance(p)).min(c.distance(p));
                for dir in [Some(n), grad.try_normalize()].into_iter().flatten() {
                    let along = solid
                        .crossings(p - dir * 0.1, dir)
                        .iter()
                        .map(|&(t, _)| (t - 0.1).abs())
                        .fold(f64::INFINITY, f64::min);
                    nearest = nearest.min(along);
                }
                if nearest > t.chordal_error {
                    over += 1;
                }
                worst = worst.max(nearest);
            }
        }
        let points = 2 * t.mesh.triangles.len();
        println!(
            "asked {max_error:e}: reported {:e}, worst {worst:e}, {over} of {points} points over",
            t.chordal_error
        );
        // The mesher measures at probes, so a point between them may be a little farther
        // (on the reach-limited solid's tighter rims, up to 1.26 times at 2e-3).
        assert!(over * 1000 <= points, "{over} of {points} points over");
        assert!(
            worst <= 1.35 * t.chordal_error,
            "{worst:e} against {:e}",
            t.chordal_error
        );
    }
}

/// The same mesh, bit for bit, whatever the number of threads.
#[test]
fn tessellation_does_not_depend_on_the_thread_count() {
    let solid = SampleSolid::build(&demo_points(), &SampleSolidOptions::default()).unwrap();
    let meshes: Vec<_> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let t = pool.install(|| solid.tessellate(2e-3));
            (
                t.mesh.triangles,
                t.mesh
                    .positions
                    .iter()
                    .map(|p| p.to_array().map(f64::to_bits))
                    .collect::<Vec<_>>(),
                t.chordal_error.to_bits(),
            )
        })
        .collect();
    assert!(meshes[1..].iter().all(|m| *m == meshes[0]));
}
