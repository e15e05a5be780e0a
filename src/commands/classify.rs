//! `prismview classify [SCENE] [--out FILE.csv] [--summary FILE.json]` (DESIGN.md §8): a CSV
//! row per sample saying whether it lies inside each pattern and how far from its surface, and
//! a summary (fraction inside, volumes, overlap, IoU) in words on stderr and as JSON.
//!
//! The CSV's columns are [`crate::analysis::classified`]'s (the terminal view's `c` writes the
//! same bytes); the summary lists the skipped rows too.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use rayon::prelude::*;

use super::{ReportTarget, UsageError};
use crate::analysis::classified::ClassifiedCsv;
use crate::analysis::classify::{
    classify_inputs, volume_error, volume_level, PatternIndex, Verdict, CLASSIFY_MAX_ERROR,
};
use crate::analysis::summary::{
    summarize, ClassifySummary, PatternCounts, SolidVolume, INTEGRATION_RES,
};
use crate::analysis::voxel::{scene_bounds, scene_columns};
use crate::analysis::{ClassifyInput, ColumnGrid};
use crate::io::output::{same_file, StagedFile};
use crate::scene::Scene;
use crate::solid::Level;
use crate::style::Group;

/// Options of `classify`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClassifyArgs {
    /// Where to write the CSV (stdout when `None`).
    pub out: Option<PathBuf>,
    /// Where to write the summary as JSON (standard output needs `out` for the rows).
    pub summary: Option<ReportTarget>,
}

/// `s` safe to print on a terminal, on one line ([`crate::text::sanitize`]).
pub fn printable(s: &str) -> String {
    crate::text::sanitize(s, usize::MAX)
}

/// Bad usage of the outputs, found before anything is read: `--summary -` without `--out`
/// (standard output carries the rows), or `--out` and `--summary` naming one file.
pub fn check_outputs(out: Option<&Path>, summary: Option<&ReportTarget>) -> Result<(), UsageError> {
    match (out, summary) {
        (None, Some(ReportTarget::Stdout)) => Err(UsageError(
            "classify: --summary - needs --out FILE.csv (standard output carries the rows)".into(),
        )),
        (Some(out), Some(ReportTarget::File(summary))) if same_file(out, summary) => {
            Err(UsageError(format!(
                "classify: --out and --summary are the same file {}",
                out.display()
            )))
        }
        _ => Ok(()),
    }
}

/// Runs the command on the samples of `inputs` against the pattern solids of `scene`.
pub fn run(args: &ClassifyArgs, scene: &Scene, inputs: &[ClassifyInput]) -> anyhow::Result<()> {
    let indexed = PatternIndex::from_scene(scene);
    if indexed.is_empty() {
        return Err(UsageError(
            "classify needs a pattern to classify against (--pattern or --mesh)".into(),
        )
        .into());
    }
    if inputs.iter().all(|i| i.rows.is_empty()) {
        return Err(UsageError("classify needs samples to classify (--samples)".into()).into());
    }
    check_outputs(args.out.as_deref(), args.summary.as_ref())?;
    let summary_file = match &args.summary {
        Some(ReportTarget::File(path)) => Some(path),
        _ => None,
    };
    let summary_to_stdout = args.summary == Some(ReportTarget::Stdout);
    // Created before the work, so an unwritable path fails at once; renamed into place only
    // once everything is written.
    let mut csv_file = args.out.as_deref().map(StagedFile::create).transpose()?;
    let mut summary_staged = summary_file.map(|p| StagedFile::create(p)).transpose()?;
    let (solid_ids, patterns): (Vec<usize>, Vec<PatternIndex>) = indexed.into_iter().unzip();
    let verdicts = classify_inputs(&patterns, inputs);
    let table = ClassifiedCsv::new(patterns.iter().map(|p| p.name.as_str()), inputs);
    match &mut csv_file {
        Some(f) => {
            let shown = f.path().display().to_string();
            table
                .write(f.writer(), inputs, &verdicts)
                .with_context(|| format!("{shown}: cannot write the CSV"))?;
        }
        None => {
            let stdout = std::io::stdout();
            table
                .write(stdout.lock(), inputs, &verdicts)
                .context("standard output: cannot write the CSV")?;
        }
    }
    let summary = summary(
        scene,
        &patterns,
        &solid_ids,
        &table.slugs,
        inputs,
        &verdicts,
    );
    let json = serde_json::to_string_pretty(&summary).context("summary to JSON")?;
    if let Some(f) = &mut summary_staged {
        let shown = f.path().display().to_string();
        writeln!(f.writer(), "{json}")
            .with_context(|| format!("{shown}: cannot write the summary"))?;
    }
    csv_file.map(StagedFile::commit).transpose()?;
    summary_staged.map(StagedFile::commit).transpose()?;
    crate::text::eprintln(format_args!(
        "{}",
        in_words(&summary).trim_end_matches('\n')
    ));
    if summary_to_stdout {
        writeln!(std::io::stdout().lock(), "{json}")
            .context("standard output: cannot write the summary")?;
    }
    Ok(())
}

