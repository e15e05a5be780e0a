//! The bench harness (DESIGN.md §12, §14): speed against error of every engine and
//! tessellation level of a scene, timed and compared with the exact reference engine
//! (here), the thickness error it measures ([`accuracy`]), the two-sphere scene run beside the
//! peers' Python scripts ([`peers`]) and the chart of the results ([`plot`]).
//!
//! One row per raster tessellation level, per voxel resolution, and one for the reference
//! itself. Errors come from [`accuracy::thickness_error`] on thickness images at
//! [`BenchPlan::accuracy_size`] (the view of the 1080p frame at a size the reference can afford);
//! times are the best of a few repetitions of the whole frame (tessellation cached, as in the
//! terminal view after the first frame).

pub mod accuracy;
pub mod end_to_end;
pub mod peers;
pub mod plot;

use std::sync::Arc;
use std::time::Instant;

use crate::analysis::reference::{reference_thickness, render_reference};
use crate::analysis::{render_voxels, voxelize_scene};
use crate::render::lod::{self, Level, LodPolicy};
use crate::render::{render, RenderOptions};
use crate::scene::{Camera, OrbitView, Scene};
use crate::solid::Tessellation;
use accuracy::{thickness_error, ThicknessError};

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchPlan {
    pub view: OrbitView,
    /// The big frame: 1920 × 1080.
    pub frame_size: (u32, u32),
    /// A terminal-sized frame: 200 × 120 pixels, a 200 × 60 half-block view.
    pub terminal_size: (u32, u32),
    /// Where errors are measured against the reference.
    pub accuracy_size: (u32, u32),
    /// Raster levels from 0 up to the default level plus this many.
    pub levels_past_default: u32,
    /// Voxel grid resolutions N (N³ voxels).
    pub voxel_resolutions: Vec<usize>,
    /// Most timed repetitions of each frame (fewer for slow ones); the best counts.
    pub repeats: usize,
}

impl Default for BenchPlan {
    fn default() -> Self {
        BenchPlan {
            view: OrbitView::default(),
            frame_size: (1920, 1080),
            terminal_size: (200, 120),
            accuracy_size: (480, 270),
            levels_past_default: 0,
            voxel_resolutions: vec![64, 128, 256],
            repeats: 3,
        }
    }
}

/// Which engine a row measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchEngine {
    Raster,
    Voxels,
    Reference,
}

impl BenchEngine {
    pub fn as_str(self) -> &'static str {
        match self {
            BenchEngine::Raster => "raster",
            BenchEngine::Voxels => "voxels",
            BenchEngine::Reference => "reference",
        }
    }
}

/// One row of the table: the keys of DESIGN.md §12 / `prismview bench --json`.
///
/// For the raster engine `level` is the tessellation level and `max_error` its requested
/// chordal error (prism units); `triangles` and `tessellate_ms` are summed over the scene's
/// visible solids (the first build of that level). For the voxel engine `level` is the grid
/// resolution N, `max_error` the voxel spacing, `triangles` 0 and `tessellate_ms` the time to
/// voxelize. The reference row has no level, `max_error` 1e-9 (its root tolerance), zero error
/// by definition and no 1080p time (it would take minutes).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchRow {
    pub scene: String,
    pub engine: BenchEngine,
    pub level: Option<u32>,
    pub max_error: f64,
    pub triangles: usize,
    pub tessellate_ms: f64,
    pub render_ms_1080p: Option<f64>,
    pub render_ms_terminal: f64,
    pub mae_rel: f64,
    pub p99_rel: f64,
    pub max_rel: f64,
    pub silhouette_px: usize,
    /// The level the renderer picks by itself for the 1080p view.
    pub default: bool,
}

/// The chordal error of the reference's roots.
pub const REFERENCE_TOLERANCE: f64 = 1e-9;

/// The level the renderer picks for `camera` on its own: that of its most demanding visible
/// solid (see [`lod::automatic`]).
pub fn default_level(scene: &Scene, camera: &Camera) -> Level {
    scene
        .solids
        .iter()
        .filter(|s| s.visible)
        .map(|s| lod::automatic(camera, s.levels.view_bounds()))
        .max()
        .unwrap_or(Level::COARSEST)
}

