//! Whole frames: determinism (thread count, triangle order), the modes, the overlay, and the
//! `render` command's files.

use std::sync::Arc;

use crate::common::json::sorted_keys;
use crate::common::png_size;
use glam::DVec3;
use prismview::commands::render::{run, Engine, RenderArgs};
use prismview::commands::ReportTarget;
use prismview::commands::UsageError;
use prismview::render::Mode;
use prismview::render::{render, thickness_image, Frame, RenderOptions};
use prismview::scene::{Camera, OrbitView, SampleMark, Scene, SceneSolid};
use prismview::solid::shapes::{cuboid, ellipsoid, icosphere};
use prismview::solid::SolidKind;
use prismview::solid::{MeshSolid, TriangleMesh};

fn pattern_mesh() -> TriangleMesh {
    ellipsoid(
        4,
        DVec3::new(0.55, 0.25, 0.45),
        [
            DVec3::new(0.15, 0.02, 0.0),
            DVec3::new(0.0, 0.12, 0.03),
            DVec3::new(0.0, 0.0, 0.3),
        ],
    )
}

/// A sample solid of two pieces, as real ones are: a trend and a small lens apart from it
/// (each piece takes its own medium).
fn samples_mesh() -> TriangleMesh {
    let mut m = icosphere(3, DVec3::new(0.62, 0.3, 0.62), 0.14);
    m.append(&icosphere(2, DVec3::new(0.3, 0.12, 0.3), 0.03));
    m
}

fn scene_of(pattern: TriangleMesh, samples: TriangleMesh) -> Scene {
    let solid = |name: &str, kind, m: TriangleMesh| {
        SceneSolid::new(
            name,
            kind,
            Arc::new(MeshSolid::new(m).expect("closed mesh")),
        )
    };
    Scene {
        solids: vec![
            solid("pattern", SolidKind::Pattern, pattern),
            solid("samples", SolidKind::Samples, samples),
        ],
        samples: (0..12)
            .map(|k| SampleMark {
                position: DVec3::new(0.5 + 0.02 * k as f64, 0.3, 0.5 + 0.015 * k as f64),
                label: format!("s{k}"),
                solid: Some(1),
                inside_pattern: Some(k % 3 != 0),
            })
            .collect(),
        ..Scene::default()
    }
}

/// The small fixed scene these tests and the golden images draw.
pub(crate) fn demo() -> Scene {
    scene_of(pattern_mesh(), samples_mesh())
}

fn bits(f: &Frame) -> (Vec<u8>, Vec<u32>) {
    (
        f.rgba.to_vec(),
        f.thickness.iter().map(|v| v.to_bits()).collect(),
    )
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("thread pool")
        .install(f)
}

/// A mode of each kind of compositing (media, highlight medium, false colour), with the
/// specular highlights on.
fn specular_modes() -> impl Iterator<Item = RenderOptions> {
    [Mode::Physical, Mode::Intersection, Mode::Thickness]
        .into_iter()
        .map(|mode| RenderOptions {
            mode,
            specular: true,
            ..Default::default()
        })
}

/// Options under which most pixels' light comes straight from their media (no highlights, no
/// thickness channels), composited after their band's sweep.
fn direct_modes() -> impl Iterator<Item = RenderOptions> {
    [Mode::Physical, Mode::Intersection]
        .into_iter()
        .map(|mode| RenderOptions {
            mode,
            thickness_channels: false,
            ..Default::default()
        })
}

#[test]
fn identical_bytes_for_one_two_and_four_threads() {
    let scene = demo();
    let cam = OrbitView::default().camera(320, 200);
    for opts in specular_modes().chain(direct_modes()) {
        let one = with_threads(1, || bits(&render(&scene, &cam, &opts)));
        for n in [2, 4] {
            assert!(
                with_threads(n, || bits(&render(&scene, &cam, &opts))) == one,
                "{n} threads"
            );
        }
    }
}

