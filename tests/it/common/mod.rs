//! Shared helpers for the tests.

pub mod analytic;
pub mod cli;
pub mod hull;
pub mod json;
pub mod real;

use std::path::{Path, PathBuf};

use glam::DVec2;
use prismview::spline::dms::DmsSpace;

/// Whether the tests run in CI: the environment variable `CI` is set (CI services set it;
/// empty, `0` and `false` count as unset). There an input a test needs must be present.
fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !matches!(v.as_str(), "" | "0" | "false"))
}

/// Says that a test cannot run without `what` and is skipped; in CI ([`in_ci`]) that fails
/// the test instead, so a missing input never passes for a checked one.
#[track_caller]
pub fn skip_without(what: &str) {
    assert!(!in_ci(), "{what}: required when CI is set");
    eprintln!("skipped: {what}");
}

/// The file `name` of `../shared/data` beside the repository, or `None` (and
/// [`skip_without`]) when it is not there.
#[track_caller]
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(name);
    if path.exists() {
        Some(path)
    } else {
        skip_without(&format!("{} is absent", path.display()));
        None
    }
}

/// SplitMix64: a deterministic stream of uniform numbers in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }

    pub fn point(&mut self, a: f64, b: f64) -> DVec2 {
        DVec2::new(self.range(a, b), self.range(a, b))
    }
}

/// Scattered vertices in the unit square with two rings of ghost vertices outside it, so the
/// partition of unity holds over the whole square.
pub fn scattered_vertices(count: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = Rng(seed);
    let mut v: Vec<DVec2> = vec![];
    while v.len() < count {
        let p = rng.point(0.0, 1.0);
        if v.iter().all(|q| q.distance(p) > 0.06) {
            v.push(p);
        }
    }
    let centre = DVec2::splat(0.5);
    for (radius, k) in [(0.95, 24), (1.5, 16)] {
        for i in 0..k {
            let a =
                (i as f64 + 0.5 * (radius > 1.0) as u8 as f64) * std::f64::consts::TAU / k as f64;
            v.push(centre + radius * DVec2::new(a.cos(), a.sin()));
        }
    }
    v
}

pub fn space(degree: usize, count: usize, seed: u64) -> DmsSpace {
    DmsSpace::new(scattered_vertices(count, seed), degree, None).expect("valid space")
}

/// Σ N at u.
pub fn basis_sum(space: &DmsSpace, u: DVec2) -> f64 {
    let ones = vec![1.0; space.len()];
    let mut s = Default::default();
    space.evaluate(u, [&ones], &mut s)[0].0
}

/// The width and height of the PNG at `path`.
pub fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    (reader.info().width, reader.info().height)
}
