//! `prismview classify [SCENE] [--out FILE.csv] [--summary FILE.json]` (DESIGN.md §8): a CSV
//! row per sample saying whether it lies inside each pattern and how far from its surface, and
//! a summary (fraction inside, volumes, overlap, IoU) in words on stderr and as JSON.
//!
//! CSV columns: `set` (only with several sample files), `line`, the text columns of the
//! inputs (the union, in order of first appearance; empty where a file lacks one), `x y z`
//! (prism units), then per pattern `inside_<slug>` (1 or 0) and `distance_<slug>` (prism units,
//! negative inside). Numbers are the shortest decimal that reads back to the same double.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use super::{ReportTarget, UsageError};
use crate::analysis::classify::{classify_inputs, slugs, unique, PatternIndex, Verdict};
use crate::analysis::summary::{
    summarize, ClassifySummary, PatternCounts, SolidVolume, INTEGRATION_RES,
};
use crate::analysis::voxel::{scene_bounds, scene_columns};
use crate::analysis::{ClassifyInput, ColumnGrid};
use crate::composition::csv::writer::push_record;
use crate::io::output::{same_file, StagedFile};
use crate::scene::Scene;
use crate::style::Group;

/// Options of `classify`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClassifyArgs {
    /// Where to write the CSV (stdout when `None`).
    pub out: Option<PathBuf>,
    /// Where to write the summary as JSON (standard output needs `out` for the rows).
    pub summary: Option<ReportTarget>,
}

/// `s` with control characters replaced, safe to print on a terminal.
pub fn printable(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect()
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
    let summary_file = match &args.summary {
        Some(ReportTarget::File(path)) => Some(path),
        _ => None,
    };
    let summary_to_stdout = args.summary == Some(ReportTarget::Stdout);
    if args.out.is_none() && summary_to_stdout {
        return Err(UsageError(
            "classify: --summary - needs --out FILE.csv (standard output carries the rows)".into(),
        )
        .into());
    }
    if let (Some(out), Some(summary)) = (&args.out, summary_file) {
        if same_file(out, summary) {
            return Err(UsageError(format!(
                "classify: --out and --summary are the same file {}",
                out.display()
            ))
            .into());
        }
    }
    // Created before the work, so an unwritable path fails at once; renamed into place only
    // once everything is written.
    let mut csv_file = args.out.as_deref().map(StagedFile::create).transpose()?;
    let mut summary_staged = summary_file.map(|p| StagedFile::create(p)).transpose()?;
    let (solid_ids, patterns): (Vec<usize>, Vec<PatternIndex>) = indexed.into_iter().unzip();
    let verdicts = classify_inputs(&patterns, inputs);
    let table = Table::new(&patterns, inputs);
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
    let summary = summary(scene, &patterns, &solid_ids, &table.slugs, &verdicts);
    let json = serde_json::to_string_pretty(&summary).context("summary to JSON")?;
    if let Some(f) = &mut summary_staged {
        let shown = f.path().display().to_string();
        writeln!(f.writer(), "{json}")
            .with_context(|| format!("{shown}: cannot write the summary"))?;
    }
    csv_file.map(StagedFile::commit).transpose()?;
    summary_staged.map(StagedFile::commit).transpose()?;
    eprint!("{}", in_words(&summary));
    if summary_to_stdout {
        writeln!(std::io::stdout().lock(), "{json}")
            .context("standard output: cannot write the summary")?;
    }
    Ok(())
}

/// The CSV layout: header names and where each input's text columns go.
struct Table {
    with_set: bool,
    text_headers: Vec<String>,
    /// Per input, the position in `text_headers` of each of its text columns.
    text_slots: Vec<Vec<usize>>,
    slugs: Vec<String>,
    header: Vec<String>,
}