/// A Fisher–Yates shuffle of the triangle order (vertex order within each kept).
fn shuffled(m: &TriangleMesh, seed: u64) -> TriangleMesh {
    let mut m = m.clone();
    let mut s = seed;
    for i in (1..m.triangles.len()).rev() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let j = (s >> 33) as usize % (i + 1);
        m.triangles.swap(i, j);
    }
    m
}

#[test]
fn identical_bytes_for_shuffled_triangle_order() {
    let (p, q) = (pattern_mesh(), samples_mesh());
    let cam = OrbitView::default().camera(240, 180);
    let (a, sa) = thickness_image(&[&p, &q], &cam);
    let (b, sb) = thickness_image(&[&shuffled(&p, 1), &shuffled(&q, 2)], &cam);
    assert_eq!(sa.fragments, sb.fragments);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let opts = RenderOptions {
        specular: true,
        ..Default::default()
    };
    let f1 = render(&demo(), &cam, &opts);
    let f2 = render(&scene_of(shuffled(&p, 3), shuffled(&q, 4)), &cam, &opts);
    assert!(bits(&f1) == bits(&f2));
}

#[test]
fn the_picture_does_not_depend_on_carrying_the_thickness_channels() {
    let scene = demo();
    let cam = OrbitView::default().camera(320, 200);
    for with in specular_modes() {
        let mode = with.mode;
        let without = RenderOptions {
            thickness_channels: false,
            ..with.clone()
        };
        let (a, b) = (render(&scene, &cam, &with), render(&scene, &cam, &without));
        assert!(a.rgba == b.rgba, "{mode:?}");
        assert!(b.thickness.is_empty() && a.thickness.len() == 3 * 320 * 200);
        assert_eq!(a.color_top, b.color_top);
        // The thickness mode's scale tops at the nice ceiling of the largest union
        // (Σ solids − overlap, exact where at most two solids overlap).
        let union = a
            .thickness
            .chunks(3)
            .map(|t| t[0] + t[1] - t[2])
            .fold(0f32, f32::max);
        assert!(union > 0.1);
        let top = a.color_top.unwrap_or(f64::NAN);
        if mode == Mode::Thickness {
            assert!(
                top >= f64::from(union) && top < 2.5 * f64::from(union),
                "{top} {union}"
            );
        } else {
            assert!(a.color_top.is_none());
        }
    }
}

#[test]
fn a_recycled_frame_is_overwritten_everywhere() {
    // A frame's buffers serve the next frame without being cleared: each of these frames,
    // made after the others have left their bytes behind, must equal its first making.
    let cam = OrbitView::default().camera(240, 160);
    // Different silhouettes, so one leaves values where the other has none.
    let big = cuboid(DVec3::splat(0.2), DVec3::splat(0.8));
    let scenes = [demo(), scene_of(big, pattern_mesh())];
    let options: Vec<RenderOptions> = specular_modes().chain(direct_modes()).collect();
    let first: Vec<Vec<_>> = scenes
        .iter()
        .map(|s| options.iter().map(|o| bits(&render(s, &cam, o))).collect())
        .collect();
    for (s, scene) in scenes.iter().enumerate().rev() {
        for (o, opts) in options.iter().enumerate().rev() {
            // Held while the next is made, so the two pooled buffers take turns.
            let held = render(&scenes[1 - s], &cam, &options[o]);
            assert_eq!(
                bits(&render(scene, &cam, opts)),
                first[s][o],
                "{:?}",
                opts.mode
            );
            drop(held);
        }
    }
}

#[test]
fn the_picture_does_not_depend_on_the_thickness_channels() {
    // Without channels to fill, the compositor takes the light of most pixels straight from
    // their media, after the band's sweep; with them, each pixel goes through its stretches.
    // Both must give the same bytes.
    let cam = OrbitView::default().camera(240, 160);
    let big = cuboid(DVec3::splat(0.2), DVec3::splat(0.8));
    for scene in [demo(), scene_of(big, pattern_mesh())] {
        for mode in Mode::ALL {
            let [with, without] = [true, false].map(|thickness_channels| {
                let opts = RenderOptions {
                    mode,
                    thickness_channels,
                    ..Default::default()
                };
                render(&scene, &cam, &opts)
            });
            assert!(without.thickness.is_empty());
            assert!(with.rgba[..] == without.rgba[..], "{mode:?}");
        }
    }
}

