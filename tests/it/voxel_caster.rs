//! The voxel ray caster against the exact thickness of a sphere and against the scan
//! converter, at N = 64, 128, 256 voxels a side: its error falls as the grid is refined.

use std::sync::Arc;

use crate::common::analytic::Sphere;
use glam::DVec3;
use prismview::analysis::voxel::caster::render_voxels;
use prismview::analysis::voxel::voxelize_scene;
use prismview::render::{lod::LodPolicy, render, RenderOptions};
use prismview::scene::{Camera, OrbitView, Scene, SceneSolid};
use prismview::solid::SolidKind;
use prismview::solid::Surface;

const SPHERE: Sphere = Sphere {
    centre: DVec3::new(0.5, 0.29, 0.5),
    radius: 0.25,
};

/// Thickness errors (prism units; the prism is 1 high) over the sphere's footprint outside a
/// one-pixel band around the true silhouette: mean, 99th percentile, max; and the silhouette
/// mismatch in pixels (covered in one image and not the other).
struct Errors {
    mean: f64,
    p99: f64,
    max: f64,
    mismatch: usize,
}

fn compare(camera: &Camera, truth: &[f64], got: &[f32], channels: usize) -> Errors {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let hit = |x: usize, y: usize| truth[y * w + x] > 0.0;
    let mut errs = Vec::new();
    let mut mismatch = 0;
    for y in 0..h {
        for x in 0..w {
            let g = got[(y * w + x) * channels] as f64;
            if (g > 0.0) != hit(x, y) {
                mismatch += 1;
            }
            let band = (y.saturating_sub(1)..(y + 2).min(h))
                .any(|v| (x.saturating_sub(1)..(x + 2).min(w)).any(|u| hit(u, v) != hit(x, y)));
            if hit(x, y) && !band {
                errs.push((g - truth[y * w + x]).abs());
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    Errors {
        mean: errs.iter().sum::<f64>() / errs.len() as f64,
        p99: errs[(errs.len() as f64 * 0.99) as usize],
        max: *errs.last().unwrap(),
        mismatch,
    }
}

#[test]
fn voxel_thickness_converges_to_the_sphere_and_the_raster_engine() {
    let scene = Scene {
        solids: vec![SceneSolid::new(
            "sphere",
            SolidKind::Pattern,
            Arc::new(SPHERE),
        )],
        samples: vec![],
        ..Scene::default()
    };
    let camera = OrbitView::default().camera(160, 120);
    let (w, h) = (camera.width as usize, camera.height as usize);
    let truth: Vec<f64> = (0..w * h)
        .map(|p| {
            let (o, d) = camera.pixel_ray((p % w) as f64, (p / w) as f64);
            match SPHERE.crossings(o, d)[..] {
                [(a, true), (b, false)] => b - a,
                _ => 0.0,
            }
        })
        .collect();
    let opts = RenderOptions {
        lod: LodPolicy::max_error(1e-4),
        ..RenderOptions::default()
    };
    let mesh = scene.solids[0].levels.for_error(1e-4);
    let raster = render(&scene, &camera, &opts);
    let r = compare(&camera, &truth, &raster.thickness, 2);
    println!(
        "raster (mesh at {:.1e}): mean {:.2e} p99 {:.2e} max {:.2e} silhouette {} px",
        mesh.chordal_error, r.mean, r.p99, r.max, r.mismatch
    );
    let mut last = f64::INFINITY;
    for n in [64, 128, 256] {
        let v = voxelize_scene(&scene, n).unwrap();
        let frame = render_voxels(&v.voxels, &scene, &camera, &opts);
        let image = &frame.thickness;
        let e = compare(&camera, &truth, image, 2);
        // Against the raster engine on the same pixels: thickness, and colour (same optics).
        let vs_raster: f64 = (0..w * h)
            .map(|p| (image[2 * p] - raster.thickness[2 * p]).abs() as f64)
            .sum::<f64>()
            / (w * h) as f64;
        let colour: f64 = frame
            .rgba
            .iter()
            .zip(&raster.rgba)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / frame.rgba.len() as f64;
        println!(
            "voxels N = {n:3}: mean {:.2e} p99 {:.2e} max {:.2e} silhouette {} px; mean |voxels − raster| {vs_raster:.2e}, colour {colour:.2} levels; frame {:.1} ms",
            e.mean, e.p99, e.max, e.mismatch, frame.stats.total_s * 1e3
        );
        if n == 256 {
            assert!(
                colour < 1.0,
                "mean sRGB difference {colour} from the raster frame"
            );
        }
        assert!(
            e.mean < last,
            "the mean error falls with N: {} at {n}",
            e.mean
        );
        // A chord through voxels of size h is off by about a voxel at each end, at worst.
        let voxel = v.voxels.grid.spacing.max_element();
        assert!(
            e.max < 4.0 * voxel,
            "max error {} at N = {n}, voxel {voxel}",
            e.max
        );
        last = e.mean;
    }
    assert!(last < 1e-3, "mean error {last} at N = 256");
    // The harness itself: the raster engine is within a few chordal errors of the sphere.
    assert!(
        r.mean < 3.0 * mesh.chordal_error,
        "the raster engine's mean error {}",
        r.mean
    );
}
