//! The two-sphere scene of ../shared/peers (DESIGN.md §14): prismview's own figures on it, and
//! the peers' scripts run on the same mesh, camera and machine for the ratios of the §14 goals —
//! Open3D's Embree ray casting (`thickness_open3d.py`, which lists every intersection of every
//! pixel ray) and VTK depth peeling through PyVista (`translucent_pyvista.py`).
//!
//! Both sides are timed best of several runs over a like span of time: prismview's thickness
//! image (scan conversion and the per-pixel sweep, from meshes) and a finished translucent frame
//! (physical mode, legend, sRGB), Embree's listing alone and VTK's frame. Thickness errors are against the exact chords
//! of the true spheres, as a fraction of the scene size (the larger sphere's diameter).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use super::accuracy::{thickness_error, ThicknessError};
use crate::io::ply::write_ply;
use crate::io::MeshPart;
use crate::render::{render, thickness_image, RenderOptions};
use crate::scene::{Camera, Projection, Scene, SceneSolid};
use crate::solid::shapes::icosphere;
use crate::solid::SolidKind;
use crate::solid::{MeshSolid, TriangleMesh};

/// The spheres as (centre on the x axis, radius).
pub const SPHERES: [(f64, f64); 2] = [(-0.45, 1.0), (0.45, 0.8)];
/// What errors are relative to: the larger sphere's diameter.
pub const SCENE_SIZE: f64 = 2.0;
/// Icosphere subdivisions: 81,920 triangles a sphere.
const SUBDIVISIONS: u32 = 6;
/// The §14 goals: how many times faster than the peer.
pub const THICKNESS_GOAL: f64 = 20.0;
pub const FRAME_GOAL: f64 = 25.0;

/// The scene: two icospheres seen from 5 units away with a 35° field of view.
pub struct TwoSpheres {
    pub meshes: Vec<TriangleMesh>,
    pub camera: Camera,
}

impl TwoSpheres {
    /// The scene at `width` × `height` pixels (the peers' figures are at 1920×1080).
    pub fn new(width: u32, height: u32) -> TwoSpheres {
        TwoSpheres {
            meshes: SPHERES
                .iter()
                .map(|&(x, r)| icosphere(SUBDIVISIONS, DVec3::new(x, 0.0, 0.0), r))
                .collect(),
            camera: Camera {
                eye: DVec3::new(0.0, -5.0, 0.0),
                target: DVec3::ZERO,
                up: DVec3::Z,
                fov_y_deg: 35.0,
                width,
                height,
                projection: Projection::Perspective,
                ortho_height: 2.0,
            },
        }
    }

    /// The meshes as a scene of two mesh solids (no samples).
    pub fn scene(&self) -> anyhow::Result<Scene> {
        // Not a prism scene: nothing clips the spheres, as nothing clips the peers' rays.
        let mut scene = Scene {
            clip: None,
            ..Scene::default()
        };
        for (k, m) in self.meshes.iter().enumerate() {
            let solid = MeshSolid::new(m.clone()).context("an icosphere is not closed")?;
            scene.solids.push(SceneSolid::new(
                sphere_name(k),
                SolidKind::Mesh,
                Arc::new(solid),
            ));
        }
        Ok(scene)
    }

