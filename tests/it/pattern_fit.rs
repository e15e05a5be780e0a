//! fit-pattern: coverage on the real Schoneveld et al. (2020) spinels, checked again through the
//! written TOML with the exact inside test; degenerate inputs give an error or a thin solid.

use std::path::Path;

use crate::common::real::{schoneveld_points, SCHONEVELD};
use crate::common::shared_data;
use glam::DVec3;
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::pattern::file::PatternSpec;
use prismview::solid::pattern::fit::{fit_pattern, fit_pattern_report, FitError, FitOptions};
use prismview::solid::{PatternSolid, Surface};

#[test]
fn coverage_on_schoneveld_2020() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    println!("{} usable rows", points.len());
    assert!(points.len() > 400);
    for coverage in [0.5, 0.9, 0.99] {
        let opts = FitOptions {
            coverage,
            ..FitOptions::default()
        };
        let (spec, report) = fit_pattern_report(&points, &opts).unwrap();
        // Independently: the written file, read back, and the exact inside test again.
        let (solid, _, _) = PatternSolid::from_toml_str("fit.toml", &spec.to_toml()).unwrap();
        let inside = points.iter().filter(|&&p| solid.contains(p)).count();
        let got = inside as f64 / points.len() as f64;
        let t = solid.tessellate(1e-3);
        let r = t.mesh.check().unwrap();
        println!(
            "coverage {coverage}: {got:.4} ({inside}/{}), scale {:.3}, volume {:.5}, {} triangles",
            points.len(),
            report.scale,
            r.volume,
            r.triangles
        );
        assert_eq!(inside, report.inside);
        assert!(
            (got - coverage).abs() <= 0.02 * coverage,
            "{got} for {coverage}"
        );
        assert_eq!(r.euler_characteristic, 2);
    }
}

#[test]
fn too_few_or_bad_points_are_errors() {
    let p = DVec3::new(0.5, 0.2, 0.4);
    let o = FitOptions::default();
    assert_eq!(fit_pattern(&[p; 3], &o), Err(FitError::TooFewPoints(3)));
    assert_eq!(fit_pattern(&[], &o), Err(FitError::TooFewPoints(0)));
    assert!(matches!(
        fit_pattern(&[p; 50], &o),
        Err(FitError::Coincident { count: 50, .. })
    ));
    let mut pts = vec![p; 10];
    pts[3].y = f64::NAN;
    assert_eq!(fit_pattern(&pts, &o), Err(FitError::NonFinite(3)));
    for coverage in [0.0, -0.1, 1.5, f64::NAN] {
        let bad = FitOptions {
            coverage,
            ..o.clone()
        };
        assert!(matches!(
            fit_pattern(&[p; 10], &bad),
            Err(FitError::Coverage(_))
        ));
    }
    let bad = FitOptions {
        around: 3,
        ..o.clone()
    };
    assert!(matches!(
        fit_pattern(&[p; 10], &bad),
        Err(FitError::Around { needed: 4, .. })
    ));
    let bad = FitOptions {
        rings: 4,
        ..o.clone()
    };
    assert!(matches!(
        fit_pattern(&[p; 10], &bad),
        Err(FitError::Rings { needed: 5, .. })
    ));
    let bad = FitOptions {
        degree: [3, 6],
        ..o
    };
    assert_eq!(fit_pattern(&[p; 10], &bad), Err(FitError::Degree([3, 6])));
}

fn check_solid(spec: &PatternSpec, points: &[DVec3]) -> usize {
    let (solid, _, _) = PatternSolid::from_toml_str("thin.toml", &spec.to_toml()).unwrap();
    let r = solid.tessellate(1e-3).mesh.check().unwrap();
    assert_eq!(r.euler_characteristic, 2);
    assert!(r.volume > 0.0 && r.volume.is_finite());
    points.iter().filter(|&&p| solid.contains(p)).count()
}

#[test]
fn collinear_points_give_a_thin_solid() {
    let pts: Vec<DVec3> = (0..40)
        .map(|i| DVec3::new(0.3, 0.2, 0.3) + DVec3::new(0.2, 0.1, 0.4) * (i as f64 / 39.0))
        .collect();
    let (spec, report) = fit_pattern_report(&pts, &FitOptions::default()).unwrap();
    let inside = check_solid(&spec, &pts);
    assert_eq!(inside, report.inside);
    assert!(inside >= 36, "{inside}");
    // Two distinct points are collinear too.
    let two: Vec<DVec3> = (0..8)
        .map(|i| if i % 2 == 0 { pts[0] } else { pts[39] })
        .collect();
    let spec = fit_pattern(&two, &FitOptions::default()).unwrap();
    check_solid(&spec, &two);
}

