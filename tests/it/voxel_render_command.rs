//! `render --engine voxels`: the voxel ray caster behind the render command writes the same
//! files as the raster engine, with thickness channels close to the raster engine's.

use std::sync::Arc;

use crate::common::analytic::Sphere;
use glam::DVec3;
use prismview::commands::render::{run, Engine, RenderArgs};
use prismview::render::{lod::LodPolicy, RenderOptions};
use prismview::scene::{OrbitView, Scene, SceneSolid};
use prismview::solid::SolidKind;

/// The float32 payload of an NPY file (after its header).
fn npy_values(bytes: &[u8]) -> Vec<f32> {
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    bytes[10 + header_len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

#[test]
fn the_voxel_engine_renders_like_the_raster_engine() {
    let scene = Scene {
        solids: vec![SceneSolid::new(
            "sphere",
            SolidKind::Pattern,
            Arc::new(Sphere {
                centre: DVec3::new(0.5, 0.3, 0.5),
                radius: 0.25,
            }),
        )],
        samples: vec![],
        ..Scene::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let images: Vec<Vec<f32>> = [Engine::Raster, Engine::Voxels]
        .into_iter()
        .map(|engine| {
            let (png, npy) = (
                dir.path().join(format!("{engine:?}.png")),
                dir.path().join(format!("{engine:?}.npy")),
            );
            let args = RenderArgs {
                out: png.clone(),
                camera: OrbitView::default().camera(160, 120),
                // A fine mesh, so the raster engine is the closer of the two to the sphere.
                options: RenderOptions {
                    lod: LodPolicy::max_error(1e-4),
                    ..RenderOptions::default()
                },
                thickness_out: Some(npy.clone()),
                stats: None,
                engine,
            };
            run(&args, &scene).unwrap();
            assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
            npy_values(&std::fs::read(&npy).unwrap())
        })
        .collect();
    assert_eq!(images[0].len(), 160 * 120 * 2);
    assert_eq!(images[1].len(), images[0].len());
    let covered = images[0].iter().step_by(2).filter(|&&t| t > 0.0).count();
    assert!(covered > 800, "{covered} pixels see the sphere");
    let mean: f64 = images[0]
        .iter()
        .zip(&images[1])
        .map(|(a, b)| (a - b).abs() as f64)
        .sum::<f64>()
        / covered as f64;
    println!("mean |voxels − raster| over {covered} pixels: {mean:.2e}");
    assert!(
        mean < 3e-3,
        "mean |voxels − raster| over the footprint {mean}"
    );
}
