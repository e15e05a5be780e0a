//! Criterion benches of the thickness renderer (DESIGN.md §14).
//!
//! - the two-sphere scene of ../shared/peers (two icospheres of 81,920 triangles, radius 1 and
//!   0.8, centres 0.9 apart, eye 5 units away, 35° fov) at 1920×1080: the thickness image
//!   alone (`thickness_image`), and a finished translucent frame (`render`, physical mode); and
//!   the two stages of the thickness image on their own: scan conversion into sorted per-pixel
//!   fragment lists (`scan`), and the per-pixel resolve of those lists into thickness
//!   (`sweep_image` with the thickness sink);
//! - a terminal-sized frame (200×120 pixels: a 200×60 half-block view) of two solids in the
//!   prism, with the prism's edges; and the same with the second solid across the prism's top
//!   face, clipped to the prism per ray and not (`--no-clip`).
//!
//! `prismview bench --peers` runs the same scene side by side with Open3D and VTK.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use prismview::bench::peers::{self, TwoSpheres};
use prismview::render::raster::{scan, MeshRef};
use prismview::render::resolve::sweep::sweep_image;
use prismview::render::resolve::thickness::ThicknessSink;
use prismview::render::{render, thickness_image, RenderOptions};
use prismview::scene::{OrbitView, Scene, SceneSolid};
use prismview::solid::shapes::{ellipsoid, icosphere};
use prismview::solid::SolidKind;
use prismview::solid::{MeshSolid, TriangleMesh};

fn scene_of(meshes: Vec<TriangleMesh>) -> Scene {
    Scene {
        solids: meshes
            .into_iter()
            .enumerate()
            .map(|(k, m)| {
                let kind = if k == 0 {
                    SolidKind::Pattern
                } else {
                    SolidKind::Samples
                };
                let solid = MeshSolid::new(m).expect("closed mesh");
                SceneSolid::new(format!("solid {k}"), kind, Arc::new(solid))
            })
            .collect(),
        samples: vec![],
        ..Scene::default()
    }
}

fn peers(c: &mut Criterion) {
    let spheres = TwoSpheres::new(1920, 1080);
    let (meshes, camera) = (&spheres.meshes, spheres.camera.clone());
    let mut g = c.benchmark_group("two_spheres_1920x1080");
    g.sample_size(10);
    let refs: Vec<&TriangleMesh> = meshes.iter().collect();
    g.bench_function("thickness_image", |b| {
        b.iter(|| thickness_image(&refs, &camera))
    });
    let refs_by_solid = MeshRef::numbered(&refs);
    g.bench_function("scan_conversion", |b| {
        b.iter(|| scan(&refs_by_solid, &camera))
    });
    let scanned = scan(&refs_by_solid, &camera);
    let channels = meshes.len() + 1;
    let mut image = vec![0f32; channels * (camera.width * camera.height) as usize];
    let values = image.len();
    g.bench_function("per_pixel_resolve", |b| {
        // The sink writes every value: the image is not cleared between runs.
        b.iter(|| {
            sweep_image(
                &scanned.lists,
                &scanned.clip,
                None,
                meshes.len(),
                &mut image,
                channels,
                |_, _| ThicknessSink::for_image(meshes.len(), values),
            )
            .counts
        })
    });
    let scene = spheres.scene().expect("closed icospheres");
    let opts = peers::frame_options();
    render(&scene, &camera, &opts); // tessellation levels are cached from here on
    g.bench_function("frame_physical", |b| {
        b.iter(|| render(&scene, &camera, &opts))
    });
    g.finish();
}

fn terminal(c: &mut Criterion) {
    let pattern = ellipsoid(
        4,
        DVec3::new(0.55, 0.25, 0.45),
        [
            DVec3::new(0.15, 0.02, 0.0),
            DVec3::new(0.0, 0.12, 0.03),
            DVec3::new(0.0, 0.0, 0.3),
        ],
    );
    let samples = icosphere(3, DVec3::new(0.62, 0.3, 0.62), 0.14);
    let scene = scene_of(vec![pattern.clone(), samples]);
    let camera = OrbitView::default().camera(200, 120);
    let opts = RenderOptions::default();
    render(&scene, &camera, &opts);
    c.bench_function("terminal_200x120_frame", |b| {
        b.iter(|| render(&scene, &camera, &opts))
    });
    let across = icosphere(3, DVec3::new(0.62, 0.3, 0.92), 0.14);
    let mut scene = scene_of(vec![pattern, across]);
    render(&scene, &camera, &opts);
    c.bench_function("terminal_200x120_frame_across_a_face_clipped", |b| {
        b.iter(|| render(&scene, &camera, &opts))
    });
    scene.clip = None;
    c.bench_function("terminal_200x120_frame_across_a_face_no_clip", |b| {
        b.iter(|| render(&scene, &camera, &opts))
    });
}

criterion_group!(benches, peers, terminal);
criterion_main!(benches);
