//! The `classify` command end to end on a scene of analytic solids: the CSV's columns and
//! values, and the JSON summary (fractions, volumes, overlap and IoU).

use std::sync::Arc;

use crate::common::analytic::{Cuboid, Sphere};
use glam::DVec3;
use prismview::analysis::{ClassifyInput, SampleRow};
use prismview::commands::classify::{run, ClassifyArgs};
use prismview::commands::{ReportTarget, UsageError};
use prismview::composition::{Ratios, RowIssue};
use prismview::scene::{Scene, SceneSolid};
use prismview::solid::SolidKind;
use serde_json::Value;

const PATTERN: Sphere = Sphere {
    centre: DVec3::new(0.5, 0.3, 0.5),
    radius: 0.2,
};

fn scene(samples_solid: Arc<dyn prismview::solid::Surface>) -> Scene {
    Scene {
        solids: vec![
            SceneSolid::new(
                "Norilsk trend (test)",
                SolidKind::Pattern,
                Arc::new(PATTERN),
            ),
            SceneSolid::new(
                "Norilsk-Trend test",
                SolidKind::Pattern,
                Arc::new(Cuboid {
                    min: DVec3::new(0.1, 0.1, 0.1),
                    max: DVec3::new(0.4, 0.4, 0.4),
                }),
            ),
            SceneSolid::new("grains", SolidKind::Samples, samples_solid),
        ],
        samples: vec![],
        ..Scene::default()
    }
}

fn rows(points: &[(&str, DVec3)]) -> Vec<SampleRow> {
    points
        .iter()
        .enumerate()
        .map(|(k, (name, p))| {
            SampleRow::at(
                k as u64 + 2,
                vec![name.to_string(), "Talnakh, \"NW\"".into()],
                *p,
            )
        })
        .collect()
}

#[test]
fn csv_rows_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (out, summary) = (dir.path().join("c.csv"), dir.path().join("s.json"));
    let points = [
        ("centre", DVec3::new(0.5, 0.3, 0.5)),
        ("in both", DVec3::new(0.35, 0.3, 0.38)),
        ("box only", DVec3::new(0.15, 0.15, 0.15)),
        ("far", DVec3::new(0.9, 0.8, 0.9)),
    ];
    let inputs = [ClassifyInput {
        name: "new.csv".into(),
        headers: vec!["sample".into(), "x".into()],
        rows: rows(&points),
        skipped: vec![
            RowIssue {
                line: 3,
                column: Some(4),
                reason: "MgO: 'x' is not a number".into(),
            },
            RowIssue {
                line: 7,
                column: None,
                reason: "Cr + Al + Fe3+ is 0: the ratios are undefined".into(),
            },
        ],
    }];
    let args = ClassifyArgs {
        out: Some(out.clone()),
        summary: Some(ReportTarget::File(summary.clone())),
    };
    run(&args, &scene(Arc::new(PATTERN)), &inputs).unwrap();

    let mut csv = csv::Reader::from_path(&out).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "line",
            "sample",
            "input_x",
            "cr_num",
            "fe3_num",
            "fe2_num",
            "x",
            "y",
            "z",
            "inside_norilsk_trend_test",
            "distance_norilsk_trend_test",
            "inside_norilsk_trend_test_2",
            "distance_norilsk_trend_test_2",
        ]
    );
    let records: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 4);
    let want = [("1", "0"), ("1", "1"), ("0", "1"), ("0", "0")];
    for (r, ((name, p), (a, b))) in records.iter().zip(points.iter().zip(want)) {
        assert_eq!(&r[1], *name);
        assert_eq!(&r[2], "Talnakh, \"NW\"", "text survives quoting");
        let ratios = Ratios::from_prism(*p);
        let read = |k: usize| r[k].parse::<f64>().unwrap();
        assert_eq!(
            [read(3), read(4), read(5)],
            [ratios.cr_num, ratios.fe3_num, ratios.fe2_num]
        );
        assert_eq!(read(6), p.x);
        assert_eq!((&r[9], &r[11]), (a, b), "{name}");
        let d: f64 = r[10].parse().unwrap();
        assert_eq!(d <= 0.0, a == "1");
        let exact = (*p - PATTERN.centre).length() - PATTERN.radius;
        assert!((d - exact).abs() < 1e-4, "{name}: {d} vs {exact}");
    }
    assert_eq!(&records[0][0], "2");

    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let p = &s["patterns"][0];
    assert_eq!(p["samples"], 4);
    assert_eq!(p["inside"], 2);
    assert_eq!(p["fraction_inside"], 0.5);
    let v = p["volume_mesh"].as_f64().unwrap();
    assert!((v / PATTERN.volume() - 1.0).abs() < 1e-3, "{v}");
    let o = &p["overlaps"][0];
    assert_eq!(o["samples_solid"], "grains");
    // The sample solid is the pattern's sphere, its mesh coarser (the level its volume
    // needs): IoU 1 but for that mesh's estimated volume error.
    let (sv, se) = (
        o["samples_volume_mesh"].as_f64().unwrap(),
        o["samples_volume_mesh_error"].as_f64().unwrap(),
    );
    assert!(se > 0.0 && se <= 1e-2 * sv, "{se} of {sv}");
    let iou = o["iou"]["value"].as_f64().unwrap();
    assert!(
        iou <= 1.0 && 1.0 - iou <= 2.0 * se / sv,
        "IoU {iou}, volume {sv} ± {se}"
    );
    let overlap = o["overlap"]["value"].as_f64().unwrap();
    // The overlap is the sample solid's mesh: within its estimated error of the sphere's.
    let off = (overlap - PATTERN.volume()).abs();
    assert!(off <= se, "{overlap}: {off} off, estimated {se}");
    let err = o["overlap"]["error_estimate"].as_f64().unwrap();
    assert!(err < 1e-3 * overlap, "{err}");
    assert_eq!(s["integration_res"], 512);
    let skipped = s["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 2);
    assert_eq!(skipped[0]["file"], "new.csv");
    assert_eq!(skipped[0]["line"], 3);
    assert_eq!(skipped[0]["field"], 4);
    assert_eq!(skipped[0]["reason"], "MgO: 'x' is not a number");
    assert!(skipped[1]["field"].is_null());
    assert_eq!(skipped[1]["line"], 7);
}

