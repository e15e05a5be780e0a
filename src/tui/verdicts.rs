//! The classification the view shows and saves, made off the input thread: every sample mark
//! against every pattern (inside or outside, and the signed distance, exactly as `classify`
//! decides them, on the same fine tessellation), and each pattern's outline in the two binary
//! diagrams, traced from that tessellation. A pattern's fine tessellation takes a second or
//! so; the view meanwhile shows what it has.

use glam::{DVec2, DVec3};

use super::task::Task;
use crate::analysis::classify::{classify_inputs, CLASSIFY_MAX_ERROR};
use crate::analysis::outline::{DiagramAxes, OUTLINE_RES};
use crate::analysis::{ClassifyInput, PatternIndex, SampleRow, Verdict};
use crate::scene::Scene;
use crate::solid::{Surface, TessellationLevels};
use crate::style::Group;

/// The diagrams of the 2-D panel, in its order.
pub const DIAGRAMS: [DiagramAxes; 2] = [DiagramAxes::CrMg, DiagramAxes::Fe3Mg];

/// A pattern as the classification knows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassifiedPattern {
    /// Its index in the scene's solids.
    pub solid: usize,
    pub name: String,
    /// Its outline in each of [`DIAGRAMS`]: closed polylines in diagram coordinates.
    pub outlines: [Vec<Vec<DVec2>>; 2],
}

/// The scene's samples against its patterns.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdicts {
    /// The scene's pattern-group solids, in scene order (the order `classify` takes them in).
    pub patterns: Vec<ClassifiedPattern>,
    /// Per sample mark, per pattern.
    pub by_sample: Vec<Vec<Verdict>>,
}

/// What the thread needs of a pattern solid.
struct PatternSource {
    solid: usize,
    name: String,
    surface: std::sync::Arc<dyn Surface>,
    levels: TessellationLevels,
}

/// Starts classifying `scene`'s marks against its patterns (the tessellations it builds land
/// in the solids' shared level caches). The scene itself is not kept: the app changes it
/// between renders.
pub fn start(scene: &Scene) -> Task<Verdicts> {
    let patterns: Vec<PatternSource> = scene
        .solids
        .iter()
        .enumerate()
        .filter(|(_, s)| s.group == Group::Pattern)
        .map(|(k, s)| PatternSource {
            solid: k,
            name: s.name.clone(),
            surface: s.surface().clone(),
            levels: s.levels.clone(),
        })
        .collect();
    let positions: Vec<DVec3> = scene.samples.iter().map(|m| m.position).collect();
    Task::spawn("prismview-classify", move || classify(patterns, positions))
}

fn classify(patterns: Vec<PatternSource>, positions: Vec<DVec3>) -> Verdicts {
    let mut indices = Vec::with_capacity(patterns.len());
    let mut classified = Vec::with_capacity(patterns.len());
    for p in patterns {
        let tess = p.levels.for_error(CLASSIFY_MAX_ERROR);
        indices.push(PatternIndex::new(&p.name, p.surface.clone(), &tess));
        let outlines = DIAGRAMS.map(|axes| {
            let contains = |q| p.surface.contains(q);
            axes.cover(&tess.mesh, contains, OUTLINE_RES).outline()
        });
        classified.push(ClassifiedPattern {
            solid: p.solid,
            name: p.name,
            outlines,
        });
    }
    let input = ClassifyInput {
        rows: positions
            .iter()
            .map(|&q| SampleRow::at(0, Vec::new(), q))
            .collect(),
        ..ClassifyInput::default()
    };
    let by_sample = classify_inputs(&indices, std::slice::from_ref(&input))
        .pop()
        .unwrap_or_default();
    Verdicts {
        patterns: classified,
        by_sample,
    }
}