/// Measures `scene` by `plan`; `progress(done, total, what)` is called before each step.
pub fn bench_scene(
    name: &str,
    scene: &Scene,
    plan: &BenchPlan,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Vec<BenchRow> {
    let big = plan.view.camera(plan.frame_size.0, plan.frame_size.1);
    let small = plan.view.camera(plan.terminal_size.0, plan.terminal_size.1);
    let probe = plan.view.camera(plan.accuracy_size.0, plan.accuracy_size.1);
    let default = default_level(scene, &big);
    let top = default.finer(plan.levels_past_default);
    let total = top.index() as usize + 2 + plan.voxel_resolutions.len();
    let mut step = 0;
    let mut tell = |what: String| {
        progress(step, total, &what);
        step += 1;
    };

    tell(format!("{name}: reference"));
    let (truth, _) = reference_thickness(scene, &probe);
    let solids = scene.solids.len();
    let error_of =
        |thickness: &[f32]| thickness_error(thickness, &truth, probe.width, probe.height, solids);
    let row =
        |engine, level, max_error, triangles, tessellate_ms, times: (Option<f64>, f64)| BenchRow {
            scene: name.to_string(),
            engine,
            level,
            max_error,
            triangles,
            tessellate_ms,
            render_ms_1080p: times.0,
            render_ms_terminal: times.1,
            mae_rel: 0.0,
            p99_rel: 0.0,
            max_rel: 0.0,
            silhouette_px: 0,
            default: false,
        };
    let mut rows = Vec::new();
    let reference_ms = best_ms(plan.repeats, || {
        render_reference(scene, &small, &RenderOptions::default());
    });
    rows.push(row(
        BenchEngine::Reference,
        None,
        REFERENCE_TOLERANCE,
        0,
        0.0,
        (None, reference_ms),
    ));

    for level in Level::COARSEST.up_to(top) {
        let max_error = level.error();
        tell(format!("{name}: raster level {level} ({max_error:.1e})"));
        let t0 = Instant::now();
        let meshes: Vec<Arc<Tessellation>> = scene
            .solids
            .iter()
            .filter(|s| s.visible)
            .map(|s| s.levels.get(level))
            .collect();
        let tessellate_ms = ms(t0);
        let opts = RenderOptions {
            lod: LodPolicy::Fixed(level),
            ..RenderOptions::default()
        };
        let times = (
            Some(best_ms(plan.repeats, || {
                render(scene, &big, &opts);
            })),
            best_ms(plan.repeats, || {
                render(scene, &small, &opts);
            }),
        );
        let triangles = meshes.iter().map(|t| t.mesh.triangles.len()).sum();
        let mut r = row(
            BenchEngine::Raster,
            Some(level.index()),
            max_error,
            triangles,
            tessellate_ms,
            times,
        );
        set_error(&mut r, error_of(&render(scene, &probe, &opts).thickness));
        r.default = level == default;
        rows.push(r);
    }

    for &n in &plan.voxel_resolutions {
        tell(format!("{name}: voxels {n}³"));
        let t0 = Instant::now();
        let Ok(v) = voxelize_scene(scene, n) else {
            // More solids than label bits: the voxel engine cannot draw this scene.
            continue;
        };
        let voxelize_ms = ms(t0);
        let opts = RenderOptions::default();
        let times = (
            Some(best_ms(plan.repeats, || {
                render_voxels(&v.voxels, scene, &big, &opts);
            })),
            best_ms(plan.repeats, || {
                render_voxels(&v.voxels, scene, &small, &opts);
            }),
        );
        let spacing = v.voxels.grid.spacing.max_element();
        let mut r = row(
            BenchEngine::Voxels,
            Some(n as u32),
            spacing,
            0,
            voxelize_ms,
            times,
        );
        let frame = render_voxels(&v.voxels, scene, &probe, &opts);
        set_error(&mut r, error_of(&frame.thickness));
        rows.push(r);
    }
    tell(format!("{name}: done"));
    rows
}

fn set_error(row: &mut BenchRow, e: ThicknessError) {
    row.mae_rel = e.mae_rel;
    row.p99_rel = e.p99_rel;
    row.max_rel = e.max_rel;
    row.silhouette_px = e.silhouette_px;
}

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

/// Runs of one frame stop repeating once they have taken this long together (ms): a slow
/// engine's time is steady enough from one run.
const REPEAT_BUDGET_MS: f64 = 250.0;

/// The shortest of up to `repeats` (at least one) runs of `f`, in milliseconds.
fn best_ms(repeats: usize, mut f: impl FnMut()) -> f64 {
    let (mut best, mut spent) = (f64::INFINITY, 0.0);
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        f();
        let t = ms(t0);
        best = best.min(t);
        spent += t;
        if spent > REPEAT_BUDGET_MS {
            break;
        }
    }
    best
}