#[test]
fn frames_hold_the_documented_layout() {
    let scene = demo();
    let cam = OrbitView::default().camera(200, 150);
    let f = render(&scene, &cam, &RenderOptions::default());
    assert_eq!((f.width, f.height, f.solids), (200, 150, 2));
    assert_eq!(f.rgba.len(), 4 * 200 * 150);
    assert_eq!(f.thickness.len(), 3 * 200 * 150);
    assert!(f.rgba.chunks(4).all(|p| p[3] == 255));
    assert_eq!(f.stats.unbalanced_pixels, 0);
    assert_eq!(f.stats.nan_pixels, 0);
    assert!(f.stats.fragments > 0 && f.stats.triangles > 0);
    // Overlap where both solids are, and only there.
    let mut overlap = 0;
    for y in 0..150 {
        for x in 0..200 {
            let (a, b, o) = (
                f.thickness_at(x, y, 0),
                f.thickness_at(x, y, 1),
                f.thickness_at(x, y, 2),
            );
            assert!(o <= a.min(b) + 1e-6);
            overlap += usize::from(o > 0.0);
        }
    }
    assert!(overlap > 20, "{overlap}");
}

/// The modes of docs/modes.md: pattern-first keeps the pattern as in the physical mode and
/// dims the samples (and leaves them out where the two overlap), samples-first the other way
/// round; where pattern and samples overlap all three differ.
#[test]
fn modes_differ_where_they_should() {
    let scene = demo();
    let cam = OrbitView::default().camera(200, 150);
    let no_overlay = RenderOptions {
        prism: false,
        icons: false,
        legend: false,
        ..Default::default()
    };
    let frame = |mode| {
        render(
            &scene,
            &cam,
            &RenderOptions {
                mode,
                ..no_overlay.clone()
            },
        )
    };
    let physical = frame(Mode::Physical);
    let pattern_first = frame(Mode::PatternFirst);
    let samples_first = frame(Mode::SamplesFirst);
    let (mut differ_inside, mut overlap_pixels) = (0, 0);
    let (mut pattern_alone, mut samples_alone) = (0, 0);
    for y in 0..150 {
        for x in 0..200 {
            let (pattern, samples) = (
                physical.thickness_at(x, y, 0) > 0.0,
                physical.thickness_at(x, y, 1) > 0.0,
            );
            let overlap = physical.thickness_at(x, y, 2) > 0.0;
            let (p, q, r) = (
                physical.pixel(x, y),
                pattern_first.pixel(x, y),
                samples_first.pixel(x, y),
            );
            if overlap {
                overlap_pixels += 1;
                differ_inside += usize::from(p != q && p != r && q != r);
            }
            if !samples {
                // The pattern first: as it is; the samples first: the pattern dimmed.
                assert_eq!(
                    p, q,
                    "({x}, {y}): pattern-first changed a pattern-only pixel"
                );
                pattern_alone += usize::from(pattern && p != r);
            }
            if !pattern {
                assert_eq!(
                    p, r,
                    "({x}, {y}): samples-first changed a samples-only pixel"
                );
                samples_alone += usize::from(samples && p != q);
            }
        }
    }
    assert!(
        pattern_alone > 100 && samples_alone > 100,
        "{pattern_alone} {samples_alone}"
    );
    assert!(
        differ_inside > overlap_pixels / 2,
        "{differ_inside} of {overlap_pixels}"
    );
    // Without solids or overlay the frame is the background everywhere.
    let empty = render(&Scene::default(), &cam, &no_overlay);
    let bg = empty.pixel(0, 0);
    assert!(empty.rgba.chunks(4).all(|p| p == bg));
    // A thickness frame is false colour: where a solid is, the pixel is not background.
    let t = frame(Mode::Thickness);
    for y in 0..150 {
        for x in 0..200 {
            if t.thickness_at(x, y, 0) > 0.01 {
                assert_ne!(t.pixel(x, y), bg);
            }
        }
    }
}

