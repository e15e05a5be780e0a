//! The prism clips every pixel's ray in the scan converter's frame (DESIGN.md §4): the
//! thickness of boxes across the prism's faces against the analytic chords of box ∩ prism,
//! a camera inside the prism, a box wholly outside it, and `scene.clip = None` (`--no-clip`)
//! giving the raw chords back; no pixel is unbalanced.

use std::sync::Arc;

use crate::common::analytic::{in_prism, near_of, Cuboid};
use glam::DVec3;
use prismview::render::{render, RenderOptions};
use prismview::scene::{Camera, OrbitView, Projection, Scene, SceneSolid};
use prismview::solid::SolidKind;

/// How far the raster's vertex snapping (1/512 pixel across the ray) may move a chord's end
/// seen at `distance`, for faces at slopes up to about 4 (as in `render_thickness`); the
/// prism's own cut is exact (f64, per ray) and adds nothing.
fn snap_tolerance(camera: &Camera, distance: f64) -> f64 {
    let pixel = match camera.projection {
        Projection::Perspective => {
            2.0 * (camera.fov_y_deg.to_radians() / 2.0).tan() / f64::from(camera.height) * distance
        }
        Projection::Orthographic => camera.ortho_height / f64::from(camera.height),
    };
    8.0 / 512.0 * pixel
}

/// The ray's stretch inside the box from `near` on (slabs).
fn box_interval(b: &Cuboid, o: DVec3, d: DVec3, near: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (near, f64::INFINITY);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < b.min[a] || o[a] > b.max[a] {
                return None;
            }
        } else {
            let (p, q) = ((b.min[a] - o[a]) / d[a], (b.max[a] - o[a]) / d[a]);
            t0 = t0.max(p.min(q));
            t1 = t1.min(p.max(q));
        }
    }
    (t1 > t0).then_some((t0, t1))
}

fn scene_of(boxes: &[Cuboid], clipped: bool) -> Scene {
    let mut scene = Scene {
        solids: boxes
            .iter()
            .enumerate()
            .map(|(k, b)| SceneSolid::new(format!("box {k}"), SolidKind::Mesh, Arc::new(*b)))
            .collect(),
        ..Scene::default()
    };
    if !clipped {
        scene.clip = None;
    }
    scene
}

/// Renders `boxes` and checks every pixel's thickness channels against the analytic chords
/// (clipped to the prism or not); returns the summed length of the first solid's channel.
fn check(boxes: &[Cuboid], camera: &Camera, clipped: bool) -> f64 {
    let scene = scene_of(boxes, clipped);
    let opts = RenderOptions {
        thickness_channels: true,
        ..RenderOptions::default()
    };
    let frame = render(&scene, camera, &opts);
    assert_eq!(frame.stats.unbalanced_pixels, 0, "clipped {clipped}");
    let n = boxes.len() + 1;
    let mut total = 0.0;
    for y in 0..camera.height {
        for x in 0..camera.width {
            let (o, d) = camera.pixel_ray(f64::from(x), f64::from(y));
            let near = near_of(camera, d);
            let chords: Vec<Option<(f64, f64)>> = boxes
                .iter()
                .map(|b| {
                    let whole = box_interval(b, o, d, near);
                    if clipped {
                        in_prism(whole, o, d)
                    } else {
                        whole
                    }
                })
                .collect();
            let p = (y * camera.width + x) as usize * n;
            for (k, c) in chords.iter().enumerate() {
                let want = c.map_or(0.0, |(a, b)| b - a);
                let got = f64::from(frame.thickness[p + k]);
                let tol = 2.0 * snap_tolerance(camera, c.map_or(0.0, |(_, b)| b)) + 1e-6;
                assert!(
                    (got - want).abs() <= tol,
                    "pixel ({x}, {y}) solid {k}, clipped {clipped}: {got} against {want}"
                );
            }
            total += f64::from(frame.thickness[p]);
        }
    }
    total
}

/// A box across the Fe³⁺ = 0 face and the z = 1 face, and one across the Cr = 0 face.
fn across_faces() -> [Cuboid; 2] {
    [
        Cuboid {
            min: DVec3::new(0.35, -0.15, 0.55),
            max: DVec3::new(0.7, 0.25, 1.3),
        },
        Cuboid {
            min: DVec3::new(-0.1, 0.1, 0.2),
            max: DVec3::new(0.3, 0.4, 0.5),
        },
    ]
}

#[test]
fn solids_across_the_faces_count_only_inside_the_prism() {
    for (yaw, pitch, orthographic) in [(30.0, 20.0, false), (-110.0, -35.0, true)] {
        let camera = OrbitView {
            yaw_deg: yaw,
            pitch_deg: pitch,
            orthographic,
            ..OrbitView::default()
        }
        .camera(120, 90);
        let clipped = check(&across_faces(), &camera, true);
        let whole = check(&across_faces(), &camera, false);
        // The prism cuts away a good share of the first box.
        assert!(
            clipped > 0.0 && clipped < 0.8 * whole,
            "{clipped} of {whole}"
        );
    }
}

#[test]
fn a_camera_inside_the_prism_sees_from_its_near_plane() {
    let camera = Camera {
        eye: DVec3::new(0.5, 0.3, 0.4),
        target: DVec3::new(0.55, 0.05, 0.9),
        up: DVec3::Z,
        fov_y_deg: 70.0,
        width: 96,
        height: 72,
        projection: Projection::Perspective,
        ortho_height: 1.0,
    };
    assert!(prismview::composition::prism::PRISM.contains(camera.eye, 0.0));
    let total = check(&across_faces(), &camera, true);
    assert!(total > 0.0);
    check(&across_faces(), &camera, false);
}

#[test]
fn a_solid_wholly_outside_the_prism_gives_no_thickness() {
    let outside = Cuboid {
        min: DVec3::new(0.8, 0.6, 0.3),
        max: DVec3::new(1.2, 0.9, 0.7),
    };
    let camera = OrbitView::default().camera(80, 60);
    assert_eq!(check(&[outside], &camera, true), 0.0);
    // Unclipped it is seen.
    assert!(check(&[outside], &camera, false) > 0.0);
}