#[test]
fn coplanar_points_give_a_flat_solid() {
    let pts: Vec<DVec3> = (0..200)
        .map(|i| {
            let (a, b) = ((i % 20) as f64 / 19.0, (i / 20) as f64 / 9.0);
            DVec3::new(0.2 + 0.4 * a, 0.1 + 0.3 * b, 0.5)
        })
        .collect();
    for coverage in [0.5, 0.9] {
        let opts = FitOptions {
            coverage,
            ..FitOptions::default()
        };
        let (spec, report) = fit_pattern_report(&pts, &opts).unwrap();
        let inside = check_solid(&spec, &pts);
        assert_eq!(inside, report.inside);
        assert!(
            (report.coverage() - coverage).abs() < 0.05,
            "{}",
            report.coverage()
        );
    }
}

const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-pattern.toml");

/// Prism points of Schoneveld2020.csv through the composition reader (Droop recalculation of
/// the oxide wt%), as `prismview fit-pattern` sees them.
fn schoneveld_recalculated() -> Option<Vec<DVec3>> {
    let table = read_samples(&shared_data(SCHONEVELD)?, &ReadOptions::default()).unwrap();
    Some(table.rows.iter().map(|r| r.prism).collect())
}

/// Regenerates data/demo-pattern.toml from the real data, exactly as
/// `prismview fit-pattern ../shared/data/Schoneveld2020.csv --coverage 0.9` fits it, with a
/// name and citation (its colour is the palette's first for patterns):
/// `cargo test --test it pattern_fit::regenerate_demo_pattern -- --ignored`.
#[test]
#[ignore = "writes data/demo-pattern.toml"]
fn regenerate_demo_pattern() {
    let points = schoneveld_recalculated().expect("the Schoneveld 2020 data");
    let (mut spec, report) = fit_pattern_report(&points, &FitOptions::default()).unwrap();
    spec.name = "Norilsk-Talnakh spinel trend (90 %)".to_string();
    spec.source = format!(
        "Schoneveld, Barnes, Williams, Le Vaillant & Paterson (2020), Economic Geology, \
         doi:10.5382/econgeo.4747: {} spinel analyses (oxide wt%, Fe3+ by Droop 1987); \
         fit-pattern coverage 0.9, {} inside",
        points.len(),
        report.inside
    );
    spec.density = Some(1.0);
    let header = "# Demo pattern: a fit-pattern surface (coverage 0.9) around real spinel analyses.\n\
                  # Regenerate with: cargo test --test it pattern_fit::regenerate_demo_pattern -- --ignored\n\
                  # (reads ../shared/data/Schoneveld2020.csv; see tests/it/pattern_fit.rs).\n";
    std::fs::write(DEMO, format!("{header}{}", spec.to_toml())).unwrap();
}

#[test]
fn demo_pattern_loads_and_covers_its_data() {
    let (solid, meta, _) = PatternSolid::from_toml_file(Path::new(DEMO)).unwrap();
    assert!(meta.source.contains("doi:10.5382/econgeo.4747"));
    let r = solid.tessellate(1e-3).mesh.check().unwrap();
    assert_eq!(r.euler_characteristic, 2);
    let Some(points) = schoneveld_recalculated() else {
        return;
    };
    let inside = points.iter().filter(|&&p| solid.contains(p)).count() as f64;
    let got = inside / points.len() as f64;
    assert!((got - 0.9).abs() <= 0.018, "{got}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 12, ..Default::default() })]

    /// Small, clustered, duplicated clouds: an error or a closed solid, never a panic or NaN.
    #[test]
    fn small_clouds_never_panic(
        raw in proptest::collection::vec((0u8..4, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 0..40),
        coverage in 0.05f64..1.0,
    ) {
        // Snap some coordinates to a coarse lattice so duplicates and flat sets occur.
        let pts: Vec<DVec3> = raw
            .iter()
            .map(|&(snap, x, y, z)| {
                let q = |v: f64| if snap == 0 { (v * 2.0).round() / 2.0 } else { v };
                DVec3::new(q(x) * 0.5 + 0.2, q(y) * 0.4 + 0.05, if snap == 1 { 0.5 } else { q(z) })
            })
            .collect();
        let opts = FitOptions { coverage, ..FitOptions::default() };
        if let Ok((spec, report)) = fit_pattern_report(&pts, &opts) {
            proptest::prop_assert!(spec.rings.iter().flatten().flatten().all(|x| x.is_finite()));
            let inside = check_solid(&spec, &pts);
            proptest::prop_assert_eq!(inside, report.inside);
        }
    }
}