/// Integrates the overlaps at [`INTEGRATION_RES`] and half that, and builds the summary.
fn summary(
    scene: &Scene,
    patterns: &[PatternIndex],
    solid_ids: &[usize],
    slugs: &[String],
    inputs: &[ClassifyInput],
    verdicts: &[Vec<Vec<Verdict>>],
) -> ClassifySummary {
    let bounds = scene_bounds(scene);
    // Patterns at the level they were classified at; sample solids (seconds to tessellate
    // finely) at the level their volume needs, each with its volume's error; the volumes
    // those of the meshes clipped to the scene's region.
    let pattern_level = Level::for_error(CLASSIFY_MAX_ERROR);
    let region = scene.clip.as_ref();
    let (levels, errors): (Vec<Level>, Vec<f64>) = scene
        .solids
        .par_iter()
        .map(|s| match s.group {
            Group::Pattern => (
                pattern_level,
                volume_error(&s.levels, pattern_level, region),
            ),
            Group::Samples => volume_level(&s.levels, region),
        })
        .unzip();
    let (fine, volumes) =
        scene_columns(scene, ColumnGrid::around(bounds, INTEGRATION_RES), &levels);
    let (coarse, _) = scene_columns(
        scene,
        ColumnGrid::around(bounds, INTEGRATION_RES / 2),
        &levels,
    );
    let counts: Vec<PatternCounts> = patterns
        .iter()
        .zip(solid_ids)
        .zip(slugs)
        .map(|((p, &solid), slug)| PatternCounts {
            solid: SolidVolume {
                solid,
                name: p.name.clone(),
                volume_mesh: volumes[solid],
                volume_mesh_error: errors[solid],
            },
            slug: slug.clone(),
            chordal_error: p.chordal_error,
        })
        .collect();
    let samples: Vec<SolidVolume> = scene
        .solids
        .iter()
        .enumerate()
        .filter(|(_, s)| s.group == Group::Samples)
        .map(|(k, s)| SolidVolume {
            solid: k,
            name: s.name.clone(),
            volume_mesh: volumes[k],
            volume_mesh_error: errors[k],
        })
        .collect();
    summarize(&counts, &samples, inputs, verdicts, &fine, &coarse)
}

/// The summary as sentences, one block per pattern.
pub fn in_words(s: &ClassifySummary) -> String {
    let n = s.integration_res;
    let mut out = String::new();
    for p in &s.patterns {
        out += &format!(
            "pattern \"{}\" (inside_{}): {} of {} samples inside ({:.1} %)",
            printable(&p.pattern),
            p.slug,
            p.inside,
            p.samples,
            100.0 * p.fraction_inside
        );
        if p.decided_by_surface > 0 {
            out += &format!(
                "; {} within {:.1e} of its mesh, decided on the exact surface",
                p.decided_by_surface,
                2.0 * p.chordal_error
            );
        }
        out += &format!(
            "\n  volume {} ± {:.1e} (mesh), {} ± {:.1e} (thickness integral, {n}² columns)\n",
            volume(p.volume_mesh),
            p.volume_mesh_error,
            volume(p.volume_integrated.value),
            p.volume_integrated.error_estimate
        );
        for o in &p.overlaps {
            out += &format!(
                "  with samples \"{}\": volume {} ± {:.1e} (mesh); overlap {} ± {:.1e}; IoU {:.4} ± {:.1e}\n",
                printable(&o.samples_solid),
                volume(o.samples_volume_mesh),
                o.samples_volume_mesh_error,
                volume(o.overlap.value),
                o.overlap.error_estimate,
                o.iou.value,
                o.iou.error_estimate
            );
        }
    }
    out
}

/// A volume (cubic prism units) for people: six decimals in the range a prism's solids have,
/// scientific notation outside it (a mesh in other units), and no "-0".
fn volume(v: f64) -> String {
    if v == 0.0 || (1e-4..1e4).contains(&v.abs()) {
        format!("{:.6}", v + 0.0)
    } else {
        format!("{v:.4e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volumes_read_well_at_any_size() {
        assert_eq!(volume(0.033496), "0.033496");
        assert_eq!(volume(-0.0), "0.000000");
        assert_eq!(volume(3.2e-31), "3.2000e-31");
        assert_eq!(volume(-2.5e-7), "-2.5000e-7");
        assert_eq!(volume(4.2e90), "4.2000e90");
    }
}
