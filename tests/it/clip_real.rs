//! README's Norilsk example (the new analyses of Schoneveld et al. 2020, whose sample solid
//! reaches past the prism's faces): after clipping nothing lies outside the prism — no voxel,
//! no thickness on a ray that misses it — and the frame's thickness and the voxel columns
//! integrate to the clipped mesh's volume, not the whole one's.

use crate::common::real::{real_data_dir, real_sample_sets};
use glam::DVec3;
use prismview::analysis::voxel::voxelize_scene;
use prismview::composition::prism::PRISM;
use prismview::render::{lod::LodPolicy, render, RenderOptions};
use prismview::scene::{load, Camera, Projection, SceneSource};
use prismview::solid::clip::clip_to_prism;

/// Chordal error of the meshes the frame is drawn from and compared with.
const MAX_ERROR: f64 = 1e-3;

#[test]
fn nothing_of_the_norilsk_sample_solid_lies_outside_the_prism() {
    let Some(dir) = real_data_dir() else { return };
    let sets = real_sample_sets(&dir);
    let (_, text) = sets.iter().find(|(n, _)| n == "new").expect("the new set");
    let tmp = tempfile::tempdir().expect("tempdir");
    let path = tmp.path().join("new.csv");
    std::fs::write(&path, text).expect("written");
    let loaded = load(&SceneSource {
        samples: vec![path],
        ..SceneSource::default()
    })
    .expect("loads");
    let scene = &loaded.scene;
    let mesh = &scene.solids[0].levels.for_error(MAX_ERROR).mesh;
    let (whole, clipped) = (mesh.volume(), clip_to_prism(mesh).volume());
    // The set's solid does reach outside: the check below can fail.
    assert!(clipped < 0.98 * whole, "{clipped} of {whole}");

    // The thickness seen straight down, over a square holding the prism's base.
    let n = 600;
    let camera = Camera {
        eye: DVec3::new(0.5, 0.45, 3.0),
        target: DVec3::new(0.5, 0.45, 0.0),
        up: DVec3::Y,
        fov_y_deg: 35.0,
        width: n,
        height: n,
        projection: Projection::Orthographic,
        ortho_height: 1.05,
    };
    let opts = RenderOptions {
        thickness_channels: true,
        lod: LodPolicy::max_error(MAX_ERROR),
        ..RenderOptions::default()
    };
    let frame = render(scene, &camera, &opts);
    assert_eq!(frame.stats.unbalanced_pixels, 0);
    let pixel = camera.ortho_height / f64::from(n);
    let mut integral = 0.0;
    for y in 0..n {
        for x in 0..n {
            let t = f64::from(frame.thickness[((y * n + x) * 2) as usize]);
            integral += t * pixel * pixel;
            let (o, _) = camera.pixel_ray(f64::from(x), f64::from(y));
            let foot = DVec3::new(o.x, o.y, 0.5);
            if !PRISM.contains(foot, 0.0) {
                assert_eq!(t, 0.0, "pixel ({x}, {y}) misses the prism");
            }
            assert!(t <= 1.0 + 1e-6, "({x}, {y}): {t}");
        }
    }
    assert!(
        (integral - clipped).abs() < 0.01 * clipped,
        "thickness integral {integral}, clipped mesh {clipped}, whole {whole}"
    );

    // Voxels: none outside the prism; the columns integrate to the clipped volume.
    let v = voxelize_scene(scene, 160).expect("one solid");
    let grid = v.columns.grid;
    let mut set = 0;
    for k in 0..grid.dims[2] {
        for j in 0..grid.dims[1] {
            for i in 0..grid.dims[0] {
                if v.voxels.mask(i, j, k) != 0 {
                    set += 1;
                    let c = grid.centre(i, j, k);
                    assert!(PRISM.contains(c, 1e-9), "voxel ({i}, {j}, {k}) at {c}");
                }
            }
        }
    }
    assert!(set > 1000, "{set} voxels");
    let columns = v.columns.union_volume(&[0]);
    assert!(
        (columns - v.mesh_volumes[0]).abs() < 0.01 * v.mesh_volumes[0],
        "columns {columns}, clipped mesh {}",
        v.mesh_volumes[0]
    );
    assert!(v.mesh_volumes[0] < 0.98 * whole);
}
