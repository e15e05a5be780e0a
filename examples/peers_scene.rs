//! The two-sphere scene of ../shared/peers, for side-by-side runs with Open3D (Embree) and VTK.
//!
//!     cargo run --release --example peers_scene -- OUT_DIR [--repeat N] [--size WxH]
//!
//! Writes OUT_DIR/scene.ply (binary PLY of DESIGN.md §11), camera.json, analytic.npy (exact
//! chord lengths of the true spheres), prismview.npy and prismview.png, and prints one JSON line: the
//! seconds of prismview's thickness image and of a finished translucent frame (best and median
//! of N), and the thickness error against the analytic spheres outside a one-pixel band around
//! the silhouettes.
//!
//! Scene: two icospheres of 81,920 triangles each, radius 1 and 0.8, centres 0.9 apart, eye 5
//! units away, 35° field of view, 1920×1080.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use glam::DVec3;
use prismview::io::npy;
use prismview::io::png::{write_rgba, Existing};
use prismview::render::{render, thickness_image, RenderOptions};
use prismview::scene::{Camera, Projection, Scene, SceneSolid, SolidKind};
use prismview::solid::shapes::icosphere;
use prismview::solid::{MeshSolid, TriangleMesh};

const SPHERES: [(f64, f64); 2] = [(-0.45, 1.0), (0.45, 0.8)];

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .context("usage: peers_scene OUT_DIR [--repeat N] [--size WxH]")?,
    );
    let (mut repeat, mut size) = (7usize, (1920u32, 1080u32));
    while let Some(a) = args.next() {
        match a.as_str() {
            "--repeat" => repeat = args.next().context("--repeat N")?.parse()?,
            "--size" => {
                let s = args.next().context("--size WxH")?;
                let (w, h) = s.split_once('x').context("--size WxH")?;
                size = (w.parse()?, h.parse()?);
            }
            _ => anyhow::bail!("unknown argument {a}"),
        }
    }
    std::fs::create_dir_all(&dir)?;
    let meshes: Vec<TriangleMesh> = SPHERES
        .iter()
        .map(|&(x, r)| icosphere(6, DVec3::new(x, 0.0, 0.0), r))
        .collect();
    let camera = Camera {
        eye: DVec3::new(0.0, -5.0, 0.0),
        target: DVec3::ZERO,
        up: DVec3::Z,
        fov_y_deg: 35.0,
        width: size.0,
        height: size.1,
        projection: Projection::Perspective,
        ortho_height: 2.0,
    };
    write_ply(&dir.join("scene.ply"), &meshes)?;
    std::fs::write(dir.join("camera.json"), camera.to_json())?;
    let analytic = analytic_thickness(&camera);
    let shape = [size.1 as usize, size.0 as usize, 3];
    npy::write_f32(
        &dir.join("analytic.npy"),
        &shape,
        &analytic,
        Existing::Overwrite,
    )?;

    let refs: Vec<&TriangleMesh> = meshes.iter().collect();
    let mut thick_s = Vec::new();
    let mut ours = Vec::new();
    let mut stats = None;
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        let (img, s) = thickness_image(&refs, &camera);
        thick_s.push(t.elapsed().as_secs_f64());
        ours = img;
        stats = Some(s);
    }
    let stats = stats.context("no run")?;
    npy::write_f32(
        &dir.join("prismview.npy"),
        &shape,
        &ours,
        Existing::Overwrite,
    )?;

    let scene = Scene {
        solids: meshes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let solid = MeshSolid::new(m.clone())?;
                Ok(SceneSolid::new(
                    format!("sphere {k}"),
                    SolidKind::Mesh,
                    Arc::new(solid),
                ))
            })
            .collect::<anyhow::Result<_>>()?,
        samples: vec![],
    };
    let opts = RenderOptions {
        prism: false,
        ..RenderOptions::default()
    };
    let warm = render(&scene, &camera, &opts); // tessellation levels are cached from here on
    let (mut frame_s, mut raster_composite_s) = (Vec::new(), Vec::new());
    let mut frame = warm;
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        frame = render(&scene, &camera, &opts);
        frame_s.push(t.elapsed().as_secs_f64());
        raster_composite_s.push(frame.stats.raster_s + frame.stats.composite_s);
    }
    write_rgba(
        &dir.join("prismview.png"),
        size.0,
        size.1,
        &frame.rgba,
        Existing::Overwrite,
    )?;

    let err = error_outside_band(&ours, &analytic, size.0 as usize, size.1 as usize);
    let json = serde_json::json!({
        "engine": "prismview-raster",
        "threads": rayon::current_num_threads(),
        "width": size.0, "height": size.1,
        "triangles": stats.triangles, "fragments": stats.fragments,
        "unbalanced_pixels": stats.unbalanced_pixels, "nan_pixels": stats.nan_pixels,
        "thickness_s_min": min(&thick_s), "thickness_s_median": median(&thick_s),
        "frame_s_min": min(&frame_s), "frame_s_median": median(&frame_s),
        "frame_raster_composite_s_min": min(&raster_composite_s),
        "error_vs_analytic": err,
    });
    let mut out = std::io::stdout().lock();
    writeln!(out, "{json}")?;
    Ok(())
}

