//! DMS sample solids: build time and triangle count for the real samples and for 10⁴ and 10⁵
//! generated ones; points per second of the batch evaluator.
//!
//! `cargo bench --bench dms` (figures are printed once per case before timing).

use std::time::Instant;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::{DVec2, DVec3};
use prismview::composition::Ratios;
use prismview::solid::samples::{SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;

/// Deterministic clustered compositions inside the prism (three trends of spinel).
fn generated(count: usize) -> Vec<DVec3> {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|i| {
            let c = [(0.55, 0.08, 0.35), (0.45, 0.3, 0.6), (0.7, 0.15, 0.8)][i % 3];
            let t = next();
            let jitter = |x: f64, r: f64, n: &mut dyn FnMut() -> f64| {
                (x + r * (n() + n() - 1.0)).clamp(0.0, 1.0)
            };
            Ratios {
                cr_num: jitter(c.0 + 0.1 * t, 0.06, &mut next),
                fe3_num: jitter(c.1 + 0.05 * t, 0.04, &mut next),
                fe2_num: jitter(c.2 + 0.15 * t, 0.05, &mut next),
            }
            .to_prism()
        })
        .collect()
}

fn real() -> Option<Vec<DVec3>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/Schoneveld2020.csv"
    );
    let mut reader = csv::Reader::from_path(path).ok()?;
    let h = reader.headers().ok()?.clone();
    let col = |n: &str| h.iter().position(|x| x == n);
    let cols: Vec<usize> = ["Cr_apfu", "Al_apfu", "Fe3_apfu", "Fe2_apfu", "Mg_apfu"]
        .iter()
        .map(|n| col(n))
        .collect::<Option<_>>()?;
    let mut out = vec![];
    for r in reader.records().flatten() {
        let v: Option<Vec<f64>> = cols
            .iter()
            .map(|&k| r.get(k)?.trim().parse().ok())
            .collect();
        let Some(v) = v else { continue };
        if v[2] < 0.0 || v[0] + v[1] <= 0.0 || v[3] + v[4] <= 0.0 {
            continue;
        }
        out.push(
            Ratios {
                cr_num: v[0] / (v[0] + v[1]),
                fe3_num: v[2] / (v[2] + v[0] + v[1]),
                fe2_num: v[3] / (v[3] + v[4]),
            }
            .to_prism(),
        );
    }
    Some(out)
}

fn build(c: &mut Criterion) {
    let mut cases: Vec<(String, Vec<DVec3>)> = vec![];
    if let Some(p) = real() {
        cases.push((format!("schoneveld{}", p.len()), p));
    } else {
        eprintln!("Schoneveld2020.csv not found: the real-data case is skipped");
    }
    cases.push(("generated10k".into(), generated(10_000)));
    cases.push(("generated100k".into(), generated(100_000)));
    let mut group = c.benchmark_group("dms_build");
    group.sample_size(10);
    for (name, points) in &cases {
        let opts = SampleSolidOptions::default();
        let t = Instant::now();
        let solid = SampleSolid::build(points, &opts).expect("solid");
        let built = t.elapsed();
        let t = Instant::now();
        let tess = solid.tessellate(0.02);
        let r = solid.report();
        eprintln!(
            "{name}: build {built:?} ({} knots, {} basis functions, {} rounds, {:.3} inside); \
             tessellate(0.02) {:?}: {} triangles, error {:.2e}",
            r.knots,
            r.basis_functions,
            r.rounds,
            r.fraction_inside,
            t.elapsed(),
            tess.mesh.triangles.len(),
            tess.chordal_error
        );
        group.bench_with_input(BenchmarkId::new("build", name), points, |b, p| {
            b.iter(|| SampleSolid::build(p, &opts).expect("solid"))
        });
    }
    group.finish();

    // The batch evaluator on a 256×256 grid over the support of the 10⁴-sample solid.
    let solid = SampleSolid::build(&cases[cases.len() - 2].1, &SampleSolidOptions::default())
        .expect("solid");
    // The largest cluster's space.
    let space = solid
        .clusters()
        .iter()
        .map(|c| c.space())
        .max_by_key(|s| s.len())
        .expect("a cluster");
    let g = space.grid();
    let n = 256;
    let grid: Vec<DVec2> = (0..n * n)
        .map(|k| {
            let f = DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) / n as f64;
            g.origin + f * DVec2::new(g.nx as f64, g.ny as f64) * g.cell
        })
        .collect();
    let coeffs = vec![1.0; space.len()];
    let mut group = c.benchmark_group("dms_evaluate");
    group.sample_size(10);
    group.throughput(Throughput::Elements(grid.len() as u64));
    group.bench_function("batch_grid_256x256_degree2", |b| {
        b.iter(|| space.evaluate_many(&grid, [&coeffs, &coeffs]))
    });
    group.finish();
}

criterion_group!(benches, build);
criterion_main!(benches);