#[test]
fn the_prism_wireframe_and_labels_are_drawn() {
    let cam = OrbitView::default().camera(400, 300);
    let f = render(&Scene::default(), &cam, &RenderOptions::default());
    let bg = render(
        &Scene::default(),
        &cam,
        &RenderOptions {
            prism: false,
            legend: false,
            ..Default::default()
        },
    )
    .pixel(0, 0);
    let inked = f.rgba.chunks(4).filter(|p| p[..3] != bg[..3]).count();
    // Nine edges, six labels and the legend, but not a filled image.
    assert!(inked > 2000 && inked < 40_000, "{inked}");
    // Each corner's projection is near ink (its edges meet there).
    for c in prismview::composition::PRISM.corners {
        let (x, y, _) = cam.project(c.position);
        let (x, y) = (x as u32, y as u32);
        assert!(
            f.pixel(x, y)[..3] != bg[..3],
            "corner {} at {x},{y}",
            c.formula
        );
    }
}

#[test]
fn tiny_odd_and_invalid_cameras_do_not_panic() {
    let scene = demo();
    for (w, h) in [(1, 1), (3, 2), (17, 1), (1, 33)] {
        let f = render(
            &scene,
            &OrbitView::default().camera(w, h),
            &RenderOptions::default(),
        );
        assert_eq!(f.rgba.len(), (4 * w * h) as usize);
        assert_eq!(f.stats.unbalanced_pixels, 0);
    }
    let mut bad = OrbitView::default().camera(10, 10);
    bad.target = bad.eye;
    let f = render(&scene, &bad, &RenderOptions::default());
    assert_eq!(f.stats.nan_pixels, 100);
    assert_eq!(f.thickness.len(), 100 * (scene.solids.len() + 1));
    assert!(f.thickness.iter().all(|t| t.is_nan()));
    let looked_at = RenderOptions {
        thickness_channels: false,
        ..RenderOptions::default()
    };
    let f = render(&scene, &bad, &looked_at);
    assert_eq!((f.stats.nan_pixels, f.thickness.len()), (100, 0));
    // A camera inside the pattern.
    let mut inside = OrbitView::default().camera(64, 48);
    inside.eye = DVec3::new(0.55, 0.25, 0.45);
    let f = render(&scene, &inside, &RenderOptions::default());
    assert_eq!((f.stats.unbalanced_pixels, f.stats.nan_pixels), (0, 0));
    assert!(f.thickness.chunks(3).all(|p| p[0] > 0.0));
}

#[test]
fn level_of_detail_follows_the_image_size() {
    // A mesh solid has one level, so check the chordal error asked for instead.
    use prismview::render::lod::pixel_error;
    let m = MeshSolid::new(cuboid(DVec3::splat(0.2), DVec3::splat(0.6))).unwrap();
    use prismview::solid::Surface;
    let small = pixel_error(&OrbitView::default().camera(80, 48), m.bounds());
    let big = pixel_error(&OrbitView::default().camera(1920, 1080), m.bounds());
    assert!(small > 10.0 * big && big > 0.0);
}

fn args(dir: &std::path::Path, engine: Engine) -> RenderArgs {
    RenderArgs {
        out: dir.join("v.png"),
        camera: OrbitView::default().camera(120, 90),
        options: RenderOptions::default(),
        thickness_out: Some(dir.join("t.npy")),
        stats: Some(ReportTarget::File(dir.join("s.json"))),
        engine,
    }
}