fn min(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::INFINITY, f64::min)
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Binary little-endian PLY with a `solid` face property and one comment per solid.
fn write_ply(path: &Path, meshes: &[TriangleMesh]) -> anyhow::Result<()> {
    let vertices: usize = meshes.iter().map(|m| m.positions.len()).sum();
    let faces: usize = meshes.iter().map(|m| m.triangles.len()).sum();
    let mut out = Vec::new();
    writeln!(out, "ply\nformat binary_little_endian 1.0")?;
    for k in 0..meshes.len() {
        writeln!(out, "comment solid {k} mesh sphere-{k}")?;
    }
    writeln!(out, "element vertex {vertices}")?;
    writeln!(
        out,
        "property double x\nproperty double y\nproperty double z"
    )?;
    writeln!(out, "element face {faces}")?;
    writeln!(
        out,
        "property list uchar int vertex_indices\nproperty int solid\nend_header"
    )?;
    for m in meshes {
        for p in &m.positions {
            for c in p.to_array() {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    let mut base = 0i32;
    for (k, m) in meshes.iter().enumerate() {
        for t in &m.triangles {
            out.push(3);
            for &i in t {
                out.extend_from_slice(&(i as i32 + base).to_le_bytes());
            }
            out.extend_from_slice(&(k as i32).to_le_bytes());
        }
        base += m.positions.len() as i32;
    }
    std::fs::write(path, out).with_context(|| format!("{}: cannot write", path.display()))
}

/// Exact chord lengths of the true spheres along every pixel ray, and their overlap.
fn analytic_thickness(cam: &Camera) -> Vec<f32> {
    let mut out = Vec::with_capacity((cam.width * cam.height * 3) as usize);
    for j in 0..cam.height {
        for i in 0..cam.width {
            let (o, d) = cam.pixel_ray(i as f64, j as f64);
            let chords: Vec<Option<(f64, f64)>> = SPHERES
                .iter()
                .map(|&(x, r)| {
                    let c = DVec3::new(x, 0.0, 0.0);
                    let b = d.dot(o - c);
                    let disc = b * b - ((o - c).length_squared() - r * r);
                    (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
                })
                .collect();
            for c in &chords {
                out.push(c.map_or(0.0, |(a, b)| (b - a) as f32));
            }
            let overlap = match (chords[0], chords[1]) {
                (Some(a), Some(b)) => (a.1.min(b.1) - a.0.max(b.0)).max(0.0),
                _ => 0.0,
            };
            out.push(overlap as f32);
        }
    }
    out
}

/// Mean, 99th percentile and max of |ours − analytic| per channel, over pixels more than one
/// pixel from a change of the analytic coverage (where a mesh silhouette legitimately differs).
fn error_outside_band(ours: &[f32], exact: &[f32], w: usize, h: usize) -> serde_json::Value {
    let mut channels = Vec::new();
    for ch in 0..3 {
        let cov = |x: usize, y: usize| exact[(y * w + x) * 3 + ch] > 0.0;
        let mut errs = Vec::new();
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let c = cov(x, y);
                let band = [(0, 1), (2, 1), (1, 0), (1, 2)]
                    .iter()
                    .any(|&(dx, dy)| cov(x + dx - 1, y + dy - 1) != c);
                if !band {
                    let k = (y * w + x) * 3 + ch;
                    errs.push((f64::from(ours[k]) - f64::from(exact[k])).abs());
                }
            }
        }
        errs.sort_by(f64::total_cmp);
        let mean = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
        channels.push(serde_json::json!({
            "channel": ch,
            "mae": mean,
            "p99": errs.get(errs.len() * 99 / 100).copied().unwrap_or(0.0),
            "max": errs.last().copied().unwrap_or(0.0),
        }));
    }
    serde_json::Value::Array(channels)
}
