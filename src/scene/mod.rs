//! The scene: solids with their styles, the sample points shown as icons, and how to view them.

pub mod camera;
pub mod load;

use std::sync::Arc;

use glam::DVec3;

use crate::solid::{SolidKind, Surface, TessellationLevels};
use crate::style::{default_color, Group, Rgb};

pub use camera::{Camera, OrbitView, Projection};
pub use load::{load, LoadedScene, SceneSource};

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
