//! Issue 21's figures of legibility, at the default view (800x600) of the demo, of README's
//! Norilsk example and of a small real scene, computed as `../shared/peers/legibility.py`
//! computes them from the PNGs and the thickness NPY:
//!
//! - every solid's median colour difference ΔE (CIELAB, CIE76) from the background, over the
//!   pixels it alone covers, is at least [`MIN_DELTA_E`];
//! - in the pixels where two or more solids lie, each pair of the physical, pattern-first,
//!   samples-first and intersection pictures differs by at least 10 levels in some channel in
//!   at least [`MIN_PAIR_SHARE`] of them;
//! - the solids span at least [`MIN_SPAN`] of the image's width or height.

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;
use prismview::commands::fit_pattern::{self, FitPatternArgs};
use prismview::render::pipeline::BACKGROUND;
use prismview::render::{render, Frame, Mode, RenderOptions};
use prismview::scene::{self, OrbitView, Scene, SceneSolid, SceneSource};
use prismview::solid::pattern::fit::FitOptions;
use prismview::solid::shapes::icosphere;
use prismview::solid::{MeshSolid, SolidKind};

use crate::common::real::{real_data_dir, rows_where};

const MIN_DELTA_E: f64 = 12.0;
const MIN_PAIR_SHARE: f64 = 0.5;
const MIN_SPAN: f64 = 0.4;
const SIZE: (u32, u32) = (800, 600);
const MODES: [Mode; 4] = [
    Mode::Physical,
    Mode::PatternFirst,
    Mode::SamplesFirst,
    Mode::Intersection,
];

