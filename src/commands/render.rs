//! `prismview render`: one view of a scene to PNG, with optional thickness NPY and stats JSON
//! (DESIGN.md §10, §11).
//!
//! `--out` and `--thickness-out` replace an existing file, as a command line's explicit output
//! normally does (only the terminal's PNG dumps refuse to overwrite, see
//! [`crate::io::png::Existing`]).

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use super::UsageError;
use crate::analysis::reference::render_reference;
use crate::analysis::render_voxels;
use crate::analysis::voxelize::{voxelize_scene, VOXEL_ENGINE_RES};
use crate::io::npy;
use crate::io::png::{self, Existing};
use crate::render::{render, RenderOptions};
use crate::scene::{Camera, Scene};

/// Where `--stats` goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StatsTarget {
    File(PathBuf),
    /// `--stats -`
    Stdout,
}

/// Which engine draws the view (`--engine`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Engine {
    /// The thickness renderer (scan conversion of the tessellated surfaces).
    #[default]
    Raster,
    /// The voxel ray caster over the solids voxelized at 256 voxels a side.
    // (The help text is this doc comment, so it names the number of `VOXEL_ENGINE_RES`; the
    // test `voxel_engine_help_names_its_resolution` keeps the two equal.)
    Voxels,
    /// Exact ray intersection with the true surfaces.
    Reference,
}

/// The plain options of `prismview render`.
#[derive(Debug, Clone)]
pub struct RenderArgs {
    /// The PNG to write (replaced if it exists).
    pub out: PathBuf,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
    /// The view, already built by the caller from `--camera` or `--yaw/--pitch/--zoom/--ortho`;
    /// rendered at `size`.
    pub camera: Camera,
    pub options: RenderOptions,
    /// `--thickness-out`: float32 NPY of shape (H, W, S+1).
    pub thickness_out: Option<PathBuf>,
    /// `--stats`: one JSON object with the keys of DESIGN.md §10.
    pub stats: Option<StatsTarget>,
    pub engine: Engine,
}

/// Renders the view and writes the files asked for.
///
/// Errors: [`UsageError`] (exit 2) for an invalid size or
/// camera; file errors name the file.
pub fn run(args: &RenderArgs, scene: &Scene) -> anyhow::Result<()> {
    let (w, h) = args.size;
    let camera = args.camera.with_size(w, h);
    camera
        .validate()
        .map_err(|m| UsageError(format!("render: {m}")))?;
    let options = RenderOptions {
        thickness_channels: args.thickness_out.is_some(),
        ..args.options.clone()
    };
    let frame = match args.engine {
        Engine::Voxels => {
            let v = voxelize_scene(scene, VOXEL_ENGINE_RES)?;
            render_voxels(&v.voxels, scene, &camera, &options)
        }
        Engine::Reference => render_reference(scene, &camera, &options),
        Engine::Raster => render(scene, &camera, &options),
    };
    png::write_rgba(&args.out, w, h, &frame.rgba, Existing::Overwrite)?;
    if let Some(path) = &args.thickness_out {
        let shape = [h as usize, w as usize, frame.solids + 1];
        npy::write_f32(path, &shape, &frame.thickness, Existing::Overwrite)?;
    }
    if let Some(target) = &args.stats {
        let json = serde_json::to_string(&frame.stats).context("stats: encoding JSON")?;
        match target {
            StatsTarget::Stdout => {
                let mut out = std::io::stdout().lock();
                writeln!(out, "{json}").context("stats: writing to stdout")?;
            }
            StatsTarget::File(path) => std::fs::write(path, format!("{json}\n"))
                .with_context(|| format!("{}: cannot write stats", path.display()))?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn voxel_engine_help_names_its_resolution() {
        let help = Engine::Voxels
            .to_possible_value()
            .and_then(|v| v.get_help().map(|h| h.to_string()))
            .unwrap_or_default();
        assert!(
            help.contains(&format!(" {VOXEL_ENGINE_RES} voxels a side")),
            "{help}"
        );
    }
}
