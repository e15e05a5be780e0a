//! `prismview voxelize [SCENE] --res N --out FILE.nrrd` (DESIGN.md §8, §11): the scene's
//! solids voxelized through the scan converter, written as NRRD labels (bit 1 pattern, bit 2
//! samples), with each solid's volume three ways on stdout.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::UsageError;
use crate::analysis::voxel::grid::{LABEL_PATTERN, LABEL_SAMPLES};
use crate::analysis::voxel::{voxelize_scene, Voxelization};
use crate::analysis::VoxelGrid;
use crate::io::nrrd::{write_u8_volume, NrrdEncoding, NrrdHeader};
use crate::io::output::write_replacing;
use crate::scene::Scene;
use crate::style::Group;

/// Largest `--res`: 2048³ voxels are 8 GiB raw, written slice by slice.
pub const MAX_RES: u32 = 2048;

/// Grids with more voxels than this show a progress bar (when stderr is a terminal).
const PROGRESS_CELLS: usize = 1 << 24;

/// Options of `voxelize`.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelizeArgs {
    /// Voxels along each axis, 1..=[`MAX_RES`].
    pub res: u32,
    /// The NRRD file to write (gzip-encoded).
    pub out: PathBuf,
}

/// The NRRD header of a voxel grid: sizes, voxel-centre origin and spacing in prism units,
/// and which solids each label bit stands for.
pub fn nrrd_header(grid: &VoxelGrid, names: &[String]) -> NrrdHeader {
    let g = grid.grid;
    let s = g.spacing;
    let members = |group: Group| {
        grid.groups()
            .iter()
            .zip(names)
            .filter(|(&gr, _)| gr == group)
            .map(|(_, n)| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    NrrdHeader {
        sizes: g.dims,
        space_origin: g.min + s * 0.5,
        space_directions: [
            glam::DVec3::new(s.x, 0.0, 0.0),
            glam::DVec3::new(0.0, s.y, 0.0),
            glam::DVec3::new(0.0, 0.0, s.z),
        ],
        content: "prismview labels: bit 1 pattern, bit 2 samples".into(),
        key_values: vec![
            (
                "prismview_units".into(),
                "prism units (Al-Cr edge = 1, z = Fe2#)".into(),
            ),
            (
                format!("prismview_label_bit_{LABEL_PATTERN}"),
                format!("pattern: {}", members(Group::Pattern)),
            ),
            (
                format!("prismview_label_bit_{LABEL_SAMPLES}"),
                format!("samples: {}", members(Group::Samples)),
            ),
        ],
    }
}

/// A `--res` within 1 … [`MAX_RES`], else bad usage (checked as the command line is parsed,
/// and again by [`run`]).
pub fn check_res(res: u32) -> Result<u32, UsageError> {
    if (1..=MAX_RES).contains(&res) {
        Ok(res)
    } else {
        Err(UsageError(format!("--res {res} is outside 1 … {MAX_RES}")))
    }
}

/// Runs the command.
pub fn run(args: &VoxelizeArgs, scene: &Scene) -> anyhow::Result<()> {
    check_res(args.res)?;
    if scene.solids.is_empty() {
        anyhow::bail!("the scene has no solids to voxelize");
    }
    let n = args.res as usize;
    let v = voxelize_scene(scene, n)?;
    let names: Vec<String> = scene.solids.iter().map(|s| s.name.clone()).collect();
    let header = nrrd_header(&v.voxels, &names);
    let bar = progress(&v, n);
    write_replacing(&args.out, |w| {
        write_u8_volume(w, &header, NrrdEncoding::Gzip, |k, buf| {
            v.voxels.fill_z_slice(k, buf);
            bar.inc(1);
        })
        .map(|_| ())
        .with_context(|| format!("{}: cannot write the NRRD", args.out.display()))
    })?;
    bar.finish_and_clear();
    print!("{}", volume_report(scene, &v, &args.out));
    Ok(())
}

fn progress(v: &Voxelization, n: usize) -> ProgressBar {
    if v.voxels.grid.cells() <= PROGRESS_CELLS || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template("writing slices {bar:40} {pos}/{len} {eta}") {
        bar.set_style(style);
    }
    bar
}

/// The table of volumes: per solid from the mesh (divergence theorem), the thickness
/// integral and the voxel count; then the voxels per label.
pub fn volume_report(scene: &Scene, v: &Voxelization, out: &Path) -> String {
    let g = v.voxels.grid;
    let [nx, ny, nz] = g.dims;
    let mut s = format!(
        "{}: {nx}×{ny}×{nz} voxels of {:.4e} × {:.4e} × {:.4e} prism units, origin (voxel centre) ({:.6}, {:.6}, {:.6}), gzip\n",
        out.display(),
        g.spacing.x,
        g.spacing.y,
        g.spacing.z,
        g.min.x + g.spacing.x * 0.5,
        g.min.y + g.spacing.y * 0.5,
        g.min.z + g.spacing.z * 0.5,
    );
    s += &format!(
        "volumes, prism units³ (mesh at chordal error {:.2e}):\n",
        v.max_error
    );
    let names: Vec<String> = scene
        .solids
        .iter()
        .map(|s| super::classify::printable(&s.name))
        .collect();
    // As wide as the longest name, so that every row keeps the header's columns.
    let w = names.iter().map(|n| n.chars().count()).fold(24, usize::max);
    s += &format!(
        "  {:<w$} {:<8} {:>14} {:>14} {:>14} {:>12}\n",
        "solid", "group", "mesh", "thickness", "voxels", "count"
    );
    for (k, solid) in scene.solids.iter().enumerate() {
        let count = v.voxels.solid_voxels(k);
        let group = match solid.group {
            Group::Pattern => "pattern",
            Group::Samples => "samples",
        };
        s += &format!(
            "  {:<w$} {:<8} {:>14.6e} {:>14.6e} {:>14.6e} {:>12}\n",
            names[k],
            group,
            v.mesh_volumes[k],
            // + 0.0: no "-0" where a coarse grid's columns miss the solid.
            v.columns.union_volume(&[k]) + 0.0,
            count as f64 * g.cell_volume(),
            count
        );
    }
    let c = v.voxels.label_counts();
    s += &format!(
        "labels: 0 empty {}, 1 pattern {}, 2 samples {}, 3 both {}\n",
        c[0], c[1], c[2], c[3]
    );
    s
}
