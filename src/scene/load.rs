//! Building a [`Scene`] from files (the SCENE arguments of DESIGN.md §10), or the embedded demo
//! scene when none is given.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use glam::DVec3;
use rayon::prelude::*;

use super::{Group, SampleMark, Scene, SceneSolid, SolidKind};
use crate::composition::csv::workbook::is_workbook;
use crate::composition::{read_samples, read_samples_str, ReadOptions, SampleRow, SampleTable};
use crate::io::{obj, ply, NamedMesh};
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::pattern::file::{PatternMeta, Warning};
use crate::solid::samples::{SampleSolid, SampleSolidOptions};
use crate::solid::{MeshSolid, PatternSolid, Surface, UnbuiltSolid};
use crate::style::{default_color, Marker};

/// The demo pattern: fitted from real analyses (see its header for the source).
pub const DEMO_PATTERN: &str = include_str!("../../data/demo-pattern.toml");
/// The demo samples: synthetic (data/make-demo-samples.py says how they were made).
pub const DEMO_SAMPLES: &str = include_str!("../../data/demo-samples.csv");

/// What to load. All empty: the embedded demo scene.
#[derive(Debug, Clone, Default)]
pub struct SceneSource {
    pub patterns: Vec<PathBuf>,
    pub samples: Vec<PathBuf>,
    pub meshes: Vec<PathBuf>,
    pub sample_solid: SampleSolidOptions,
    pub read: ReadOptions,
    /// Use the solids whole (`--no-clip`) instead of clipped to the prism ([`Scene::clip`]).
    pub no_clip: bool,
}

impl SceneSource {
    pub fn is_demo(&self) -> bool {
        self.patterns.is_empty() && self.samples.is_empty() && self.meshes.is_empty()
    }
}

/// A scene and the tables its sample solids came from (classification writes their rows back).
///
/// # Guarantees
/// `scene.samples` begin with the rows of `sample_tables`, table after table in row order
/// (mark k is row k of the tables counted together); from files there are no other marks, a
/// scene made in code ([`From<Scene>`]) may have marks and no tables.
pub struct LoadedScene {
    pub scene: Scene,
    /// One per sample file, in the order given; `SampleMark::solid` indexes `scene.solids`.
    pub sample_tables: Vec<SampleTable>,
    /// The sample solids, one per sample file in the same order, each with its index in
    /// `scene.solids` (for their own figures, [`SampleSolid::figures`]); none from
    /// [`load_deferred`], which leaves them to build.
    pub sample_solids: Vec<(usize, Arc<SampleSolid>)>,
    /// Things worth telling the user that did not stop the load (skipped rows, points
    /// outside the prism), each naming its file.
    pub warnings: Vec<String>,
}