/// sRGB → CIELAB (D65), as legibility.py converts.
fn lab([r, g, b]: [u8; 3]) -> [f64; 3] {
    let lin = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let (r, g, b) = (lin(r), lin(g), lin(b));
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.9505;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.089;
    let f = |t: f64| {
        if t > 0.008856 {
            t.cbrt()
        } else {
            7.787 * t + 16.0 / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

fn rgb(f: &Frame, i: usize) -> [u8; 3] {
    [f.rgba[4 * i], f.rgba[4 * i + 1], f.rgba[4 * i + 2]]
}

/// The figures of one scene's four pictures (`frames` in the order of [`MODES`]).
#[derive(Debug)]
struct Legibility {
    /// Per solid, the median ΔE over the pixels it alone covers (`None`: it covers none alone).
    delta_e: Vec<Option<f64>>,
    overlap_px: usize,
    /// Per pair of modes, the share of the overlap pixels where they differ by ≥ 10 levels.
    pairs: Vec<(Mode, Mode, f64)>,
    span: f64,
}

fn legibility(frames: &[Frame]) -> Legibility {
    let f = &frames[0];
    let (w, h, s) = (f.width as usize, f.height as usize, f.solids);
    let covers = |i: usize, k: usize| f.thickness[i * (s + 1) + k] > 0.0;
    let count = |i: usize| (0..s).filter(|&k| covers(i, k)).count();
    // The background: the commonest colour where no solid lies.
    let mut colours = std::collections::HashMap::new();
    for i in (0..w * h).filter(|&i| count(i) == 0) {
        *colours.entry(rgb(f, i)).or_insert(0usize) += 1;
    }
    let bg = lab(colours
        .into_iter()
        .max_by_key(|&(c, n)| (n, c))
        .expect("background")
        .0);
    let delta_e = (0..s)
        .map(|k| {
            let mut d: Vec<f64> = (0..w * h)
                .filter(|&i| covers(i, k) && count(i) == 1)
                .map(|i| {
                    let l = lab(rgb(f, i));
                    (0..3).map(|c| (l[c] - bg[c]).powi(2)).sum::<f64>().sqrt()
                })
                .collect();
            d.sort_by(f64::total_cmp);
            // numpy's median: the mean of the two middle values of an even count.
            (!d.is_empty()).then(|| 0.5 * (d[(d.len() - 1) / 2] + d[d.len() / 2]))
        })
        .collect();
    let overlap: Vec<usize> = (0..w * h)
        .filter(|&i| f.thickness[i * (s + 1) + s] > 0.0)
        .collect();
    let mut pairs = Vec::new();
    for a in 0..frames.len() {
        for b in a + 1..frames.len() {
            let differ = overlap
                .iter()
                .filter(|&&i| {
                    let (p, q) = (rgb(&frames[a], i), rgb(&frames[b], i));
                    (0..3).any(|c| p[c].abs_diff(q[c]) >= 10)
                })
                .count();
            pairs.push((
                MODES[a],
                MODES[b],
                differ as f64 / overlap.len().max(1) as f64,
            ));
        }
    }
    let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
    for i in (0..w * h).filter(|&i| count(i) > 0) {
        let (x, y) = (i % w, i / w);
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    }
    let span = if hi[0] >= lo[0] {
        ((hi[0] - lo[0] + 1) as f64 / w as f64).max((hi[1] - lo[1] + 1) as f64 / h as f64)
    } else {
        0.0
    };
    Legibility {
        delta_e,
        overlap_px: overlap.len(),
        pairs,
        span,
    }
}

/// The scene's four pictures at the default view the `render` command takes.
fn default_views(scene: &Scene) -> Vec<Frame> {
    let camera = OrbitView {
        focus: scene.focus(),
        ..OrbitView::default()
    }
    .camera(SIZE.0, SIZE.1);
    MODES
        .iter()
        .map(|&mode| {
            render(
                scene,
                &camera,
                &RenderOptions {
                    mode,
                    ..RenderOptions::default()
                },
            )
        })
        .collect()
}

#[track_caller]
fn assert_legible(name: &str, scene: &Scene) {
    let l = legibility(&default_views(scene));
    println!("{name}: {l:?}");
    assert_eq!(l.delta_e.len(), scene.solids.len());
    for (k, d) in l.delta_e.iter().enumerate() {
        let d = d.unwrap_or_else(|| panic!("{name}: solid {k} covers no pixel alone"));
        assert!(d >= MIN_DELTA_E, "{name}: solid {k}'s median ΔE {d:.1}");
    }
    assert!(l.overlap_px > 0, "{name}: the solids do not overlap");
    for (a, b, share) in &l.pairs {
        assert!(
            *share >= MIN_PAIR_SHARE,
            "{name}: {a:?} and {b:?} differ in {share:.3}"
        );
    }
    assert!(l.span >= MIN_SPAN, "{name}: the solids span {:.3}", l.span);
}

/// A pattern fitted (fit-pattern's defaults) to `pattern_csv` and the sample solid of
/// `samples_csv`, loaded as the command line loads them; the files go to `dir`.
fn fitted_scene(dir: &Path, pattern_csv: (&str, String), samples_csv: (&str, String)) -> Scene {
    let write = |(name, text): (&str, String)| {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).expect("writable");
        path
    };
    let (history, samples) = (write(pattern_csv), write(samples_csv));
    let toml = dir.join("trend.toml");
    let fit = FitOptions::default();
    fit_pattern::run(&FitPatternArgs {
        input: history,
        out: toml.clone(),
        coverage: fit.coverage,
        rings: fit.rings,
        around: fit.around,
        sheet: None,
    })
    .expect("fit-pattern");
    scene::load(&SceneSource {
        patterns: vec![toml],
        samples: vec![samples],
        ..SceneSource::default()
    })
    .expect("scene")
    .scene
}

#[test]
fn the_demo_is_legible_at_its_default_view() {
    let scene = scene::load(&SceneSource::default()).expect("demo").scene;
    assert_legible("demo", &scene);
}

/// README's example: the trend of Barnes & Kunilov's analyses, the sample solid of the rest.
fn norilsk_scene(tmp: &Path) -> Option<Scene> {
    let dir = real_data_dir()?;
    let historical = |r: &str| r == "Barnes and Kunilov, 2000";
    Some(fitted_scene(
        tmp,
        ("historical", rows_where(&dir, "Reference", historical)),
        ("new", rows_where(&dir, "Reference", |r| !historical(r))),
    ))
}

/// README's example: its sample solid is mostly inside the trend, so the pixels it covers
/// alone are its small pieces — a column cut down to a sliver by the Fe³⁺-free face, lenses
/// around lone analyses — which show only because each piece takes its own medium.
#[test]
fn the_norilsk_example_is_legible_at_its_default_view() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let Some(scene) = norilsk_scene(tmp.path()) else {
        return;
    };
    assert_legible("norilsk", &scene);
}

/// A small real scene: the pattern of the 34 analyses of one section, the samples of another.
#[test]
fn a_small_real_scene_is_legible_at_its_default_view() {
    let Some(dir) = real_data_dir() else { return };
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = fitted_scene(
        tmp.path(),
        (
            "pattern",
            rows_where(&dir, "Section", |s| s == "UK35-229.9"),
        ),
        (
            "samples",
            rows_where(&dir, "Section", |s| s == "OYG2-1213.3"),
        ),
    );
    assert_legible("small", &scene);
}

/// A sample solid's pieces each take the medium of their own mean chord (DESIGN.md §7's
/// density, piece by piece): a lens around a lone analysis shows as clearly as the main
/// trend, where one medium for the whole solid, as a mesh gets, leaves it faint.
#[test]
fn every_piece_of_a_sample_solid_shows_alike() {
    let (big, small) = (
        (DVec3::new(0.5, 0.35, 0.5), 0.15),
        (DVec3::new(0.3, 0.15, 0.8), 0.02),
    );
    let mut mesh = icosphere(4, big.0, big.1);
    mesh.append(&icosphere(4, small.0, small.1));
    // The median ΔE of the pixels whose rays pass through each sphere, for a solid of `kind`.
    let medians = |kind| {
        let solid = SceneSolid::new("set", kind, Arc::new(MeshSolid::new(mesh.clone()).unwrap()));
        let scene = Scene {
            solids: vec![solid],
            ..Scene::default()
        };
        let camera = OrbitView {
            focus: scene.focus(),
            ..OrbitView::default()
        }
        .camera(SIZE.0, SIZE.1);
        let f = render(&scene, &camera, &RenderOptions::default());
        let bg = lab(BACKGROUND.0);
        [big, small].map(|(centre, radius)| {
            let mut d: Vec<f64> = (0..f.width * f.height)
                .filter(|&i| f.thickness[2 * i as usize] > 0.0)
                .filter(|&i| {
                    let (o, dir) = camera.pixel_ray(f64::from(i % f.width), f64::from(i / f.width));
                    let to = centre - o;
                    (to - dir.normalize() * to.dot(dir.normalize())).length() < radius
                })
                .map(|i| {
                    let l = lab(rgb(&f, i as usize));
                    (0..3).map(|c| (l[c] - bg[c]).powi(2)).sum::<f64>().sqrt()
                })
                .collect();
            assert!(
                d.len() > 20,
                "{kind:?}: {} pixels of the sphere at {centre}",
                d.len()
            );
            d.sort_by(f64::total_cmp);
            d[d.len() / 2]
        })
    };
    let [trend, lens] = medians(SolidKind::Samples);
    println!("sample solid: trend ΔE {trend:.1}, lens ΔE {lens:.1}");
    assert!(lens >= MIN_DELTA_E && (lens / trend - 1.0).abs() < 0.25);
    let [trend, lens] = medians(SolidKind::Mesh);
    println!("one medium: trend ΔE {trend:.1}, lens ΔE {lens:.1}");
    assert!(lens < 0.5 * trend, "the test tells the two apart");
}
