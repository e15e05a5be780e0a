//! `prismview render`: one view of a scene to PNG, with optional thickness NPY and stats JSON
//! (DESIGN.md §10, §11).
//!
//! `--out`, `--thickness-out` and a `--stats` file replace an existing file, as a command
//! line's explicit output normally does (only the terminal's PNG dumps refuse to overwrite).
//! Each is written whole or not at all ([`crate::io::output`]), and all of them are created
//! before the render starts, so an unwritable path fails at once and a failed run writes none.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use super::{ReportTarget, UsageError};
use crate::analysis::reference::render_reference;
use crate::analysis::render_voxels;
use crate::analysis::voxel::{voxelize_scene, VOXEL_ENGINE_RES};
use crate::io::output::{first_repeated, StagedFile};
use crate::io::{npy, png};
use crate::render::{render, RenderOptions};
use crate::scene::{Camera, Scene};

/// Which engine draws the view (`--engine`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Engine {
    /// The thickness renderer (scan conversion of the tessellated surfaces).
    #[default]
    Raster,
    /// The voxel ray caster over the solids voxelized at [`VOXEL_ENGINE_RES`] voxels a side.
    Voxels,
    /// Exact ray intersection with the true surfaces.
    Reference,
}

/// The plain options of `prismview render`.
#[derive(Debug, Clone)]
pub struct RenderArgs {
    /// The PNG to write (replaced if it exists).
    pub out: PathBuf,
    /// The view at its image size, already built by the caller from `--camera` or
    /// `--yaw/--pitch/--zoom/--ortho` and `--size`.
    pub camera: Camera,
    pub options: RenderOptions,
    /// `--thickness-out`: float32 NPY of shape (H, W, S+1).
    pub thickness_out: Option<PathBuf>,
    /// `--stats`: one JSON object with the keys of DESIGN.md §10.
    pub stats: Option<ReportTarget>,
    pub engine: Engine,
}

/// Bad usage of the outputs, found before anything is read: two of them naming one file.
pub fn check_outputs(
    out: &Path,
    thickness_out: Option<&Path>,
    stats: Option<&ReportTarget>,
) -> Result<(), UsageError> {
    let stats_file = match stats {
        Some(ReportTarget::File(path)) => Some(path.as_path()),
        _ => None,
    };
    let paths: Vec<&Path> = [Some(out), thickness_out, stats_file]
        .into_iter()
        .flatten()
        .collect();
    match first_repeated(&paths) {
        Some((a, b)) => Err(UsageError(format!(
            "render: {} and {} are the same file; give each output its own",
            a.display(),
            b.display()
        ))),
        None => Ok(()),
    }
}

/// Renders the view and writes the files asked for.
///
/// Errors: [`UsageError`] (exit 2) for an invalid size or camera, or two outputs naming one
/// file; file errors name the file.
pub fn run(args: &RenderArgs, scene: &Scene) -> anyhow::Result<()> {
    let camera = &args.camera;
    let (w, h) = (camera.width, camera.height);
    camera
        .validate()
        .map_err(|m| UsageError(format!("render: {m}")))?;
    check_outputs(
        &args.out,
        args.thickness_out.as_deref(),
        args.stats.as_ref(),
    )?;
    let stats_file = match &args.stats {
        Some(ReportTarget::File(path)) => Some(path),
        _ => None,
    };
    let mut png_file = StagedFile::create(&args.out)?;
    let mut npy_file = args
        .thickness_out
        .as_deref()
        .map(StagedFile::create)
        .transpose()?;
    let mut stats_file = stats_file.map(|p| StagedFile::create(p)).transpose()?;
    let options = RenderOptions {
        thickness_channels: args.thickness_out.is_some(),
        ..args.options.clone()
    };
    let frame = match args.engine {
        Engine::Voxels => {
            // Voxelizing is this engine's model of the solids: its time is the tessellation's.
            let t0 = std::time::Instant::now();
            let v = voxelize_scene(scene, VOXEL_ENGINE_RES)?;
            let voxelize_s = t0.elapsed().as_secs_f64();
            let mut frame = render_voxels(&v.voxels, scene, camera, &options);
            frame.stats.tessellate_s += voxelize_s;
            frame.stats.total_s += voxelize_s;
            frame
        }
        Engine::Reference => render_reference(scene, camera, &options),
        Engine::Raster => render(scene, camera, &options),
    };
    let named = |f: &StagedFile| format!("{}", f.path().display());
    png::encode_rgba(png_file.writer(), w, h, &frame.rgba).with_context(|| named(&png_file))?;
    if let Some(f) = &mut npy_file {
        let shape = [h as usize, w as usize, frame.solids + 1];
        npy::encode_f32(f.writer(), &shape, &frame.thickness).with_context(|| named(f))?;
    }
    let json = serde_json::to_string(&frame.stats).context("stats: encoding JSON")?;
    if let Some(f) = &mut stats_file {
        writeln!(f.writer(), "{json}").with_context(|| named(f))?;
    }
    // Everything is written: only now do the files replace what was there.
    png_file.commit()?;
    npy_file.map(StagedFile::commit).transpose()?;
    stats_file.map(StagedFile::commit).transpose()?;
    if args.stats == Some(ReportTarget::Stdout) {
        let mut out = std::io::stdout().lock();
        writeln!(out, "{json}").context("stats: writing to stdout")?;
    }
    Ok(())
}