impl From<Scene> for LoadedScene {
    /// A scene made in code: no tables (its marks come from no file), no warnings.
    fn from(scene: Scene) -> LoadedScene {
        LoadedScene {
            scene,
            sample_tables: Vec::new(),
            sample_solids: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

/// Loads every file of `source` (or the demo scene). Errors name the file, and the line and
/// column where there is one.
pub fn load(source: &SceneSource) -> anyhow::Result<LoadedScene> {
    Ok(load_with(source, true)?.0)
}

/// A sample solid that [`load_deferred`] left to build: the index of its stand-in in the
/// scene's solids and what it is built from.
pub struct PendingSampleSolid {
    /// Index into `scene.solids` of its [`UnbuiltSolid`].
    pub solid: usize,
    /// The sample file, as messages name it.
    pub source: String,
    points: Vec<DVec3>,
    options: SampleSolidOptions,
}

impl PendingSampleSolid {
    /// Builds the solid (the slow part of a load: a tenth of a second for a few hundred
    /// samples); the error names the file.
    pub fn build(&self) -> anyhow::Result<Arc<SampleSolid>> {
        build_sample_solid(&self.source, &self.points, &self.options)
    }

    /// Points that the solid to be built lies among: each sample moved its reach R (the
    /// [`SampleSolid::reach`]) along each axis, for framing
    /// a view before the solid is there (it lies within R of its samples).
    pub fn reach_points(&self) -> Vec<DVec3> {
        let r = SampleSolid::reach(&self.points, &self.options);
        self.points
            .iter()
            .flat_map(|&p| [DVec3::X, DVec3::Y, DVec3::Z].map(|a| [p + a * r, p - a * r]))
            .flatten()
            .collect()
    }
}

/// As [`load`], but each sample solid is left to build: the scene holds an
/// [`UnbuiltSolid`] in its place (with its name, colour and marks, so styling and the
/// samples' marks work at once) and the list says what to build. The terminal view shows
/// the patterns and the samples' marks while it builds them.
pub fn load_deferred(
    source: &SceneSource,
) -> anyhow::Result<(LoadedScene, Vec<PendingSampleSolid>)> {
    load_with(source, false)
}

/// [`load`], building each sample solid now (`build_now`) or leaving it to build: the scene
/// and what is left (nothing when built now).
///
/// The files are read, and the sample solids built, side by side (a pattern's fit beside a
/// sample solid's), then added in the order given; the first error in that order is the one
/// returned.
fn load_with(
    source: &SceneSource,
    build_now: bool,
) -> anyhow::Result<(LoadedScene, Vec<PendingSampleSolid>)> {
    let mut loaded = LoadedScene::empty(source);
    let opts = &source.sample_solid;
    let mut to_build = Vec::new();
    if source.is_demo() {
        // The demo's surface stays inside the prism (its fitted net does not), so there is
        // nothing to warn about; and the user did not write that file.
        let (solid, meta, _no_warnings) =
            PatternSolid::from_toml_str("demo-pattern.toml", DEMO_PATTERN)?;
        loaded.add_pattern(solid, meta, Vec::new());
        let table = read_samples_str("demo-samples.csv", DEMO_SAMPLES, &source.read)?;
        let solid = built_now(&table, opts, build_now)?;
        loaded.add_samples(table, solid, opts, &mut to_build);
    } else {
        // `--sheet` names a sheet of each spreadsheet among the sample files; text files
        // beside one ignore it (alone, they refuse it).
        let any_workbook = source.samples.iter().any(|p| is_workbook(p));
        let (patterns, samples) = rayon::join(
            || {
                source
                    .patterns
                    .par_iter()
                    .map(|path| PatternSolid::from_toml_file(path))
                    .collect::<Vec<_>>()
            },
            || {
                source
                    .samples
                    .par_iter()
                    .map(|path| {
                        let mut read = source.read.clone();
                        if any_workbook && !is_workbook(path) {
                            read.sheet = None;
                        }
                        let table = read_samples(path, &read)?;
                        let solid = built_now(&table, opts, build_now)?;
                        anyhow::Ok((table, solid))
                    })
                    .collect::<Vec<_>>()
            },
        );
        for pattern in patterns {
            let (solid, meta, warnings) = pattern?;
            loaded.add_pattern(solid, meta, warnings);
        }
        for path in &source.meshes {
            for named in read_mesh_file(path)? {
                loaded.add_mesh(path, named)?;
            }
        }
        for read in samples {
            let (table, solid) = read?;
            loaded.add_samples(table, solid, opts, &mut to_build);
        }
    }
    loaded.classify_marks();
    Ok((loaded, to_build))
}

/// The sample solid of `table`, when it is to be built now (`build`); `None` otherwise.
fn built_now(
    table: &SampleTable,
    opts: &SampleSolidOptions,
    build: bool,
) -> anyhow::Result<Option<Arc<SampleSolid>>> {
    build
        .then(|| build_sample_solid(&table.source, &points_of(table), opts))
        .transpose()
}

/// The prism points of a table's rows.
fn points_of(table: &SampleTable) -> Vec<DVec3> {
    table.rows.iter().map(|r| r.prism).collect()
}

/// What a file holds, by its extension: `.toml` a pattern, `.ply` or `.obj` a mesh, anything
/// else a sample file (the reader decides whether it can read it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    Pattern,
    Mesh,
    Samples,
}

impl FileKind {
    pub fn of(path: &Path) -> FileKind {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("toml") => FileKind::Pattern,
            Some("ply" | "obj") => FileKind::Mesh,
            _ => FileKind::Samples,
        }
    }

    /// What it is called in messages.
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Pattern => "pattern",
            FileKind::Mesh => "mesh",
            FileKind::Samples => "sample set",
        }
    }
}

/// Loads one file as [`FileKind::of`] says, with `source`'s options for sample solids and the
/// reader (its file lists are not used). The sample marks are not classified: that needs the
/// patterns of the scene the result joins (see [`LoadedScene::append`]).
pub fn load_file(path: &Path, source: &SceneSource) -> anyhow::Result<LoadedScene> {
    let mut loaded = LoadedScene::empty(source);
    match FileKind::of(path) {
        FileKind::Pattern => {
            let (solid, meta, warnings) = PatternSolid::from_toml_file(path)?;
            loaded.add_pattern(solid, meta, warnings);
        }
        FileKind::Mesh => {
            for named in read_mesh_file(path)? {
                loaded.add_mesh(path, named)?;
            }
        }
        FileKind::Samples => {
            let table = read_samples(path, &source.read)?;
            let solid = built_now(&table, &source.sample_solid, true)?;
            loaded.add_samples(table, solid, &source.sample_solid, &mut Vec::new());
        }
    }
    Ok(loaded)
}

