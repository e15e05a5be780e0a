//! Recalculation speed (DESIGN.md §14: 10⁶ rows in ≤ 2 s, issue 3: ≥ 5×10⁵ rows/s).
//!
//! `cargo bench --bench recalc` measures the per-row Droop recalculation, a whole file read from
//! memory, and `recalc` of a generated 10⁶-row file in the temporary directory written to a file
//! there, each reported in rows per second.

use std::fmt::Write as _;
use std::fs::File;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prismview::commands::recalc::recalculate;
use prismview::composition::{Analysis, Oxide, ReadOptions, SampleReader};

/// A small deterministic generator (xorshift64*), so every run reads the same file.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

const HEADER: &str = "Sample,Location,SiO2,TiO2,Al2O3,Cr2O3,V2O3,FeO,MnO,MgO,NiO,ZnO,Total\n";

/// Oxide wt% of a random spinel: trivalent Al, Cr, Fe³⁺ and divalent Mg, Fe²⁺ in random
/// proportions, iron reported as total FeO, plus minor Si, Ti, V, Mn, Ni, Zn.
fn random_oxides(rng: &mut Rng) -> [f64; 10] {
    let (a, c, f) = (rng.uniform(), rng.uniform(), 0.3 * rng.uniform());
    let s = a + c + f + 1e-9;
    let (al, cr, fe3) = (2.0 * a / s, 2.0 * c / s, 2.0 * f / s);
    let mg = rng.uniform();
    let minor = |rng: &mut Rng, scale: f64| scale * rng.uniform();
    let mut wt = [
        minor(rng, 0.3),
        minor(rng, 1.5),
        al / 2.0 * Oxide::Al2O3.molar_mass(),
        cr / 2.0 * Oxide::Cr2O3.molar_mass(),
        minor(rng, 0.4),
        ((1.0 - mg) + fe3) * Oxide::FeO.molar_mass(),
        minor(rng, 0.5),
        mg * Oxide::MgO.molar_mass(),
        minor(rng, 0.3),
        minor(rng, 0.4),
    ];
    let total: f64 = wt.iter().sum();
    for w in &mut wt {
        *w *= 100.0 / total;
    }
    wt
}

fn generated_csv(rows: usize) -> String {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut text = String::with_capacity(rows * 100);
    text.push_str(HEADER);
    for i in 0..rows {
        let wt = random_oxides(&mut rng);
        let _ = write!(text, "S{i},Talnakh");
        for w in wt {
            let _ = write!(text, ",{w:.3}");
        }
        let _ = writeln!(text, ",{:.2}", wt.iter().sum::<f64>());
    }
    text
}

fn per_row(c: &mut Criterion) {
    let mut rng = Rng(7);
    let columns = [
        Oxide::SiO2,
        Oxide::TiO2,
        Oxide::Al2O3,
        Oxide::Cr2O3,
        Oxide::V2O3,
        Oxide::FeO,
        Oxide::MnO,
        Oxide::MgO,
        Oxide::NiO,
        Oxide::ZnO,
    ];
    let analyses: Vec<Analysis> = (0..1000)
        .map(|_| {
            let wt = random_oxides(&mut rng);
            columns
                .iter()
                .zip(wt)
                .fold(Analysis::default(), |a, (&o, w)| a.with(o, w))
        })
        .collect();
    let mut group = c.benchmark_group("recalc");
    group.throughput(Throughput::Elements(analyses.len() as u64));
    group.bench_function("droop_per_row", |b| {
        b.iter(|| {
            for a in &analyses {
                let f = black_box(a).formula().unwrap();
                black_box(f.placement().unwrap());
            }
        })
    });
    group.finish();
}

fn whole_file(c: &mut Criterion) {
    let rows = 100_000;
    let text = generated_csv(rows);
    let mut group = c.benchmark_group("recalc");
    group.throughput(Throughput::Elements(rows as u64));
    group.sample_size(10);
    group.bench_function("file_in_memory_1e5_rows", |b| {
        b.iter(|| {
            let mut reader =
                SampleReader::new("bench.csv", text.as_bytes(), &ReadOptions::default()).unwrap();
            let summary = recalculate(&mut reader, std::io::sink(), false, |_| {}).unwrap();
            assert_eq!(summary.written, rows as u64);
        })
    });
    group.finish();
}

fn file_on_disk(c: &mut Criterion) {
    let rows = 1_000_000;
    let dir = std::env::temp_dir();
    let input = dir.join("prismview-bench-recalc-1e6.csv");
    let output = dir.join("prismview-bench-recalc-1e6-out.csv");
    std::fs::write(&input, generated_csv(rows)).unwrap();
    let mut group = c.benchmark_group("recalc");
    group.throughput(Throughput::Elements(rows as u64));
    group.sample_size(10);
    group.bench_function("file_on_disk_1e6_rows", |b| {
        b.iter(|| {
            let file = File::open(&input).unwrap();
            let mut reader = SampleReader::new("bench.csv", file, &ReadOptions::default()).unwrap();
            let out = File::create(&output).unwrap();
            let summary = recalculate(&mut reader, out, false, |_| {}).unwrap();
            assert_eq!(summary.written, rows as u64);
        })
    });
    group.finish();
    let _ = std::fs::remove_file(&input);
    let _ = std::fs::remove_file(&output);
}

criterion_group!(benches, per_row, whole_file, file_on_disk);
criterion_main!(benches);
