//! Building a [`Scene`] from files (the SCENE arguments of DESIGN.md §10), or the embedded demo
//! scene when none is given.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;

use super::{Group, Rgb, SampleMark, Scene, SceneSolid, SolidKind};
use crate::composition::{read_samples, read_samples_str, ReadOptions, SampleTable};
use crate::io::{obj, ply, NamedMesh};
use crate::solid::pattern::file::{PatternMeta, Warning};
use crate::solid::samples::{SampleSolid, SampleSolidOptions};
use crate::solid::{MeshSolid, PatternSolid, Surface};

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
}

impl SceneSource {
    pub fn is_demo(&self) -> bool {
        self.patterns.is_empty() && self.samples.is_empty() && self.meshes.is_empty()
    }
}

/// A scene and the tables its sample solids came from (classification writes their rows back).
pub struct LoadedScene {
    pub scene: Scene,
    /// One per sample file, in the order given; `SampleMark::solid` indexes `scene.solids`.
    pub sample_tables: Vec<SampleTable>,
    /// Things worth telling the user that did not stop the load (skipped rows, points
    /// outside the prism), each naming its file.
    pub warnings: Vec<String>,
}

/// Loads every file of `source` (or the demo scene). Errors name the file, and the line and
/// column where there is one.
pub fn load(source: &SceneSource) -> anyhow::Result<LoadedScene> {
    let mut loaded = LoadedScene {
        scene: Scene::default(),
        sample_tables: Vec::new(),
        warnings: Vec::new(),
    };
    if source.is_demo() {
        // The demo's fitted control net reaches 0.066 outside the prism (its surface does
        // not); the user did not write that file, so the warning would only be noise.
        let (solid, meta, _net_outside_prism) =
            PatternSolid::from_toml_str("demo-pattern.toml", DEMO_PATTERN)?;
        loaded.add_pattern(solid, meta, Vec::new());
        let table = read_samples_str("demo-samples.csv", DEMO_SAMPLES, &source.read)?;
        loaded.add_samples(table, &source.sample_solid)?;
    } else {
        for path in &source.patterns {
            let (solid, meta, warnings) = PatternSolid::from_toml_file(path)?;
            loaded.add_pattern(solid, meta, warnings);
        }
        for path in &source.meshes {
            for named in read_mesh_file(path)? {
                loaded.add_mesh(path, named)?;
            }
        }
        for path in &source.samples {
            let table = read_samples(path, &source.read)?;
            loaded.add_samples(table, &source.sample_solid)?;
        }
    }
    loaded.classify_marks();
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
    fn add_pattern(&mut self, solid: PatternSolid, meta: PatternMeta, warnings: Vec<Warning>) {
        self.warnings
            .extend(warnings.iter().map(Warning::to_string));
        let mut s = SceneSolid::new(meta.name, SolidKind::Pattern, Arc::new(solid));
        if let Some(c) = meta.color {
            s.color = c;
        }
        if let Some(d) = meta.density {
            s.density = d;
        }
        self.scene.solids.push(s);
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
        let mut s = SceneSolid::new(name, kind, Arc::new(solid));
        // Meshes of no stated kind alternate colours so two of them can be told apart.
        if kind == SolidKind::Mesh && self.scene.solids.len() % 2 == 1 {
            s.color = Rgb([0xe1, 0x4d, 0x5a]);
        }
        self.scene.solids.push(s);
        Ok(())
    }

    fn add_samples(&mut self, table: SampleTable, opts: &SampleSolidOptions) -> anyhow::Result<()> {
        for issue in &table.skipped {
            self.warnings
                .push(format!("{}", issue.in_file(&table.source)));
        }
        let points: Vec<_> = table.rows.iter().map(|r| r.prism).collect();
        if points.is_empty() {
            anyhow::bail!(no_usable_rows(&table));
        }
        let solid = SampleSolid::build(&points, opts)
            .with_context(|| format!("{}: cannot build the sample solid", table.source))?;
        let index = self.scene.solids.len();
        let name = Path::new(&table.source).file_stem().map_or_else(
            || table.source.clone(),
            |s| s.to_string_lossy().into_owned(),
        );
        self.scene
            .solids
            .push(SceneSolid::new(name, SolidKind::Samples, Arc::new(solid)));
        let label_column = label_column(&table.text_headers);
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
        Ok(())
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

/// How many skipped rows the error for a file without a usable row names.
const REASONS_SHOWN: usize = 3;

/// The error for a sample file none of whose rows is usable: the first
/// [`REASONS_SHOWN`] reasons (`FILE:LINE:FIELD: reason`), and how many more there are.
fn no_usable_rows(table: &SampleTable) -> String {
    let skipped = &table.skipped;
    if skipped.is_empty() {
        return format!("{}: no usable sample rows (no data rows)", table.source);
    }
    let mut message = format!(
        "{}: no usable sample rows, {} skipped:",
        table.source,
        skipped.len()
    );
    for issue in skipped.iter().take(REASONS_SHOWN) {
        message += &format!("\n  {}", issue.in_file(&table.source));
    }
    if skipped.len() > REASONS_SHOWN {
        message += &format!("\n  … and {} more", skipped.len() - REASONS_SHOWN);
    }
    message
}

/// The text column that best names a sample: one called sample, name, id, spot or analysis.
fn label_column(headers: &[String]) -> Option<usize> {
    const NAMES: [&str; 6] = ["sample", "name", "id", "spot", "analysis", "label"];
    NAMES.iter().find_map(|n| {
        headers
            .iter()
            .position(|h| h.trim().to_ascii_lowercase().starts_with(n))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
