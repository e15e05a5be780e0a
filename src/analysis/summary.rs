//! The classification summary (DESIGN.md §8): per pattern the fraction of samples inside, the
//! volumes of each solid, and the overlap volume and IoU with each sample solid.
//!
//! Volumes come two ways: from the fine mesh (clipped to the scene's clip region, the prism,
//! and capped) by the divergence theorem, and from the thickness integral over the columns
//! down z (Σ length inside × column area, the columns cut to the same region). Overlaps can only come
//! from the integral. It is a midpoint rule over the columns; for smooth solids its error
//! shrinks faster than the column size h (the thickness goes to zero like √distance at a
//! silhouette, so the rim contributes O(h^1.5)), and the change from N/2 to N columns a side
//! is a conservative estimate of the error at N: each integrated figure carries that change.

use serde::Serialize;

use super::classify::{ClassifyInput, Verdict};
use super::voxel::columns::Columns;

/// Columns a side of the integration behind overlaps and IoU.
pub const INTEGRATION_RES: usize = 512;

/// A thickness-integrated figure with its error estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    /// |value at N − value at N/2| columns a side.
    pub error_estimate: f64,
}

impl Estimate {
    fn new(fine: f64, coarse: f64) -> Estimate {
        Estimate {
            value: fine,
            error_estimate: (fine - coarse).abs(),
        }
    }
}

/// One pattern against one sample solid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OverlapSummary {
    pub samples_solid: String,
    /// Volume of the sample solid's clipped mesh (divergence theorem), prism units³.
    pub samples_volume_mesh: f64,
    /// The estimated error of `samples_volume_mesh`, prism units³ (see
    /// [`crate::analysis::classify::volume_error`]); the integrals through the sample solid use
    /// the same mesh.
    pub samples_volume_mesh_error: f64,
    pub samples_volume_integrated: Estimate,
    /// Volume inside both solids.
    pub overlap: Estimate,
    /// Intersection over union, from the integrated volumes (1 for identical solids, 0 for
    /// disjoint ones).
    pub iou: Estimate,
}

/// One pattern against every sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatternSummary {
    pub pattern: String,
    /// Its column-name slug in the CSV.
    pub slug: String,
    pub samples: usize,
    pub inside: usize,
    /// `inside / samples` (0 without samples).
    pub fraction_inside: f64,
    /// Samples within the mesh's chordal-error band, decided by the exact surface.
    pub decided_by_surface: usize,
    /// Chordal error of the mesh behind the inside test and distances, prism units.
    pub chordal_error: f64,
    pub volume_mesh: f64,
    /// Its estimated error, prism units³.
    pub volume_mesh_error: f64,
    pub volume_integrated: Estimate,
    /// Against each sample solid of the scene.
    pub overlaps: Vec<OverlapSummary>,
}

/// A row of a sample file that was skipped, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkippedRow {
    /// The file, as messages name it.
    pub file: String,
    /// Physical 1-based line where the row starts (the header is line 1).
    pub line: u64,
    /// 1-based field number of the offending cell; `None` when no single field is to blame.
    pub field: Option<usize>,
    pub reason: String,
}

/// The whole summary, as written to `--summary`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassifySummary {
    /// Columns a side of the thickness integration (N; the error estimates compare N/2).
    pub integration_res: usize,
    pub patterns: Vec<PatternSummary>,
    /// Every row of the sample files that was skipped, file by file in file order.
    pub skipped: Vec<SkippedRow>,
}

/// A solid taking part in the summary: its index in the columns, name and (clipped) mesh
/// volume.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidVolume {
    pub solid: usize,
    pub name: String,
    pub volume_mesh: f64,
    /// Its estimated error, prism units³.
    pub volume_mesh_error: f64,
}

/// Pattern figures that do not depend on the columns.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternCounts {
    pub solid: SolidVolume,
    pub slug: String,
    pub chordal_error: f64,
}

/// Intersection over union of a and b from their volumes and overlap (0 when both are empty).
pub fn iou(a: f64, b: f64, overlap: f64) -> f64 {
    let union = a + b - overlap;
    if union > 0.0 {
        overlap / union
    } else {
        0.0
    }
}

/// Builds the summary of `inputs` (for their skipped rows). `verdicts[set][row][p]` as
/// [`super::classify::classify_inputs`] gives; `fine` and `coarse` are the same scene's
/// columns at N and N/2 a side.
pub fn summarize(
    patterns: &[PatternCounts],
    samples: &[SolidVolume],
    inputs: &[ClassifyInput],
    verdicts: &[Vec<Vec<Verdict>>],
    fine: &Columns,
    coarse: &Columns,
) -> ClassifySummary {
    let both = |f: &dyn Fn(&Columns) -> f64| Estimate::new(f(fine), f(coarse));
    let summaries = patterns
        .iter()
        .enumerate()
        .map(|(p, pat)| {
            let rows = verdicts.iter().flatten();
            let n = rows.clone().count();
            let inside = rows
                .clone()
                .filter(|r| r.get(p).is_some_and(|v| v.inside))
                .count();
            let by_surface = rows
                .filter(|r| {
                    r.get(p)
                        .is_some_and(|v| v.decided_by == super::classify::DecidedBy::Surface)
                })
                .count();
            let ps = pat.solid.solid;
            let overlaps = samples
                .iter()
                .map(|s| {
                    let ss = s.solid;
                    let volume = |c: &Columns| c.union_volume(&[ss]);
                    let overlap = |c: &Columns| c.overlap_volume(&[ps], &[ss]);
                    let iou_at =
                        |c: &Columns| iou(c.union_volume(&[ps]), c.union_volume(&[ss]), overlap(c));
                    OverlapSummary {
                        samples_solid: s.name.clone(),
                        samples_volume_mesh: s.volume_mesh,
                        samples_volume_mesh_error: s.volume_mesh_error,
                        samples_volume_integrated: both(&volume),
                        overlap: both(&overlap),
                        iou: both(&iou_at),
                    }
                })
                .collect();
            PatternSummary {
                pattern: pat.solid.name.clone(),
                slug: pat.slug.clone(),
                samples: n,
                inside,
                fraction_inside: if n > 0 { inside as f64 / n as f64 } else { 0.0 },
                decided_by_surface: by_surface,
                chordal_error: pat.chordal_error,
                volume_mesh: pat.solid.volume_mesh,
                volume_mesh_error: pat.solid.volume_mesh_error,
                volume_integrated: both(&|c: &Columns| c.union_volume(&[ps])),
                overlaps,
            }
        })
        .collect();
    let skipped = inputs
        .iter()
        .flat_map(|input| {
            input.skipped.iter().map(|issue| SkippedRow {
                file: input.name.clone(),
                line: issue.line,
                field: issue.column,
                reason: issue.reason.clone(),
            })
        })
        .collect();
    ClassifySummary {
        integration_res: fine.grid.dims[0],
        patterns: summaries,
        skipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_extremes() {
        assert_eq!(iou(2.0, 2.0, 2.0), 1.0);
        assert_eq!(iou(2.0, 3.0, 0.0), 0.0);
        assert_eq!(iou(0.0, 0.0, 0.0), 0.0);
        assert!((iou(1.0, 1.0, 0.5) - 1.0 / 3.0).abs() < 1e-15);
    }
}
