//! The scene: solids with their styles, the sample points shown as icons, and how to view them.

pub mod camera;
pub mod load;

use std::sync::Arc;

use glam::DVec3;

use crate::solid::{Surface, TessellationLevels};

pub use camera::{Camera, OrbitView, Projection};
pub use load::{load, LoadedScene, SceneSource};

/// Which side of the comparison a solid is on; the overlap modes of DESIGN.md §7 are defined
/// between the pattern group and the samples group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Group {
    Pattern,
    Samples,
}

/// Where a solid came from (the PLY `comment solid K KIND NAME` of §11).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolidKind {
    /// A tensor-product B-spline pattern.
    Pattern,
    /// A DMS-spline solid around scattered samples.
    Samples,
    /// A closed mesh loaded from PLY or OBJ.
    Mesh,
}

impl SolidKind {
    pub fn as_str(self) -> &'static str {
        match self {
            SolidKind::Pattern => "pattern",
            SolidKind::Samples => "samples",
            SolidKind::Mesh => "mesh",
        }
    }
}

/// How overlapping solids are shown (DESIGN.md §7; the paper's figure 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Mode {
    /// Media add (9a).
    #[default]
    Physical,
    /// Where they overlap, only the pattern's medium (9b).
    PatternFirst,
    /// Where they overlap, only the samples' medium (9c).
    SamplesFirst,
    /// A highlight medium where they overlap; elsewhere densities dimmed (9d).
    Intersection,
    /// False colour of thickness with a scale bar.
    Thickness,
}

impl Mode {
    pub const ALL: [Mode; 5] = [
        Mode::Physical,
        Mode::PatternFirst,
        Mode::SamplesFirst,
        Mode::Intersection,
        Mode::Thickness,
    ];

    /// The name used on the command line and in the status line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Physical => "physical",
            Mode::PatternFirst => "pattern-first",
            Mode::SamplesFirst => "samples-first",
            Mode::Intersection => "intersection",
            Mode::Thickness => "thickness",
        }
    }

    pub fn next(self) -> Mode {
        let i = Mode::ALL.iter().position(|&m| m == self).unwrap_or(0);
        Mode::ALL[(i + 1) % Mode::ALL.len()]
    }
}

/// An sRGB colour, 8 bits a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub [u8; 3]);

impl Rgb {
    /// Parses `#rrggbb`.
    pub fn parse_hex(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#')?;
        if h.len() != 6 || !h.is_ascii() {
            return None;
        }
        let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Rgb([c(0)?, c(2)?, c(4)?]))
    }
}

/// One solid of the scene, with its style.
pub struct SceneSolid {
    pub name: String,
    pub kind: SolidKind,
    pub group: Group,
    pub color: Rgb,
    /// Density of the homogeneous medium, relative (1 = the default opacity per prism unit).
    pub density: f64,
    pub visible: bool,
    /// The exact solid and its cached tessellation levels.
    pub levels: TessellationLevels,
}

impl SceneSolid {
    pub fn new(name: impl Into<String>, kind: SolidKind, surface: Arc<dyn Surface>) -> Self {
        let group = match kind {
            SolidKind::Samples => Group::Samples,
            _ => Group::Pattern,
        };
        SceneSolid {
            name: name.into(),
            kind,
            group,
            color: default_color(group),
            density: 1.0,
            visible: true,
            levels: TessellationLevels::new(surface),
        }
    }

    pub fn surface(&self) -> &Arc<dyn Surface> {
        self.levels.surface()
    }
}

/// Default colours: blue for patterns, orange for samples.
pub fn default_color(group: Group) -> Rgb {
    match group {
        Group::Pattern => Rgb([0x3b, 0x82, 0xf6]),
        Group::Samples => Rgb([0xf5, 0x9e, 0x0b]),
    }
}

/// A sample shown as an icon: its prism position and a display label (sanitized text).
#[derive(Debug, Clone, PartialEq)]
pub struct SampleMark {
    pub position: DVec3,
    pub label: String,
    /// Index into `Scene::solids` of the sample solid built from it, if any.
    pub solid: Option<usize>,
    /// Whether it lies inside any pattern solid (decided when the scene is built), for the
    /// icon's colour; `None` when the scene has no pattern.
    pub inside_pattern: Option<bool>,
}

/// Everything that is drawn.
#[derive(Default)]
pub struct Scene {
    pub solids: Vec<SceneSolid>,
    pub samples: Vec<SampleMark>,
}
