//! Speed against error (DESIGN.md §12): the raster engine's thickness error against the exact
//! reference falls as the requested chordal error falls, the levels the renderer picks for a
//! 1080p view meet 1e-3 of the prism height on the demo scene and on README's Norilsk scene,
//! and the bench's rows carry the keys §12 names.

use std::sync::Arc;

use crate::common::json::sorted_keys;
use glam::DVec3;
use prismview::analysis::reference::reference_thickness;
use prismview::bench::accuracy::{thickness_error, ThicknessError};
use prismview::bench::{bench_scene, default_level, BenchPlan};
use prismview::render::lod::{self, LodPolicy};
use prismview::render::{render, RenderOptions};
use prismview::scene::{Camera, OrbitView, Scene, SceneSolid};
use prismview::solid::shapes::icosphere;
use prismview::solid::SolidKind;
use prismview::solid::{Level, MeshSolid};

fn demo() -> Scene {
    prismview::scene::load::load(&Default::default())
        .unwrap()
        .scene
}

fn error_at(scene: &Scene, camera: &Camera, truth: &[f32], level: Level) -> ThicknessError {
    let opts = RenderOptions {
        lod: LodPolicy::Fixed(level),
        ..RenderOptions::default()
    };
    let frame = render(scene, camera, &opts);
    thickness_error(
        &frame.thickness,
        truth,
        camera.width,
        camera.height,
        scene.solids.len(),
    )
}

#[test]
fn the_raster_error_falls_as_the_error_bound_falls() {
    let mut scene = demo();
    scene.solids[1].visible = false; // the pattern alone: its levels are quick to build
    let camera = OrbitView::default().camera(240, 135);
    let (truth, stats) = reference_thickness(&scene, &camera);
    assert_eq!(stats.unbalanced_pixels, 0);
    let errors: Vec<ThicknessError> = [0, 2, 4, 6]
        .iter()
        .map(|&l| error_at(&scene, &camera, &truth, Level::new(l)))
        .collect();
    for pair in errors.windows(2) {
        assert!(pair[1].mae_rel < pair[0].mae_rel, "{errors:#?}");
        assert!(pair[1].p99_rel < pair[0].p99_rel, "{errors:#?}");
    }
    // Chordal error 0.02 → 3e-4: the thickness error follows it down by well over 10×.
    assert!(errors[3].mae_rel * 10.0 < errors[0].mae_rel, "{errors:#?}");
    assert!(errors.iter().all(|e| e.counted > 500), "{errors:#?}");
}

#[test]
fn the_default_level_meets_1e_3_of_the_prism_height_on_the_demo_scene() {
    let scene = demo();
    let view = OrbitView::default();
    let level = default_level(&scene, &view.camera(1920, 1080));
    // Errors at a smaller image of the same view: the level, not the pixel count, sets them.
    let camera = view.camera(320, 180);
    let (truth, stats) = reference_thickness(&scene, &camera);
    assert_eq!(stats.unbalanced_pixels, 0);
    let e = error_at(&scene, &camera, &truth, level);
    assert!(e.counted > 1_500, "{e:?}");
    assert!(
        e.mae_rel <= 1e-3 && e.p99_rel <= 1e-3,
        "level {level}: {e:?}"
    );
}

/// Issue 22's accuracy goal on real solids: each solid of README's Norilsk scene (the fitted
/// trend and the new analyses' sample solid) at the level the renderer picks for the 1080p view
/// by itself, measured on a smaller image of the same view against the exact reference: p99
/// ≤ 1e-3 and max ≤ 1e-2 of the prism height outside silhouettes.
#[test]
fn the_automatic_levels_meet_1e_3_of_the_prism_height_on_the_norilsk_scene() {
    let Some(path) = crate::common::shared_data(crate::common::real::SCHONEVELD) else {
        return;
    };
    let scene = prismview::commands::bench::norilsk_scene(&path).unwrap();
    let view = OrbitView::default();
    let big = view.camera(1920, 1080);
    let levels: Vec<Option<Level>> = scene
        .solids
        .iter()
        .map(|s| Some(lod::automatic(&big, s.levels.view_bounds())))
        .collect();
    let camera = view.camera(480, 270);
    let (truth, stats) = reference_thickness(&scene, &camera);
    assert_eq!(stats.unbalanced_pixels, 0);
    let opts = RenderOptions {
        lod: LodPolicy::PerSolid(levels.clone()),
        ..RenderOptions::default()
    };
    let frame = render(&scene, &camera, &opts);
    let e = thickness_error(&frame.thickness, &truth, 480, 270, scene.solids.len());
    assert!(e.counted > 2_000, "{e:?}");
    assert!(
        e.p99_rel <= 1e-3 && e.max_rel <= 1e-2,
        "levels {levels:?}: {e:?}"
    );
}

#[test]
fn bench_rows_have_the_keys_of_design_12() {
    let ball = icosphere(3, DVec3::new(0.5, 0.3, 0.5), 0.2);
    let mut scene = Scene::default();
    scene.solids.push(SceneSolid::new(
        "ball",
        SolidKind::Mesh,
        Arc::new(MeshSolid::new(ball).unwrap()),
    ));
    let plan = BenchPlan {
        frame_size: (320, 180),
        terminal_size: (80, 48),
        accuracy_size: (160, 90),
        voxel_resolutions: vec![16, 32, 64],
        ..BenchPlan::default()
    };
    let mut steps = Vec::new();
    let rows = bench_scene("ball", &scene, &plan, &mut |done, total, what| {
        steps.push((done, total, what.to_string()))
    });
    // Progress counts up to its total, one step per row and a last one.
    assert_eq!(steps.len(), rows.len() + 1);
    assert!(steps
        .iter()
        .enumerate()
        .all(|(k, s)| s.0 == k && s.1 + 1 == steps.len()));
    let json = serde_json::to_value(serde_json::json!({ "rows": rows })).unwrap();
    let rows = json["rows"].as_array().unwrap();
    let mut want = [
        "scene",
        "engine",
        "level",
        "max_error",
        "triangles",
        "tessellate_ms",
        "render_ms_1080p",
        "render_ms_terminal",
        "mae_rel",
        "p99_rel",
        "max_rel",
        "silhouette_px",
        "default",
    ];
    want.sort();
    for row in rows {
        assert_eq!(sorted_keys(row), want);
    }
    let engines = |name: &str| rows.iter().filter(|r| r["engine"] == name).count();
    assert_eq!(engines("reference"), 1);
    assert_eq!(engines("voxels"), 3);
    assert!(engines("raster") >= 2);
    assert_eq!(rows.iter().filter(|r| r["default"] == true).count(), 1);
    // A mesh is its own tessellation: every raster row has its 1280 triangles, and its
    // thickness is the reference's but for the vertices' snap to 1/256 pixel (a pixel here
    // is about 0.01 prism units) and f32 depths.
    for r in rows.iter().filter(|r| r["engine"] == "raster") {
        assert_eq!(r["triangles"], 1280);
        assert!(r["max_rel"].as_f64().unwrap() < 2e-4, "{r}");
        assert_eq!(r["silhouette_px"], 0, "{r}");
    }
    // Voxels get closer to the surface as they shrink.
    let voxel_mae: Vec<f64> = rows
        .iter()
        .filter(|r| r["engine"] == "voxels")
        .map(|r| r["mae_rel"].as_f64().unwrap())
        .collect();
    assert!(voxel_mae[2] < voxel_mae[0], "{voxel_mae:?}");
}