    /// The exact thickness image of the true spheres (the layout of [`thickness_image`]): the
    /// chord of each pixel ray through each sphere, and their overlap.
    pub fn analytic_thickness(&self) -> Vec<f32> {
        let cam = &self.camera;
        let mut out = vec![0f32; (cam.width * cam.height * 3) as usize];
        out.par_chunks_mut((cam.width * 3) as usize)
            .enumerate()
            .for_each(|(j, row)| {
                for (i, px) in row.chunks_exact_mut(3).enumerate() {
                    let (o, d) = cam.pixel_ray(i as f64, j as f64);
                    let chords = SPHERES.map(|(x, r)| {
                        let oc = o - DVec3::new(x, 0.0, 0.0);
                        let b = d.dot(oc);
                        let disc = b * b - (oc.length_squared() - r * r);
                        (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
                    });
                    for (p, c) in px.iter_mut().zip(&chords) {
                        *p = c.map_or(0.0, |(a, b)| (b - a) as f32);
                    }
                    if let [Some(a), Some(b)] = chords {
                        px[2] = (a.1.min(b.1) - a.0.max(b.0)).max(0.0) as f32;
                    }
                }
            });
        out
    }

    /// Writes the scene as `scene.ply` (DESIGN.md §11) and the camera as `camera.json` into
    /// `dir`, and returns their paths.
    pub fn write_inputs(&self, dir: &Path) -> anyhow::Result<(PathBuf, PathBuf)> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
        let names: Vec<String> = (0..self.meshes.len()).map(sphere_name).collect();
        let parts: Vec<MeshPart<'_>> = self
            .meshes
            .iter()
            .zip(&names)
            .map(|(mesh, name)| MeshPart {
                name,
                kind: SolidKind::Mesh,
                mesh,
            })
            .collect();
        let (ply, camera) = (dir.join("scene.ply"), dir.join("camera.json"));
        let mut bytes = Vec::new();
        write_ply(&mut bytes, &parts)?;
        std::fs::write(&ply, bytes).with_context(|| format!("{}: cannot write", ply.display()))?;
        std::fs::write(&camera, self.camera.to_json())
            .with_context(|| format!("{}: cannot write", camera.display()))?;
        Ok((ply, camera))
    }
}

/// The name of sphere `k`, in the scene and in its PLY.
fn sphere_name(k: usize) -> String {
    format!("sphere-{k}")
}

/// prismview on the scene.
#[derive(Debug, Clone, Serialize)]
pub struct OwnFigures {
    pub width: u32,
    pub height: u32,
    pub threads: usize,
    pub triangles: usize,
    pub fragments: usize,
    pub unbalanced_pixels: usize,
    pub nan_pixels: usize,
    /// Best of the runs, seconds: the thickness image from meshes.
    pub thickness_s: f64,
    pub thickness_runs: usize,
    /// Best of the runs, seconds: a finished translucent frame (physical mode, with legend).
    pub frame_s: f64,
    pub frame_runs: usize,
    /// Thickness error against the analytic chords, relative to [`SCENE_SIZE`].
    pub error: ThicknessError,
}

/// The options of the timed frame: the finished picture, as VTK's (no prism, no thickness
/// channels beside it).
pub fn frame_options() -> RenderOptions {
    RenderOptions {
        prism: false,
        thickness_channels: false,
        ..RenderOptions::default()
    }
}

/// How long to time a thing: the best of at least `runs` runs and of at least `seconds` of
/// running them.
#[derive(Debug, Clone, Copy)]
pub struct Sampling {
    pub runs: usize,
    pub seconds: f64,
}

impl Sampling {
    /// The least time of `f` (seconds) and the number of runs it took.
    fn best(self, mut f: impl FnMut()) -> (f64, usize) {
        let (start, mut best, mut runs) = (Instant::now(), f64::INFINITY, 0);
        while runs < self.runs.max(1) || start.elapsed().as_secs_f64() < self.seconds {
            let t = Instant::now();
            f();
            best = best.min(t.elapsed().as_secs_f64());
            runs += 1;
        }
        (best, runs)
    }
}

/// Measures prismview on `spheres`, each of the thickness image and the frame timed as
/// `sampling` says, with errors against `analytic` (from [`TwoSpheres::analytic_thickness`]);
/// returns the figures and the thickness image.
pub fn measure(
    spheres: &TwoSpheres,
    analytic: &[f32],
    sampling: Sampling,
) -> anyhow::Result<(OwnFigures, Vec<f32>)> {
    let cam = &spheres.camera;
    let refs: Vec<&TriangleMesh> = spheres.meshes.iter().collect();
    // A first run fills the renderer's buffer pools, as rotating a view would.
    let (mut image, mut stats) = thickness_image(&refs, cam);
    let (thickness_s, thickness_runs) =
        sampling.best(|| (image, stats) = thickness_image(&refs, cam));
    let scene = spheres.scene()?;
    let opts = frame_options();
    render(&scene, cam, &opts); // the solids' levels are made on first use
    let (frame_s, frame_runs) = sampling.best(|| {
        render(&scene, cam, &opts);
    });
    let figures = OwnFigures {
        width: cam.width,
        height: cam.height,
        threads: rayon::current_num_threads(),
        triangles: stats.triangles,
        fragments: stats.fragments,
        unbalanced_pixels: stats.unbalanced_pixels,
        nan_pixels: stats.nan_pixels,
        thickness_s,
        thickness_runs,
        frame_s,
        frame_runs,
        error: error_against(&image, analytic, cam),
    };
    Ok((figures, image.into_vec()))
}

