//! Classification of sample points against pattern solids (DESIGN.md §8): inside or outside,
//! and the signed distance to the pattern's surface.
//!
//! The inside test is the exact winding number of a fine tessellation
//! ([`CLASSIFY_MAX_ERROR`]); the distance is the exact point–triangle distance to that mesh.
//! Mesh and true surface can disagree only within the mesh's chordal error of the surface, so
//! a point that close to the mesh is decided by the exact solid ([`Surface::contains`]) instead:
//! the verdict always agrees with the true surface, and says which test made it.

use std::sync::Arc;

use glam::DVec3;
use rayon::prelude::*;

use super::bvh::TriangleBvh;
use super::winding::{locate, Location};
use crate::scene::Scene;
use crate::solid::{Surface, Tessellation};
use crate::style::Group;

/// Chordal error (prism units) of the tessellation classification runs on.
pub const CLASSIFY_MAX_ERROR: f64 = 1e-4;

/// One sample to classify: its line in the input file, its text columns and its prism xyz.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    pub line: u64,
    /// One entry per [`ClassifyInput::headers`].
    pub text: Vec<String>,
    pub position: DVec3,
}

/// The samples of one input file, independent of the reader's types.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClassifyInput {
    /// Where the rows came from (a file name), for the `set` column when there are several.
    pub name: String,
    /// Names of the text columns.
    pub headers: Vec<String>,
    pub rows: Vec<SampleRow>,
}

/// Which test decided a verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecidedBy {
    /// The exact winding number of the fine mesh.
    Mesh,
    /// The point lies within the chordal-error band of the mesh: the exact solid decided.
    Surface,
}

/// Inside or outside one pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Inside the closed solid (a point on the surface counts as inside).
    pub inside: bool,
    /// Distance to the pattern's fine mesh in prism units, negative inside. Its magnitude is
    /// within the mesh's chordal error of the distance to the true surface.
    pub distance: f64,
    pub decided_by: DecidedBy,
}

/// A pattern solid made ready for classification.
pub struct PatternIndex {
    pub name: String,
    surface: Arc<dyn Surface>,
    bvh: TriangleBvh,
    /// Measured chordal error of the mesh (prism units).
    pub chordal_error: f64,
    /// Volume of the mesh by the divergence theorem (prism units³).
    pub mesh_volume: f64,
}

impl PatternIndex {
    pub fn new(name: impl Into<String>, surface: Arc<dyn Surface>, tess: &Tessellation) -> Self {
        PatternIndex {
            name: name.into(),
            surface,
            bvh: TriangleBvh::new(&tess.mesh),
            chordal_error: tess.chordal_error,
            mesh_volume: tess.mesh.volume(),
        }
    }

    /// Every solid of the pattern group in `scene`, at [`CLASSIFY_MAX_ERROR`], with its index
    /// in `scene.solids`.
    pub fn from_scene(scene: &Scene) -> Vec<(usize, PatternIndex)> {
        scene
            .solids
            .iter()
            .enumerate()
            .filter(|(_, s)| s.group == Group::Pattern)
            .map(|(k, s)| {
                let tess = s.levels.for_error(CLASSIFY_MAX_ERROR);
                (k, PatternIndex::new(&s.name, s.surface().clone(), &tess))
            })
            .collect()
    }

    /// Half-width of the band around the mesh where the exact solid decides: the surface lies
    /// within the chordal error of the mesh; twice that leaves room for the error's own
    /// measurement.
    pub fn band(&self) -> f64 {
        2.0 * self.chordal_error
    }

    /// Inside or outside, and the signed distance.
    pub fn classify(&self, p: DVec3) -> Verdict {
        let d = self.bvh.distance(p);
        let (inside, decided_by) = if d == 0.0 {
            // On the mesh: the closed solid holds its surface.
            (true, DecidedBy::Mesh)
        } else if d <= self.band() && self.chordal_error > 0.0 {
            (self.surface.contains(p), DecidedBy::Surface)
        } else {
            match locate(&self.bvh, p) {
                Location::Inside | Location::Boundary => (true, DecidedBy::Mesh),
                Location::Outside => (false, DecidedBy::Mesh),
            }
        };
        Verdict {
            inside,
            distance: if inside { -d } else { d },
            decided_by,
        }
    }
}

/// Verdicts of every row of every input against every pattern:
/// `result[set][row][pattern]`. Rows are classified in parallel; the result does not depend on
/// the thread count.
pub fn classify_inputs(
    patterns: &[PatternIndex],
    inputs: &[ClassifyInput],
) -> Vec<Vec<Vec<Verdict>>> {
    inputs
        .iter()
        .map(|input| {
            input
                .rows
                .par_iter()
                .map(|row| patterns.iter().map(|p| p.classify(row.position)).collect())
                .collect()
        })
        .collect()
}

/// Column-name slugs of `names`: lower-cased, every run of characters other than ASCII
/// letters and digits turned into one `_` (none at either end), and made unique by `_2`, `_3`, … in order (an empty name is `pattern`).
/// `taken` lists names already used by other columns, which the slugs avoid too.
pub fn slugs<'a>(names: impl IntoIterator<Item = &'a str>, taken: &[String]) -> Vec<String> {
    let mut used: Vec<String> = taken.to_vec();
    names
        .into_iter()
        .map(|name| {
            let mut base = name
                .split(|c: char| !c.is_ascii_alphanumeric())
                .filter(|w| !w.is_empty())
                .collect::<Vec<_>>()
                .join("_")
                .to_ascii_lowercase();
            if base.is_empty() {
                base = "pattern".into();
            }
            let slug = unique(&base, &used);
            used.push(slug.clone());
            slug
        })
        .collect()
}

/// `base`, or `base_2`, `base_3`, … — the first not in `used`.
pub fn unique(base: &str, used: &[String]) -> String {
    if !used.iter().any(|u| u == base) {
        return base.to_owned();
    }
    (2..)
        .map(|k| format!("{base}_{k}"))
        .find(|c| !used.iter().any(|u| u == c))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_lower_case_and_unique() {
        let names = [
            "Norilsk Trend",
            "norilsk-trend",
            "",
            "Fe³⁺ rich",
            "x",
            " trend (90 %)",
        ];
        let taken = vec!["x".to_string(), "norilsk_trend_2".to_string()];
        assert_eq!(
            slugs(names, &taken),
            [
                "norilsk_trend",
                "norilsk_trend_3",
                "pattern",
                "fe_rich",
                "x_2",
                "trend_90"
            ]
        );
    }
}