#[test]
fn the_render_command_writes_png_npy_and_stats() {
    let dir = tempfile::tempdir().unwrap();
    let a = args(dir.path(), Engine::Raster);
    run(&a, &demo()).unwrap();
    assert_eq!(png_size(&dir.path().join("v.png")), (120, 90));
    let (shape, data) = prismview::io::npy::read_f32(&dir.path().join("t.npy")).unwrap();
    assert_eq!(shape, vec![90, 120, 3]);
    assert!(data.iter().any(|&v| v > 0.0));
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.json")).unwrap()).unwrap();
    let keys = sorted_keys(&stats);
    let mut want = vec![
        "width",
        "height",
        "triangles",
        "fragments",
        "unbalanced_pixels",
        "nan_pixels",
        "tessellate_s",
        "raster_s",
        "composite_s",
        "total_s",
    ];
    want.sort();
    assert_eq!(keys, want);
    assert_eq!(stats["width"], 120);
    // --out replaces an existing file.
    run(&a, &demo()).unwrap();
    // The other engines write the same outputs at the same size.
    for engine in [Engine::Voxels, Engine::Reference] {
        let dir = tempfile::tempdir().unwrap();
        let mut small = args(dir.path(), engine);
        small.camera = small.camera.with_size(24, 18);
        run(&small, &demo()).unwrap();
        assert_eq!(png_size(&dir.path().join("v.png")), (24, 18), "{engine:?}");
        let (shape, data) = prismview::io::npy::read_f32(&dir.path().join("t.npy")).unwrap();
        assert_eq!(shape, vec![18, 24, 3], "{engine:?}");
        assert!(data.iter().any(|&v| v > 0.0), "{engine:?}");
    }
    // Unwritable output names the file.
    let mut bad = args(dir.path(), Engine::Raster);
    bad.out = dir.path().join("missing/dir/v.png");
    let e = format!("{:#}", run(&bad, &demo()).unwrap_err());
    assert!(e.contains("missing/dir/v.png"), "{e}");
    // A zero size is a usage error.
    let mut zero = args(dir.path(), Engine::Raster);
    zero.camera = zero.camera.with_size(0, 10);
    assert!(run(&zero, &demo())
        .unwrap_err()
        .downcast_ref::<UsageError>()
        .is_some());
}

#[test]
fn camera_json_views_render() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.json");
    std::fs::write(&p, OrbitView::default().camera(50, 40).to_json()).unwrap();
    let cam = Camera::from_json_file(&p).unwrap();
    let f = render(&demo(), &cam, &RenderOptions::default());
    assert_eq!((f.width, f.height), (50, 40));
}

/// Issue 21's markers: a filled marker (a sample inside the pattern) shows its set's colour
/// exactly at its centre in every mode, behind a medium or not (the thickness mode's neutral
/// white), so no medium tints it.
#[test]
fn filled_markers_keep_their_set_colour_in_every_mode() {
    let scene = demo();
    let cam = OrbitView {
        focus: scene.focus(),
        ..OrbitView::default()
    }
    .camera(480, 360);
    let set = scene.solids[1].color.0;
    for mode in [
        Mode::Physical,
        Mode::PatternFirst,
        Mode::SamplesFirst,
        Mode::Intersection,
        Mode::Thickness,
    ] {
        let opts = RenderOptions {
            mode,
            labels: false,
            legend: false,
            ..RenderOptions::default()
        };
        let f = render(&scene, &cam, &opts);
        let want = if mode == Mode::Thickness {
            [255; 3]
        } else {
            set
        };
        let mut behind_media = 0;
        for m in scene
            .samples
            .iter()
            .filter(|m| m.inside_pattern == Some(true))
        {
            let (x, y, _) = cam.project(m.position);
            let [r, g, b, _] = f.pixel(x as u32, y as u32);
            assert_eq!([r, g, b], want, "{mode:?}: the marker at ({x:.0}, {y:.0})");
            behind_media += usize::from(f.thickness_at(x as u32, y as u32, 0) > 0.0);
        }
        assert!(
            behind_media >= 4,
            "{mode:?}: {behind_media} markers in the pattern's medium"
        );
    }
}