/// Reads a PLY or OBJ file, chosen by its extension.
pub fn read_mesh_file(path: &Path) -> anyhow::Result<Vec<NamedMesh>> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    Ok(match ext.as_deref() {
        Some("obj") => obj::read_obj(path)?,
        Some("ply") => ply::read_ply(path)?,
        _ => anyhow::bail!("{}: a mesh file must end in .ply or .obj", path.display()),
    })
}

impl LoadedScene {
    /// Nothing loaded yet, clipped as `source` says.
    fn empty(source: &SceneSource) -> LoadedScene {
        LoadedScene {
            scene: Scene {
                clip: (!source.no_clip).then(ConvexPolyhedron::clip_region),
                ..Scene::default()
            },
            sample_tables: Vec::new(),
            sample_solids: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// Adds `s` with the next colour of its group's palette (and, for a sample solid, the next
    /// marker shape); returns its index.
    fn push_styled(&mut self, mut s: SceneSolid) -> usize {
        let solids = &self.scene.solids;
        let nth = solids.iter().filter(|t| t.group == s.group).count();
        s.color = default_color(s.group, nth);
        let sets = solids
            .iter()
            .filter(|t| t.kind == SolidKind::Samples)
            .count();
        if s.kind == SolidKind::Samples {
            s.marker = Marker::for_set(sets);
        }
        self.scene.solids.push(s);
        self.scene.solids.len() - 1
    }

    /// Adds the solids, marks, tables and warnings of `other` after this scene's (its marks'
    /// solid indices moved along). Each solid takes the next colour and marker shape of this
    /// scene's palette, as if it had been loaded with it, unless its file stated a colour. Marks
    /// keep their classification, which the patterns of `other` may have made stale.
    pub fn append(&mut self, other: LoadedScene) {
        let offset = self.scene.solids.len();
        let mut seen: Vec<Group> = Vec::new();
        for s in other.scene.solids {
            let nth = seen.iter().filter(|&&g| g == s.group).count();
            seen.push(s.group);
            let stated = (s.color != default_color(s.group, nth)).then_some(s.color);
            let k = self.push_styled(s);
            if let Some(c) = stated {
                self.scene.solids[k].color = c;
            }
        }
        self.scene
            .samples
            .extend(other.scene.samples.into_iter().map(|mut m| {
                m.solid = m.solid.map(|k| k + offset);
                m
            }));
        self.sample_tables.extend(other.sample_tables);
        self.sample_solids.extend(
            other
                .sample_solids
                .into_iter()
                .map(|(k, solid)| (k + offset, solid)),
        );
        self.warnings.extend(other.warnings);
    }

    fn add_pattern(&mut self, solid: PatternSolid, meta: PatternMeta, warnings: Vec<Warning>) {
        self.warnings
            .extend(warnings.iter().map(Warning::to_string));
        let s = SceneSolid::new(meta.name, SolidKind::Pattern, Arc::new(solid));
        let k = self.push_styled(s);
        let s = &mut self.scene.solids[k];
        if let Some(c) = meta.color {
            s.color = c;
        }
        if let Some(d) = meta.density {
            s.density = d;
        }
    }

    fn add_mesh(&mut self, path: &Path, (name, kind, mesh): NamedMesh) -> anyhow::Result<()> {
        let solid = MeshSolid::new(mesh).with_context(|| {
            format!(
                "{}: solid `{name}` is not a closed, outward mesh",
                path.display()
            )
        })?;
        let name = if name.is_empty() {
            path.file_stem()
                .map_or("mesh".into(), |s| s.to_string_lossy().into_owned())
        } else {
            name
        };
        self.push_styled(SceneSolid::new(name, kind, Arc::new(solid)));
        Ok(())
    }

    /// Adds a sample file's marks and its solid: `built`, or (`None`) a stand-in, with what to
    /// build in its place added to `to_build`.
    fn add_samples(
        &mut self,
        table: SampleTable,
        built: Option<Arc<SampleSolid>>,
        opts: &SampleSolidOptions,
        to_build: &mut Vec<PendingSampleSolid>,
    ) {
        for issue in &table.skipped {
            self.warnings
                .push(format!("{}", issue.in_file(&table.source)));
        }
        let name = Path::new(&table.source).file_stem().map_or_else(
            || table.source.clone(),
            |s| s.to_string_lossy().into_owned(),
        );
        let index = match built {
            Some(solid) => {
                let index =
                    self.push_styled(SceneSolid::new(name, SolidKind::Samples, solid.clone()));
                self.sample_solids.push((index, solid));
                index
            }
            None => {
                let unbuilt = Arc::new(UnbuiltSolid);
                let index = self.push_styled(SceneSolid::new(name, SolidKind::Samples, unbuilt));
                to_build.push(PendingSampleSolid {
                    solid: index,
                    source: table.source.clone(),
                    points: points_of(&table),
                    options: opts.clone(),
                });
                index
            }
        };
        let label_column = label_column(&table.text_headers, &table.rows);
        self.scene.samples.extend(table.rows.iter().map(|r| {
            SampleMark {
                position: r.prism,
                label: label_column
                    .and_then(|c| r.text.get(c).cloned())
                    .unwrap_or_else(|| format!("line {}", r.line)),
                solid: Some(index),
                inside_pattern: None,
            }
        }));
        self.sample_tables.push(table);
    }

    /// Decides each sample mark's inside/outside for its icon, against the exact patterns.
    fn classify_marks(&mut self) {
        let patterns: Vec<&Arc<dyn Surface>> = self
            .scene
            .solids
            .iter()
            .filter(|s| s.group == Group::Pattern)
            .map(|s| s.surface())
            .collect();
        if patterns.is_empty() {
            return;
        }
        for mark in &mut self.scene.samples {
            mark.inside_pattern = Some(patterns.iter().any(|p| p.contains(mark.position)));
        }
    }
}

/// The sample solid of the rows `points` of the file `source`.
fn build_sample_solid(
    source: &str,
    points: &[DVec3],
    opts: &SampleSolidOptions,
) -> anyhow::Result<Arc<SampleSolid>> {
    let solid = SampleSolid::build(points, opts)
        .with_context(|| format!("{source}: cannot build the sample solid"))?;
    Ok(Arc::new(solid))
}

/// The text column that best names a sample: one whose header is a name (`sample`, `name`,
/// `id`, `spot`, `analysis`, `label`, `grain`, `point` and the like, ignoring case, spaces and
/// punctuation), else the one of words (not all numbers, as a `Total` column is) that tells
/// the most rows apart (most distinct values; the first of equals), else the numbers that do.
/// A column whose rows all say the same names nothing.
pub fn label_column(headers: &[String], rows: &[SampleRow]) -> Option<usize> {
    const NAMES: [&str; 12] = [
        "sample",
        "samplename",
        "sampleid",
        "name",
        "id",
        "spot",
        "analysis",
        "analysisno",
        "label",
        "grain",
        "point",
        "comment",
    ];
    let distinct = |c: usize| {
        let mut values: Vec<&str> = rows
            .iter()
            .filter_map(|r| r.text.get(c).map(|t| t.trim()))
            .collect();
        values.sort_unstable();
        values.dedup();
        values.len()
    };
    let normalized = |h: &str| -> String {
        h.chars()
            .filter(|c| c.is_alphanumeric())
            .flat_map(char::to_lowercase)
            .collect()
    };
    let named = NAMES.iter().find_map(|n| {
        headers
            .iter()
            .position(|h| normalized(h) == *n)
            .filter(|&c| distinct(c) > 1)
    });
    let numbers = |c: usize| {
        rows.iter()
            .filter_map(|r| r.text.get(c).map(|t| t.trim()))
            .filter(|t| !t.is_empty())
            .all(|t| t.parse::<f64>().is_ok())
    };
    let most_distinct = |words: bool| {
        (0..headers.len())
            .filter(|&c| numbers(c) != words)
            .map(|c| (distinct(c), c))
            .filter(|&(d, _)| d > 1)
            // The most distinct; of equals, the first.
            .max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)))
            .map(|(_, c)| c)
    };
    named
        .or_else(|| most_distinct(true))
        .or_else(|| most_distinct(false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deferred_load_leaves_the_sample_solid_to_build_and_builds_the_same() {
        let source = SceneSource::default();
        let full = load(&source).unwrap();
        let (deferred, pending) = load_deferred(&source).unwrap();
        assert_eq!(pending.len(), 1);
        let k = pending[0].solid;
        assert_eq!(full.sample_solids[0].0, k);
        assert!(deferred.sample_solids.is_empty());
        // Names, styles and marks are there at once, so styling and the marks need no wait.
        for (a, b) in full.scene.solids.iter().zip(&deferred.scene.solids) {
            assert_eq!(
                (&a.name, a.kind, a.color, a.marker),
                (&b.name, b.kind, b.color, b.marker)
            );
        }
        assert_eq!(full.scene.samples, deferred.scene.samples);
        let unbuilt = deferred.scene.solids[k].surface();
        assert!(unbuilt.bounds().is_empty());
        assert!(unbuilt.tessellate(1e-3).mesh.triangles.is_empty());
        // Built later, it is the solid a full load builds, bit for bit.
        let built = pending[0].build().unwrap();
        let (a, b) = (
            full.sample_solids[0].1.tessellate(5e-3),
            built.tessellate(5e-3),
        );
        assert!(!a.mesh.triangles.is_empty());
        assert_eq!(a.mesh.positions, b.mesh.positions);
        assert_eq!(a.mesh.triangles, b.mesh.triangles);
        // The view framed before the build holds the solid's (within the coarse level's error).
        let held = deferred.scene.focus_holding(&pending[0].reach_points());
        let whole = full.scene.focus();
        let gap = (whole.centre - held.centre).length() + whole.radius - held.radius;
        assert!(gap <= 0.02, "the built solid's sphere pokes out by {gap}");
        assert_eq!(pending[0].reach_points().len(), 6 * 96);
    }

    #[test]
    fn the_demo_scene_loads_with_an_overlap_worth_seeing() {
        let loaded = load(&SceneSource::default()).unwrap();
        let kinds: Vec<_> = loaded.scene.solids.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [SolidKind::Pattern, SolidKind::Samples]);
        let marks = &loaded.scene.samples;
        assert_eq!(marks.len(), 96);
        let inside = marks
            .iter()
            .filter(|m| m.inside_pattern == Some(true))
            .count();
        // Group A sits in the trend, group B mostly outside it.
        assert!(
            inside > 20 && inside < 80,
            "{inside} of {} inside",
            marks.len()
        );
        assert!(marks[0].label.starts_with("DEMO-"));
    }

    #[test]
    fn labels_come_from_a_name_column_or_the_one_that_tells_rows_apart() {
        let table = |headers: &[&str], rows: &[&[&str]]| {
            (
                headers.iter().map(|h| h.to_string()).collect::<Vec<_>>(),
                rows.iter()
                    .enumerate()
                    .map(|(k, r)| SampleRow {
                        line: k as u64 + 2,
                        text: r.iter().map(|t| t.to_string()).collect(),
                        formula: None,
                        ratios: crate::composition::Ratios {
                            cr_num: 0.5,
                            fe3_num: 0.1,
                            fe2_num: 0.5,
                        },
                        cr_num_defined: true,
                        mg_num: 0.5,
                        prism: DVec3::ZERO,
                    })
                    .collect::<Vec<_>>(),
            )
        };
        let (h, r) = table(
            &[
                "Mineral",
                "Analysis Type",
                "Section",
                "Img. Ref. No.",
                "Total",
            ],
            &[
                &["spinel", "EDS", "UK35 89.2", "1", "99.1"],
                &["spinel", "EDS", "UK35 89.2", "3", "98.7"],
                &["spinel", "WDS", "OYG2", "11", "97.0"],
                &["spinel", "WDS", "OYG2-1213", "11", "99.9"],
            ],
        );
        assert_eq!(label_column(&h, &r), Some(2), "the most distinct words");
        let (h, r) = table(
            &["Img. Ref. No.", "Total"],
            &[&["1", "99.1"], &["1", "98.7"]],
        );
        assert_eq!(
            label_column(&h, &r),
            Some(1),
            "else the most distinct numbers"
        );
        let (h, r) = table(&["site", "Sample ID"], &[&["a", "S1"], &["b", "S1"]]);
        assert_eq!(
            label_column(&h, &r),
            Some(0),
            "a name column that names nothing"
        );
        let (h, r) = table(&["site", "Sample ID"], &[&["a", "S1"], &["a", "S2"]]);
        assert_eq!(label_column(&h, &r), Some(1));
        let (h, r) = table(&["Mineral"], &[&["spinel"], &["spinel"]]);
        assert_eq!(label_column(&h, &r), None);
    }
}
