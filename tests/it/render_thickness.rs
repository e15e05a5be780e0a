//! Thickness against analytic chord lengths (DESIGN.md §6, §13): spheres and boxes, odd
//! viewports, the near plane (cameras inside one and two solids, on a surface, triangles
//! behind the eye) and huge coordinates.

use glam::DVec3;
use prismview::render::thickness_image;
use prismview::scene::{Camera, Projection};
use prismview::solid::shapes::{cuboid, icosphere};
use prismview::solid::{MeshSolid, Surface, TriangleMesh};

fn camera(eye: DVec3, target: DVec3, w: u32, h: u32, fov: f64) -> Camera {
    Camera {
        eye,
        target,
        up: if (target - eye).normalize().cross(DVec3::Z).length() > 1e-3 {
            DVec3::Z
        } else {
            DVec3::Y
        },
        fov_y_deg: fov,
        width: w,
        height: h,
        projection: Projection::Perspective,
        ortho_height: 2.0,
    }
}

/// How far snapping may move a length measured at `distance` from the eye: vertices move by
/// up to 1/512 pixel (8 sub-pixel bits) across the ray, which shifts a face seen at slope s by
/// s times that along it; 8 × covers slopes up to about 4 at each end of a chord.
fn snap_tolerance(cam: &Camera, distance: f64) -> f64 {
    let pixel = 2.0 * (cam.fov_y_deg.to_radians() / 2.0).tan() / cam.height as f64;
    8.0 / 512.0 * pixel * distance
}

/// The part of the ray o + t·d, t ≥ 0, inside the box [lo, hi]: its parameter interval.
fn slab(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
            continue;
        }
        let (p, q) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
        t0 = t0.max(p.min(q));
        t1 = t1.min(p.max(q));
    }
    (t0 < t1).then_some((t0, t1))
}

/// Pixels whose 4-neighbours all agree with them on whether `covered`: away from silhouettes.
fn interior(w: u32, h: u32, covered: impl Fn(u32, u32) -> bool) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let c = covered(x, y);
            if [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                .iter()
                .all(|&(a, b)| covered(a, b) == c)
            {
                v.push((x, y));
            }
        }
    }
    v
}

#[test]
fn sphere_thickness_matches_chords() {
    let mesh = icosphere(5, DVec3::ZERO, 1.0);
    let cam = camera(DVec3::new(0.7, -3.5, 1.2), DVec3::ZERO, 96, 72, 40.0);
    let (t, stats) = thickness_image(&[&mesh], &cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    assert_eq!(stats.nan_pixels, 0);
    let exact = MeshSolid::new(mesh.clone()).unwrap();
    let mut checked = 0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let (o, d) = cam.pixel_ray(x as f64, y as f64);
            let got = f64::from(t[((y * cam.width + x) * 2) as usize]);
            assert_eq!(t[((y * cam.width + x) * 2 + 1) as usize], 0.0);
            // Impact parameter of the ray on the true sphere.
            let b = (o - d * d.dot(o)).length();
            if b > 0.9 {
                continue;
            }
            if (x + y) % 3 != 0 {
                continue;
            }
            // The mesh's own exact chord, up to snapping and f32 depth…
            let c = exact.crossings(o, d);
            assert_eq!(c.len(), 2);
            let chord = c[1].0 - c[0].0;
            let snap = snap_tolerance(&cam, c[1].0);
            assert!(
                (got - chord).abs() < snap,
                "({x}, {y}): {got} vs mesh {chord}"
            );
            // …and the true sphere's, up to the faceting of 20,480 triangles (radial error
            // 1.5e-4, amplified by 1/cos towards the rim).
            let sphere = 2.0 * (1.0 - b * b).sqrt();
            let facets = 2.0 * 1.5e-4 / (1.0 - b * b).sqrt();
            assert!(
                (got - sphere).abs() < snap + facets,
                "({x}, {y}): {got} vs {sphere}"
            );
            checked += 1;
        }
    }
    assert!(checked > 500, "{checked}");
}

