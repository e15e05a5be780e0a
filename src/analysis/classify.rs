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
use crate::composition::{Ratios, RowIssue};
use crate::scene::Scene;
use crate::solid::clip::{clipped_volume, ConvexPolyhedron};
use crate::solid::{Level, Surface, Tessellation, TessellationLevels};
use crate::style::Group;

/// Chordal error (prism units) of the tessellation classification runs on.
pub const CLASSIFY_MAX_ERROR: f64 = 1e-4;

/// The estimated error of a sample solid's mesh volume in classify's summary, at most this
/// fraction of the volume ([`volume_level`]).
pub const VOLUME_TOLERANCE: f64 = 1e-2;
/// The coarsest level [`volume_level`] takes.
const FIRST_VOLUME_LEVEL: u32 = 5;
/// Two levels' volume differences count as halving (the mesh converging at the rate of its
/// chordal error) when their ratio lies in this range.
const HALVING: std::ops::RangeInclusive<f64> = 1.5..=3.0;

/// The level a sample solid's volume inside `region` (the whole solid's without one; the
/// summary's integrals through it too) is taken at, and that volume's estimated error (prism
/// units³).
///
/// Each level halves the chordal error, and once the mesh resolves the solid the faceting's
/// volume error halves with it (a mesh of a curved surface cuts its bulges off in proportion
/// to the chordal error): the difference d_k = |V_k − V_{k−1}| is then about level k's own
/// error, and d_{k−1} about twice d_k. The level is the coarsest from level 5 where d_k is at
/// most [`VOLUME_TOLERANCE`] of the volume and d_{k−1}/d_k shows that halving; else
/// [`CLASSIFY_MAX_ERROR`]'s level. The error given is the larger of d_k and d_{k−1}/2. Levels
/// cost about twice the one before, so the search costs about twice the level it stops at.
pub fn volume_level(
    levels: &TessellationLevels,
    region: Option<&ConvexPolyhedron>,
) -> (Level, f64) {
    let last = Level::for_error(CLASSIFY_MAX_ERROR);
    let mut found = (last, f64::INFINITY);
    for level in Level::new(FIRST_VOLUME_LEVEL).up_to(last) {
        let (v, finer, coarser) = differences(levels, level, region);
        found = (level, finer.max(coarser / 2.0));
        let halving = finer == 0.0 || HALVING.contains(&(coarser / finer));
        if halving && finer <= VOLUME_TOLERANCE * v.abs() {
            break;
        }
    }
    found
}

/// The estimated error of the mesh volume inside `region` at `level` (prism units³), as
/// [`volume_level`] estimates it (∞ below level 2).
pub fn volume_error(
    levels: &TessellationLevels,
    level: Level,
    region: Option<&ConvexPolyhedron>,
) -> f64 {
    if level.index() < 2 {
        return f64::INFINITY;
    }
    let (_, finer, coarser) = differences(levels, level, region);
    finer.max(coarser / 2.0)
}

/// (V_k, d_k, d_{k−1}) of [`volume_level`] for `level` = k ≥ 2, the volumes inside `region`.
fn differences(
    levels: &TessellationLevels,
    level: Level,
    region: Option<&ConvexPolyhedron>,
) -> (f64, f64, f64) {
    let k = level.index();
    let v = [k - 2, k - 1, k].map(|k| clipped_volume(&levels.get(Level::new(k)).mesh, region));
    (v[2], (v[2] - v[1]).abs(), (v[1] - v[0]).abs())
}

/// One sample to classify: its line in the input file, its text columns, its ratios and its
/// prism xyz (`ratios.to_prism()`).
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    pub line: u64,
    /// One entry per [`ClassifyInput::headers`].
    pub text: Vec<String>,
    pub ratios: Ratios,
    /// False where Cr + Al = 0 (then Cr# is undefined and `ratios.cr_num` is 0).
    pub cr_num_defined: bool,
    pub position: DVec3,
}

impl SampleRow {
    /// A row at a prism point, with the ratios read back from it (for points given in prism
    /// coordinates rather than read from a file).
    pub fn at(line: u64, text: Vec<String>, position: DVec3) -> SampleRow {
        SampleRow {
            line,
            text,
            ratios: Ratios::from_prism(position),
            cr_num_defined: true,
            position,
        }
    }
}

/// The samples of one input file, independent of the reader's types.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClassifyInput {
    /// Where the rows came from (a file name), for the `set` column when there are several.
    pub name: String,
    /// Names of the text columns.
    pub headers: Vec<String>,
    pub rows: Vec<SampleRow>,
    /// The rows of the file that were skipped, in file order (the summary lists them).
    pub skipped: Vec<RowIssue>,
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
}

impl PatternIndex {
    pub fn new(name: impl Into<String>, surface: Arc<dyn Surface>, tess: &Tessellation) -> Self {
        PatternIndex {
            name: name.into(),
            surface,
            bvh: TriangleBvh::new(&tess.mesh),
            chordal_error: tess.chordal_error,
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
    fn a_volume_level_error_covers_the_volume_a_finer_mesh_converges_to() {
        let demo = crate::scene::load::load(&Default::default()).unwrap().scene;
        for s in &demo.solids {
            let (level, error) = volume_level(&s.levels, None);
            let v = |l: Level| s.levels.get(l).mesh.volume();
            // Two levels finer, extrapolated by the halving: within a fraction of the error.
            let fine = level.finer(2);
            let converged = v(fine) + (v(fine) - v(Level::new(fine.index() - 1)));
            let actual = (v(level) - converged).abs();
            assert!(error.is_finite() && error > 0.0, "{}: {error}", s.name);
            assert!(
                actual <= 1.5 * error,
                "{} level {level}: {actual} > {error}",
                s.name
            );
            assert!(error <= VOLUME_TOLERANCE * v(level), "{}", s.name);
        }
        // A mesh is the same at every level: no error, the coarsest level tried.
        let mesh = crate::solid::shapes::icosphere(2, DVec3::splat(0.5), 0.2);
        let solid = crate::solid::MeshSolid::new(mesh).unwrap();
        let levels = TessellationLevels::new(Arc::new(solid));
        assert_eq!(
            volume_level(&levels, Some(&ConvexPolyhedron::prism())),
            (Level::new(FIRST_VOLUME_LEVEL), 0.0)
        );
    }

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
