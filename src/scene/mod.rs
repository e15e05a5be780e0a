//! The scene: solids with their styles, the sample points shown as icons, and how to view them
//! (an orbit, a camera file, or one of the classic views).

pub mod camera;
pub mod classic;
pub mod load;

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use glam::DVec3;

use crate::solid::chord::{mean_chord, pieces, Piece};
use crate::solid::clip::{clip_to_prism, ConvexPolyhedron};
use crate::solid::{Level, SolidKind, Surface, TessellationLevels};
use crate::style::{default_color, Group, Marker, Rgb};

pub use camera::{Camera, Focus, OrbitView, Projection};
pub use classic::ClassicView;
pub use load::{load, load_deferred, LoadedScene, PendingSampleSolid, SceneSource};

/// One solid of the scene, with its style.
pub struct SceneSolid {
    pub name: String,
    pub kind: SolidKind,
    pub group: Group,
    pub color: Rgb,
    /// The shape of the markers of the samples this solid was built from (sample sets).
    pub marker: Marker,
    /// Density of the homogeneous medium relative to the automatic one (1: the solid's mean
    /// chord has the optical depth every solid's has, see `render::resolve::optics`). A
    /// pattern file's `density` and the terminal's `[ ]` keys set it.
    pub density: f64,
    pub visible: bool,
    /// The exact solid and its cached tessellation levels.
    pub levels: TessellationLevels,
    /// The figures of its coarsest level, measured on first use.
    coarse: OnceLock<Coarse>,
    /// Per tessellation level (by index), its pieces when it is a sample solid of several.
    pieces: Mutex<HashMap<u32, Option<Arc<[Piece]>>>>,
}

/// What [`SceneSolid::mean_chord`] and [`Scene::focus`] take from a solid's coarsest level.
#[derive(Debug, Clone, Default)]
struct Coarse {
    mean_chord: Option<f64>,
    whole_mean_chord: Option<f64>,
    /// The vertices of its prism-clipped mesh, the caps' included.
    points: Vec<DVec3>,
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
            color: default_color(group, 0),
            marker: Marker::default(),
            density: 1.0,
            visible: true,
            levels: TessellationLevels::new(surface),
            coarse: OnceLock::new(),
            pieces: Mutex::new(HashMap::new()),
        }
    }

    pub fn surface(&self) -> &Arc<dyn Surface> {
        self.levels.surface()
    }

    /// Puts `surface` in place of the solid's own (a sample solid built in the background
    /// replacing its [`crate::solid::UnbuiltSolid`]): its levels and figures are measured
    /// afresh; its name, style, density and visibility stay.
    pub fn set_surface(&mut self, surface: Arc<dyn Surface>) {
        self.levels = TessellationLevels::new(surface);
        self.coarse = OnceLock::new();
        self.pieces = Mutex::new(HashMap::new());
    }

    /// The mean chord L̄ = 4V/S (prism units, [`crate::solid::chord`]) of what is drawn: the
    /// solid's part inside the prism (DESIGN.md §4) where `clipped`, else the whole solid
    /// (`--no-clip`). Measured once on its coarsest tessellation level ([`COARSE_LEVEL`]),
    /// clipped to the prism with capped cuts ([`clip_to_prism`]); `None` if that encloses
    /// nothing.
    ///
    /// On the demo, Norilsk and small real scenes the coarsest level's clipped L̄ lies within
    /// 2.2 % of level 5's (chordal error 6e-4; the patterns' 1.7–2.2 % short, the sample
    /// solids' within 1.6 %), and it is the level the terminal view builds first: measuring
    /// costs no extra tessellation, and the clip 0.3–1.6 ms a solid (2-core machine, load 12).
    pub fn mean_chord(&self, clipped: bool) -> Option<f64> {
        let coarse = self.coarse();
        if clipped {
            coarse.mean_chord
        } else {
            coarse.whole_mean_chord
        }
    }

    /// The connected pieces of `level`'s mesh, each with the mean chord of its part inside the
    /// prism, for a sample solid of more than one piece; `None` for one piece or another kind
    /// of solid. Measured once a level.
    ///
    /// A sample set's solid is a union of separate envelopes — a main trend, a lens around a
    /// lone analysis, a column cut down to a sliver by a face of the prism — of very different
    /// mean chords; the renderer gives each its own medium from its own chord, so that every
    /// piece shows as clearly as any other (a pattern or a mesh keeps one medium).
    pub fn pieces(&self, level: Level) -> Option<Arc<[Piece]>> {
        if self.kind != SolidKind::Samples {
            return None;
        }
        let cache = || self.pieces.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(known) = cache().get(&level.index()) {
            return known.clone();
        }
        // Measured outside the lock: another level's frame need not wait for this one.
        let found = pieces(&self.levels.get(level).mesh);
        let found: Option<Arc<[Piece]>> = (found.len() > 1).then(|| found.into());
        cache().entry(level.index()).or_insert(found).clone()
    }

    fn coarse(&self) -> &Coarse {
        self.coarse.get_or_init(|| {
            let whole = &self.levels.get(COARSE_LEVEL).mesh;
            let clipped = clip_to_prism(whole);
            Coarse {
                mean_chord: mean_chord(&clipped),
                whole_mean_chord: mean_chord(whole),
                points: clipped.positions,
            }
        })
    }
}

