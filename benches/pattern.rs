//! Pattern tessellation speed per level, with the triangles and measured chordal error of
//! each level printed once (the demo pattern, data/demo-pattern.toml). Also ray crossings
//! and the inside test of the exact engine.
//!
//! `cargo bench --bench pattern`

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::DVec3;
use prismview::solid::{Level, PatternSolid, Surface};

fn demo() -> PatternSolid {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/demo-pattern.toml");
    PatternSolid::from_toml_file(&path).expect("demo pattern").0
}

fn tessellation(c: &mut Criterion) {
    let solid = demo();
    let mut group = c.benchmark_group("pattern/tessellate");
    group.sample_size(10);
    for level in [0, 2, 4, 6, 8] {
        let e = Level::new(level).error();
        let t = solid.tessellate(e);
        eprintln!(
            "level {level}: asked {e:.2e}, {} triangles, measured chordal error {:.3e}",
            t.mesh.triangles.len(),
            t.chordal_error
        );
        group.bench_with_input(BenchmarkId::from_parameter(level), &e, |b, &e| {
            b.iter(|| black_box(solid.tessellate(e)))
        });
    }
    group.finish();
}

fn exact_engine(c: &mut Criterion) {
    let solid = demo();
    let centre = solid.bounds().centre();
    solid.crossings(centre, DVec3::X); // builds the seed mesh outside the timing
    c.bench_function("pattern/crossings", |b| {
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let a = k as f64 * 2.399_963;
            let d = DVec3::new(a.cos(), a.sin(), 0.3 * (a * 0.7).sin());
            black_box(solid.crossings(centre - d, d))
        })
    });
    c.bench_function("pattern/contains", |b| {
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let a = k as f64 * 2.399_963;
            let p = centre + DVec3::new(a.cos(), a.sin(), (a * 0.3).cos()) * 0.1;
            black_box(solid.contains(p))
        })
    });
}

criterion_group!(benches, tessellation, exact_engine);
criterion_main!(benches);