/// The error of a thickness image of the scene against the analytic one, relative to the
/// scene size.
fn error_against(image: &[f32], analytic: &[f32], cam: &Camera) -> ThicknessError {
    let e = thickness_error(image, analytic, cam.width, cam.height, SPHERES.len());
    ThicknessError {
        mae_rel: e.mae_rel / SCENE_SIZE,
        p99_rel: e.p99_rel / SCENE_SIZE,
        max_rel: e.max_rel / SCENE_SIZE,
        ..e
    }
}

/// The peers on the same scene.
#[derive(Debug, Clone, Serialize)]
pub struct PeerFigures {
    /// Best of the runs, seconds: Embree's `list_intersections` alone.
    pub embree_listing_s: f64,
    /// Best of the runs, seconds: the listing and the thickness sums in NumPy.
    pub embree_with_sums_s: f64,
    /// Embree's thickness error against the analytic chords, relative to [`SCENE_SIZE`].
    pub embree_error: ThicknessError,
    /// Best of the frames, seconds: VTK depth peeling.
    pub vtk_frame_s: f64,
}

/// Runs the peers' scripts in `peers` (the ../shared/peers folder) with `python` on the scene
/// written into `dir`, best of `repeat` runs each.
pub fn run_peers(
    python: &Path,
    peers: &Path,
    dir: &Path,
    spheres: &TwoSpheres,
    analytic: &[f32],
    repeat: usize,
) -> anyhow::Result<PeerFigures> {
    let (ply, camera) = spheres.write_inputs(dir)?;
    let embree_npy = dir.join("embree.npy");
    let repeat = repeat.max(1).to_string();
    let common = |out: &Path| {
        [
            "--scene".into(),
            ply.clone().into_os_string(),
            "--camera".into(),
            camera.clone().into_os_string(),
            "--out".into(),
            out.as_os_str().to_owned(),
        ]
    };
    let embree = run_script(
        python,
        &peers.join("thickness_open3d.py"),
        common(&embree_npy)
            .into_iter()
            .chain(["--repeat".into(), repeat.clone().into()]),
    )?;
    let vtk = run_script(
        python,
        &peers.join("translucent_pyvista.py"),
        common(&dir.join("vtk.png"))
            .into_iter()
            .chain(["--frames".into(), repeat.into()]),
    )?;
    let (shape, embree_image) = crate::io::npy::read_f32(&embree_npy)?;
    let cam = &spheres.camera;
    if shape != [cam.height as usize, cam.width as usize, SPHERES.len() + 1] {
        bail!(
            "{}: shape {shape:?}, not the camera's",
            embree_npy.display()
        );
    }
    Ok(PeerFigures {
        embree_listing_s: number(&embree, "cast_s_min")?,
        embree_with_sums_s: number(&embree, "total_s_min")?,
        embree_error: error_against(&embree_image, analytic, cam),
        vtk_frame_s: number(&vtk, "frame_s_min")?,
    })
}

/// The python of the peers' environment: what `setup.sh` in `peers` prints last (it installs
/// the environment first when it is missing or incomplete).
pub fn peers_python(peers: &Path) -> anyhow::Result<PathBuf> {
    let setup = peers.join("setup.sh");
    if !setup.is_file() {
        bail!(
            "{}: no such file (the peers' folder is ../shared/peers)",
            setup.display()
        );
    }
    let out = Command::new("bash")
        .arg(&setup)
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("{}: cannot run", setup.display()))?;
    match last_line(&out.stdout) {
        Some(line) if out.status.success() => Ok(PathBuf::from(line)),
        _ => bail!("{}: failed ({})", setup.display(), out.status),
    }
}