/// The tessellation level [`SceneSolid::mean_chord`] and [`Scene::focus`] are measured on.
pub const COARSE_LEVEL: Level = Level::COARSEST;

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
pub struct Scene {
    pub solids: Vec<SceneSolid>,
    pub samples: Vec<SampleMark>,
    /// The region every solid is clipped to, in rendering, volumes, voxels and exported
    /// meshes (DESIGN.md §4: no composition lies outside the prism). Default: the spinel
    /// prism, its faces held with a margin ([`ConvexPolyhedron::clip_region`]); `None`
    /// (`--no-clip`) uses the solids whole.
    pub clip: Option<ConvexPolyhedron>,
}

impl Default for Scene {
    /// No solids and no samples, clipped to the prism.
    fn default() -> Scene {
        Scene {
            solids: Vec::new(),
            samples: Vec::new(),
            clip: Some(ConvexPolyhedron::clip_region()),
        }
    }
}

impl Scene {
    /// The sphere that frames the data: the vertices of the visible solids' coarsest levels
    /// clipped to the prism (within that level's 0.02 chordal error) and every sample; the whole
    /// prism's when there is neither.
    pub fn focus(&self) -> Focus {
        self.focus_holding(&[])
    }

    /// [`Scene::focus`], holding the points `extra` too (where a solid still being built
    /// will be, [`PendingSampleSolid::reach_points`]).
    pub fn focus_holding(&self, extra: &[DVec3]) -> Focus {
        let solids = self.solids.iter().filter(|s| s.visible);
        let points: Vec<DVec3> = solids
            .flat_map(|s| s.coarse().points.iter().copied())
            .chain(self.samples.iter().map(|m| m.position))
            .chain(extra.iter().copied())
            .collect();
        Focus::of_points(&points).unwrap_or_else(Focus::prism)
    }

    /// Gives the solid named `name` the colour `color`; `Err` with the names there are when
    /// no solid has that name.
    pub fn set_color(&mut self, name: &str, color: Rgb) -> Result<(), String> {
        let mut found = false;
        for s in self.solids.iter_mut().filter(|s| s.name == name) {
            s.color = color;
            found = true;
        }
        if found {
            return Ok(());
        }
        let names: Vec<String> = self
            .solids
            .iter()
            .map(|s| format!("`{}`", s.name))
            .collect();
        Err(format!(
            "no solid is named `{name}` (the scene has {})",
            names.join(", ")
        ))
    }
}