impl Table {
    fn new(patterns: &[PatternIndex], inputs: &[ClassifyInput]) -> Table {
        let with_set = inputs.len() > 1;
        let mut text_headers: Vec<String> = Vec::new();
        let text_slots = inputs
            .iter()
            .map(|input| {
                input
                    .headers
                    .iter()
                    .map(|h| match text_headers.iter().position(|t| t == h) {
                        Some(k) => k,
                        None => {
                            text_headers.push(h.clone());
                            text_headers.len() - 1
                        }
                    })
                    .collect()
            })
            .collect();
        let mut header: Vec<String> = Vec::new();
        if with_set {
            header.push("set".into());
        }
        header.push("line".into());
        // Text columns keep their names unless they clash with a column of ours.
        let reserved = ["set", "line", "x", "y", "z"];
        for t in &text_headers {
            let name = if reserved.contains(&t.as_str())
                || t.starts_with("inside_")
                || t.starts_with("distance_")
            {
                format!("input_{t}")
            } else {
                t.clone()
            };
            header.push(unique(&name, &header));
        }
        header.extend(["x", "y", "z"].map(String::from));
        let taken: Vec<String> = header.clone();
        let slugs = slugs(patterns.iter().map(|p| p.name.as_str()), &taken);
        for s in &slugs {
            header.push(format!("inside_{s}"));
            header.push(format!("distance_{s}"));
        }
        Table {
            with_set,
            text_headers,
            text_slots,
            slugs,
            header,
        }
    }

    fn write(
        &self,
        mut w: impl Write,
        inputs: &[ClassifyInput],
        verdicts: &[Vec<Vec<Verdict>>],
    ) -> anyhow::Result<()> {
        let mut line = Vec::new();
        push_record(&mut line, &self.header);
        w.write_all(&line)?;
        let mut record: Vec<String> = Vec::with_capacity(self.header.len());
        for ((input, slots), rows) in inputs.iter().zip(&self.text_slots).zip(verdicts) {
            for (row, verdict) in input.rows.iter().zip(rows) {
                record.clear();
                if self.with_set {
                    record.push(input.name.clone());
                }
                record.push(row.line.to_string());
                let mut text = vec![String::new(); self.text_headers.len()];
                for (value, &slot) in row.text.iter().zip(slots) {
                    text[slot] = value.clone();
                }
                record.extend(text);
                let p = row.position;
                record.extend([p.x, p.y, p.z].map(|v| v.to_string()));
                for v in verdict {
                    record.push(if v.inside { "1" } else { "0" }.into());
                    record.push(v.distance.to_string());
                }
                line.clear();
                push_record(&mut line, &record);
                w.write_all(&line)?;
            }
        }
        w.flush()?;
        Ok(())
    }
}

/// Integrates the overlaps at [`INTEGRATION_RES`] and half that, and builds the summary.
fn summary(
    scene: &Scene,
    patterns: &[PatternIndex],
    solid_ids: &[usize],
    slugs: &[String],
    verdicts: &[Vec<Vec<Verdict>>],
) -> ClassifySummary {
    let bounds = scene_bounds(scene);
    let max_error = crate::analysis::classify::CLASSIFY_MAX_ERROR;
    let (fine, volumes) = scene_columns(
        scene,
        ColumnGrid::around(bounds, INTEGRATION_RES),
        max_error,
    );
    let (coarse, _) = scene_columns(
        scene,
        ColumnGrid::around(bounds, INTEGRATION_RES / 2),
        max_error,
    );
    let counts: Vec<PatternCounts> = patterns
        .iter()
        .zip(solid_ids)
        .zip(slugs)
        .map(|((p, &solid), slug)| PatternCounts {
            solid: SolidVolume {
                solid,
                name: p.name.clone(),
                volume_mesh: p.mesh_volume,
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
        })
        .collect();
    summarize(&counts, &samples, verdicts, &fine, &coarse)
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
            "\n  volume {} (mesh), {} ± {:.1e} (thickness integral, {n}² columns)\n",
            volume(p.volume_mesh),
            volume(p.volume_integrated.value),
            p.volume_integrated.error_estimate
        );
        for o in &p.overlaps {
            out += &format!(
                "  with samples \"{}\": volume {} (mesh); overlap {} ± {:.1e}; IoU {:.4} ± {:.1e}\n",
                printable(&o.samples_solid),
                volume(o.samples_volume_mesh),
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

/// The sample files of a loaded scene as classification inputs.
pub fn inputs_from_tables(tables: &[crate::composition::SampleTable]) -> Vec<ClassifyInput> {
    tables
        .iter()
        .map(|t| ClassifyInput {
            name: t.source.clone(),
            headers: t.text_headers.clone(),
            rows: t
                .rows
                .iter()
                .map(|r| crate::analysis::classify::SampleRow {
                    line: r.line,
                    text: r.text.clone(),
                    position: r.prism,
                })
                .collect(),
        })
        .collect()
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