/// Compares the box's thickness with its slab chords away from silhouettes, to the snapping
/// tolerance times `slack`; returns how many covered pixels were checked.
fn check_box(mesh: &TriangleMesh, lo: DVec3, hi: DVec3, cam: &Camera, slack: f64) -> usize {
    let (t, stats) = thickness_image(&[mesh], cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    let chord = |x: u32, y: u32| {
        let (o, d) = cam.pixel_ray(x as f64, y as f64);
        slab(o, d, lo, hi).map_or(0.0, |(a, b)| b - a)
    };
    let mut n = 0;
    let pixels = interior(cam.width, cam.height, |x, y| chord(x, y) > 0.0);
    let pixels: Vec<_> = if cam.width * cam.height == 1 {
        vec![(0, 0)]
    } else {
        pixels
    };
    for (x, y) in pixels {
        let got = f64::from(t[((y * cam.width + x) * 2) as usize]);
        let want = chord(x, y);
        let (o, d) = cam.pixel_ray(x as f64, y as f64);
        let far = slab(o, d, lo, hi).map_or(0.0, |s| s.1);
        let tol = slack * snap_tolerance(cam, far) + 1e-6 * far;
        assert!(
            (got - want).abs() <= tol,
            "({x}, {y}): {got} vs {want}, tolerance {tol}"
        );
        n += usize::from(want > 0.0);
    }
    n
}

#[test]
fn box_thickness_matches_slabs() {
    let (lo, hi) = (DVec3::new(-0.6, -0.3, -0.4), DVec3::new(0.5, 0.35, 0.45));
    let m = cuboid(lo, hi);
    for eye in [
        DVec3::new(2.0, -3.0, 1.5),
        DVec3::new(-1.0, 0.2, 3.0),
        DVec3::new(0.1, 4.0, -0.3),
    ] {
        let cam = camera(eye, DVec3::ZERO, 80, 60, 45.0);
        let n = check_box(&m, lo, hi, &cam, 1.0);
        assert!(n > 200, "{n}");
    }
}

#[test]
fn one_by_one_and_4097_by_3_viewports() {
    let (lo, hi) = (DVec3::new(-0.5, -0.5, -0.5), DVec3::new(0.5, 0.5, 0.5));
    let m = cuboid(lo, hi);
    let cam = camera(DVec3::new(0.3, -3.0, 0.2), DVec3::ZERO, 1, 1, 30.0);
    assert_eq!(check_box(&m, lo, hi, &cam, 1.0), 1);
    // So wide that 3 rows at 0.05° see ±31°.
    let cam = camera(DVec3::new(0.3, -3.0, 0.2), DVec3::ZERO, 4097, 3, 0.05);
    let (t, stats) = thickness_image(&[&m], &cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    assert_eq!(t.len(), 4097 * 3 * 2);
    let mut covered = 0;
    for x in 0..4097 {
        let (o, d) = cam.pixel_ray(x as f64, 1.0);
        let want = slab(o, d, lo, hi).map_or(0.0, |(a, b)| b - a);
        let got = f64::from(t[((4097 + x) * 2) as usize]);
        if want > 0.0 && x > 0 && x < 4096 {
            covered += 1;
            assert!(
                (got - want).abs() < 2.0 * snap_tolerance(&cam, 4.0),
                "{x}: {got} {want}"
            );
        }
    }
    assert!(covered > 1000, "{covered}");
}

#[test]
fn camera_inside_one_and_two_solids_and_on_a_surface() {
    let (alo, ahi) = (DVec3::splat(-1.0), DVec3::splat(1.0));
    let (blo, bhi) = (DVec3::new(-0.5, -2.0, -2.0), DVec3::new(3.0, 2.0, 2.0));
    let (a, b) = (cuboid(alo, ahi), cuboid(blo, bhi));
    let near = |cam: &Camera, x: u32, y: u32| {
        // The near plane's distance along this pixel's ray.
        let (_, d) = cam.pixel_ray(x as f64, y as f64);
        let (_, _, f) = cam.basis();
        1e-5 * (cam.target - cam.eye).length() / d.dot(f)
    };
    for eye in [
        DVec3::ZERO,
        DVec3::new(-1.0, 0.1, 0.2),
        DVec3::new(-0.2, 0.3, 0.1),
    ] {
        let cam = camera(eye, eye + DVec3::X, 40, 30, 70.0);
        let (t, stats) = thickness_image(&[&a, &b], &cam);
        assert_eq!(stats.unbalanced_pixels, 0, "{eye}");
        for y in 0..30 {
            for x in 0..40 {
                let (o, d) = cam.pixel_ray(x as f64, y as f64);
                let n = near(&cam, x, y);
                let ea = slab(o, d, alo, ahi).map_or(0.0, |s| s.1);
                let eb = slab(o, d, blo, bhi).map(|s| (s.0.max(n), s.1));
                let p = &t[((y * 40 + x) * 3) as usize..][..3];
                let tol = snap_tolerance(&cam, 4.0);
                // The eye is inside (or on the surface of) A: it counts from the near plane.
                assert!(
                    (f64::from(p[0]) - (ea - n)).abs() < tol,
                    "{eye} ({x},{y}) {p:?}"
                );
                let (b0, b1) = eb.unwrap_or((0.0, 0.0));
                assert!(
                    (f64::from(p[1]) - (b1 - b0)).abs() < tol,
                    "{eye} ({x},{y}) {p:?}"
                );
                let overlap = (ea.min(b1) - b0.max(n)).max(0.0);
                assert!(
                    (f64::from(p[2]) - overlap).abs() < tol,
                    "{eye} ({x},{y}) {p:?}"
                );
            }
        }
    }
}

#[test]
fn triangles_crossing_and_behind_the_near_plane() {
    // A bar beside the eye that reaches behind it, and a box entirely behind it.
    let (lo, hi) = (DVec3::new(-2.0, 0.3, -1.0), DVec3::new(2.0, 1.0, 1.0));
    let bar = cuboid(lo, hi);
    let behind = cuboid(DVec3::new(-3.0, -0.5, -0.5), DVec3::new(-2.0, 0.5, 0.5));
    let cam = camera(DVec3::ZERO, DVec3::X, 64, 48, 100.0);
    let (t, stats) = thickness_image(&[&bar, &behind], &cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    let chord = |x: u32, y: u32| {
        let (o, d) = cam.pixel_ray(x as f64, y as f64);
        slab(o, d, lo, hi).map_or(0.0, |(a, b)| b - a)
    };
    let pixels = interior(64, 48, |x, y| chord(x, y) > 0.0);
    let mut seen = 0;
    for (x, y) in pixels {
        let p = &t[((y * 64 + x) * 3) as usize..][..3];
        let tol = snap_tolerance(&cam, 3.0);
        assert!(
            (f64::from(p[0]) - chord(x, y)).abs() < tol,
            "({x},{y}) {p:?} {}",
            chord(x, y)
        );
        assert_eq!(p[1], 0.0, "behind the eye");
        seen += usize::from(p[0] > 0.0);
    }
    assert!(seen > 200);
}

#[test]
fn huge_coordinates() {
    // Far from the origin, near the camera.
    let o = DVec3::new(1e8, -3e7, 5e7);
    let (lo, hi) = (o - DVec3::splat(0.5), o + DVec3::splat(0.5));
    let cam = camera(o + DVec3::new(1.0, -3.0, 0.8), o, 48, 40, 40.0);
    assert!(check_box(&cuboid(lo, hi), lo, hi, &cam, 1.0) > 200);
    // Huge, seen from far away.
    let (lo, hi) = (DVec3::splat(-1e7), DVec3::new(1e7, 2e7, 1e7));
    let cam = camera(DVec3::new(3e7, -5e7, 2e7), DVec3::ZERO, 48, 40, 40.0);
    assert!(check_box(&cuboid(lo, hi), lo, hi, &cam, 1.0) > 200);
    // A slab 10¹² wide in front of the eye: every pixel sees it, through the guard band.
    let (lo, hi) = (DVec3::new(-1e12, 2.0, -1e12), DVec3::new(1e12, 3.0, 1e12));
    let cam = camera(DVec3::ZERO, DVec3::Y, 32, 24, 90.0);
    let (t, stats) = thickness_image(&[&cuboid(lo, hi)], &cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    for y in 0..24 {
        for x in 0..32 {
            let (o, d) = cam.pixel_ray(x as f64, y as f64);
            let want = slab(o, d, lo, hi).map_or(0.0, |(a, b)| b - a);
            let got = f64::from(t[((y * 32 + x) * 2) as usize]);
            assert!((got - want).abs() < 1e-5 * want, "({x},{y}) {got} {want}");
        }
    }
}

#[test]
fn orthographic_views_count_from_the_eye_plane() {
    let (lo, hi) = (DVec3::new(-0.5, -0.5, -0.2), DVec3::new(0.5, 0.5, 0.7));
    let m = cuboid(lo, hi);
    let cam = Camera {
        projection: Projection::Orthographic,
        ortho_height: 2.0,
        ..camera(
            DVec3::new(0.0, 0.0, 0.4),
            DVec3::new(0.0, 0.0, -1.0),
            20,
            20,
            30.0,
        )
    };
    // The eye plane z = 0.4 cuts the box: rays start inside and run 0.6 down to z = −0.2.
    let (t, stats) = thickness_image(&[&m], &cam);
    assert_eq!(stats.unbalanced_pixels, 0);
    for y in 6..14 {
        for x in 6..14 {
            let v = t[((y * 20 + x) * 2) as usize];
            assert!((f64::from(v) - 0.6).abs() < 1e-6, "({x},{y}) {v}");
        }
    }
}

#[test]
fn a_recycled_image_is_overwritten_everywhere() {
    // Small images, and images large enough that their empty runs are streamed past the
    // cache (render::raster::stream).
    for scale in [1, 10] {
        recycled_image_is_overwritten(scale);
    }
}

/// Two overlapping spheres fill every channel of most pixels; the image they leave behind is
/// handed out again for a smaller view of one small sphere (one channel fewer), `scale` times
/// the base sizes each way.
fn recycled_image_is_overwritten(scale: u32) {
    let (a, b) = (
        icosphere(3, DVec3::ZERO, 1.0),
        icosphere(3, DVec3::new(0.5, 0.0, 0.0), 1.0),
    );
    let view = |eye, w, h, fov| camera(eye, DVec3::ZERO, w * scale, h * scale, fov);
    let wide = view(DVec3::new(0.2, -2.6, 0.1), 120, 90, 70.0);
    let small = icosphere(3, DVec3::ZERO, 0.2);
    let narrow = view(DVec3::new(0.0, -3.0, 0.0), 100, 80, 30.0);
    let pixels = (100 * 80 * scale * scale) as usize;
    let fresh = thickness_image(&[&small], &narrow).0.to_vec();
    for _ in 0..3 {
        let (full, stats) = thickness_image(&[&a, &b], &wide);
        let filled = full.iter().filter(|&&t| t > 0.0).count();
        assert!(
            filled > 5000 * (scale * scale) as usize,
            "{filled} {stats:?}"
        );
        drop(full);
        let (again, _) = thickness_image(&[&small], &narrow);
        assert_eq!(
            again.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
            fresh.iter().map(|t| t.to_bits()).collect::<Vec<_>>()
        );
        // Outside the small sphere's silhouette every channel is exactly zero.
        let zeros = again.iter().filter(|&&t| t == 0.0).count();
        assert!(
            zeros > 2 * pixels - 2000 * (scale * scale) as usize,
            "{zeros}"
        );
    }
}