#[test]
fn disjoint_sample_solid_has_iou_0_and_errors_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let far = Sphere {
        centre: DVec3::new(0.5, 0.3, 0.95),
        radius: 0.2,
    };
    let summary = dir.path().join("s.json");
    let inputs = |n: &str| ClassifyInput {
        name: n.into(),
        headers: vec!["sample".into()],
        rows: vec![SampleRow::at(2, vec![n.into()], DVec3::new(0.5, 0.3, 0.5))],
        ..ClassifyInput::default()
    };
    let args = ClassifyArgs {
        out: Some(dir.path().join("c.csv")),
        summary: Some(ReportTarget::File(summary.clone())),
    };
    // Two sample files: a `set` column comes first.
    run(
        &args,
        &scene(Arc::new(far)),
        &[inputs("a.csv"), inputs("b.csv")],
    )
    .unwrap();
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["patterns"][0]["overlaps"][0]["iou"]["value"], 0.0);
    assert_eq!(s["patterns"][0]["inside"], 2);
    let text = std::fs::read_to_string(dir.path().join("c.csv")).unwrap();
    assert!(
        text.starts_with("set,line,sample,cr_num,fe3_num,fe2_num,x,y,z,"),
        "{text}"
    );
    assert!(text.contains("\nb.csv,2,b.csv,"), "{text}");

    let no_pattern = Scene {
        solids: vec![SceneSolid::new("s", SolidKind::Samples, Arc::new(far))],
        samples: vec![],
        ..Scene::default()
    };
    let e = run(&args, &no_pattern, &[inputs("a.csv")]).unwrap_err();
    assert!(e.downcast_ref::<UsageError>().is_some(), "{e}");
    let e = run(&args, &scene(Arc::new(far)), &[]).unwrap_err();
    assert!(e.downcast_ref::<UsageError>().is_some(), "{e}");
    let bad = ClassifyArgs {
        out: Some(dir.path().join("missing/dir/c.csv")),
        summary: None,
    };
    let e = run(&bad, &scene(Arc::new(far)), &[inputs("a.csv")]).unwrap_err();
    assert!(format!("{e:#}").contains("c.csv"), "{e:#}");
}