/// Runs `script` with `python` and returns the JSON object of its last line of output.
pub(super) fn run_script(
    python: &Path,
    script: &Path,
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> anyhow::Result<serde_json::Value> {
    let out = Command::new(python)
        .arg(script)
        .args(args)
        .output()
        .with_context(|| format!("{}: cannot run {}", python.display(), script.display()))?;
    let name = script.display();
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(5).collect();
        bail!(
            "{name}: failed ({}): {}",
            out.status,
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        );
    }
    let last = last_line(&out.stdout).with_context(|| format!("{name}: printed nothing"))?;
    serde_json::from_str(&last)
        .with_context(|| format!("{name}: its last line is not JSON: {last}"))
}

/// The last line of a program's output that is not blank, trimmed.
fn last_line(output: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(output);
    text.lines()
        .rev()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .map(str::to_owned)
}

pub(super) fn number(v: &serde_json::Value, key: &str) -> anyhow::Result<f64> {
    v.get(key)
        .and_then(serde_json::Value::as_f64)
        .with_context(|| format!("the peer's JSON has no number `{key}`: {v}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_raster_agrees_with_the_analytic_chords() {
        let spheres = TwoSpheres::new(320, 180);
        let analytic = spheres.analytic_thickness();
        // Through the image centre the ray passes 0.45 from both centres, on the x axis' normal.
        let centre = ((90 * 320 + 160) * 3) as usize;
        let chord = |r: f64| 2.0 * (r * r - 0.45f64.powi(2)).sqrt();
        assert!((f64::from(analytic[centre]) - chord(1.0)).abs() < 0.02);
        assert!((f64::from(analytic[centre + 1]) - chord(0.8)).abs() < 0.02);
        assert!(analytic[centre + 2] > 0.0);
        let once = Sampling {
            runs: 1,
            seconds: 0.0,
        };
        let (ours, image) = measure(&spheres, &analytic, once).unwrap();
        assert_eq!((ours.thickness_runs, ours.frame_runs), (1, 1));
        assert_eq!(image.len(), analytic.len());
        assert_eq!((ours.unbalanced_pixels, ours.nan_pixels), (0, 0));
        assert_eq!(ours.triangles, 2 * 81_920);
        // The §14 accuracy goal, at a small size too; the rest is the icospheres' faceting.
        assert!(ours.error.max_rel < 1e-3, "{:?}", ours.error);
        assert!(ours.error.mae_rel < 1e-4, "{:?}", ours.error);
        assert!(ours.error.counted > 10_000);
    }

    #[test]
    fn sampling_runs_at_least_so_many_times_and_so_long() {
        let mut calls = 0;
        let three = Sampling {
            runs: 3,
            seconds: 0.0,
        };
        let (best, runs) = three.best(|| calls += 1);
        assert_eq!((runs, calls), (3, 3));
        assert!(best >= 0.0 && best.is_finite());
        let long = Sampling {
            runs: 1,
            seconds: 0.02,
        };
        let start = Instant::now();
        let (best, runs) = long.best(|| std::thread::sleep(std::time::Duration::from_millis(5)));
        // However long each run takes on a loaded machine: runs go on until the span has
        // passed, and stop with the first run that ends past it (each takes at least 5 ms).
        let took = start.elapsed().as_secs_f64();
        assert!(took >= 0.02, "{took}");
        assert!((1..=4).contains(&runs), "{runs}");
        assert!(best >= 0.005, "{best}");
    }

    #[test]
    fn missing_peers_are_named() {
        let dir = std::env::temp_dir().join("prismview-no-peers-here");
        let err = peers_python(&dir).unwrap_err().to_string();
        assert!(
            err.contains("setup.sh") && err.contains("no such file"),
            "{err}"
        );
        let spheres = TwoSpheres::new(8, 8);
        let work = std::env::temp_dir().join(format!("prismview-peers-{}", std::process::id()));
        let err = run_peers(
            Path::new("/nonexistent/python"),
            &dir,
            &work,
            &spheres,
            &spheres.analytic_thickness(),
            1,
        )
        .unwrap_err();
        assert!(
            format!("{err:#}").contains("/nonexistent/python"),
            "{err:#}"
        );
        // The inputs were written for the peers first, and read back they are the scene.
        let meshes = crate::io::ply::read_ply(&work.join("scene.ply")).unwrap();
        assert_eq!(meshes.len(), 2);
        assert_eq!(meshes[1].2.triangles.len(), 81_920);
        std::fs::remove_dir_all(&work).unwrap();
    }
}