#[test]
fn the_csv_and_summary_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let points: Vec<(&str, DVec3)> = (0..200)
        .map(|k| {
            let t = k as f64 / 200.0;
            (
                "p",
                DVec3::new(0.2 + 0.6 * t, 0.3 + 0.1 * (9.0 * t).sin(), 0.5),
            )
        })
        .collect();
    let inputs = [ClassifyInput {
        name: "a.csv".into(),
        headers: vec!["sample".into(), "site".into()],
        rows: rows(&points),
        ..ClassifyInput::default()
    }];
    let outputs: Vec<(String, String)> = [1, 3]
        .iter()
        .map(|&threads| {
            let (out, summary) = (
                dir.path().join(format!("c{threads}.csv")),
                dir.path().join(format!("s{threads}.json")),
            );
            let args = ClassifyArgs {
                out: Some(out.clone()),
                summary: Some(ReportTarget::File(summary.clone())),
            };
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| run(&args, &scene(Arc::new(PATTERN)), &inputs))
                .unwrap();
            (
                std::fs::read_to_string(out).unwrap(),
                std::fs::read_to_string(summary).unwrap(),
            )
        })
        .collect();
    assert_eq!(outputs[0], outputs[1]);
}

/// Volume of the part of `s` on the inner side of a plane at signed distance `offset` from
/// its centre (the cap beyond the plane left out).
fn sphere_without_cap(s: &Sphere, offset: f64) -> f64 {
    let h = s.radius - offset;
    s.volume() - std::f64::consts::PI * h * h * (3.0 * s.radius - h) / 3.0
}

#[test]
fn volumes_overlap_and_iou_are_of_the_solids_clipped_to_the_prism() {
    // A pattern and a sample solid across the Fe³⁺ = 0 face (y = 0), overlapping on both
    // sides of it.
    let pattern = Sphere {
        centre: DVec3::new(0.5, 0.05, 0.2),
        radius: 0.2,
    };
    let samples = Sphere {
        centre: DVec3::new(0.5, 0.05, 0.35),
        radius: 0.15,
    };
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    let args = ClassifyArgs {
        out: Some(dir.path().join("c.csv")),
        summary: Some(ReportTarget::File(summary.clone())),
    };
    let inputs = [ClassifyInput {
        name: "a.csv".into(),
        headers: vec!["sample".into()],
        rows: rows(&[("on the face", DVec3::new(0.5, 0.0, 0.2))]),
        skipped: Vec::new(),
    }];
    let figures = |clipped: bool| {
        let mut scene = Scene {
            solids: vec![
                SceneSolid::new("trend", SolidKind::Pattern, Arc::new(pattern)),
                SceneSolid::new("grains", SolidKind::Samples, Arc::new(samples)),
            ],
            ..Scene::default()
        };
        if !clipped {
            scene.clip = None;
        }
        run(&args, &scene, &inputs).unwrap();
        let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        let p = s["patterns"][0].clone();
        // A composition on a face of the prism is inside it, and inside the pattern.
        assert_eq!(p["inside"], 1);
        p
    };
    let f = |v: &Value| v.as_f64().unwrap();
    let p = figures(true);
    let o = &p["overlaps"][0];
    // The caps beyond y = 0 are gone, in the mesh volumes and in the integrals.
    let (vp, vs) = (
        sphere_without_cap(&pattern, 0.05),
        sphere_without_cap(&samples, 0.05),
    );
    for (got, want) in [
        (f(&p["volume_mesh"]), vp),
        (f(&p["volume_integrated"]["value"]), vp),
        (f(&o["samples_volume_mesh"]), vs),
        (f(&o["samples_volume_integrated"]["value"]), vs),
    ] {
        assert!((got / want - 1.0).abs() < 3e-3, "{got} against {want}");
    }
    let overlap = f(&o["overlap"]["value"]);
    let iou = f(&o["iou"]["value"]);
    assert!(
        overlap > 0.0 && overlap <= vp.min(vs) * (1.0 + 1e-3),
        "{overlap}"
    );
    assert!(iou > 0.0 && iou <= 1.0, "{iou}");
    // Whole (--no-clip): the whole spheres, and a larger overlap.
    let raw = figures(false);
    assert!((f(&raw["volume_mesh"]) / pattern.volume() - 1.0).abs() < 3e-3);
    assert!(f(&raw["overlaps"][0]["overlap"]["value"]) > overlap * 1.05);
}
