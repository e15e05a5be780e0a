//! The terminal app: its state and what each key does to it (here); the panels, their focus
//! and the screen's layout in [`layout`]; the samples the table lists in [`samples`]; the
//! steering of the view, the selection and densities in `view.rs`; the work on samples,
//! panels and files in `work.rs` (classification in the background, the
//! table's keys, opening files); saving what is seen in `export.rs`; one screen update in
//! `draw.rs` (pictures at the levels built, the widgets, a PNG that waits); the widgets
//! themselves in [`widgets`] (`impl Widget for &App`), with the panels in `panels.rs` and the
//! diagrams in `diagrams.rs`. The terminal and the event loop are in
//! [`super::run`](mod@super::run).

mod diagrams;
mod draw;
mod export;
pub mod layout;
mod panels;
pub mod prompt;
pub mod samples;
mod view;
pub mod widgets;
mod work;

use std::cell::Cell;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crossterm::event::{
    Event, KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use ratatui::layout::Rect;

use super::canvas::{Canvas, RenderFn};
use super::detect::Capabilities;
use super::encode::{ColorDepth, Graphics};
use super::keymap::{action_for, panel_action_for, Action};
use super::refine::{Choice, Refiner};
use super::sanitize::sanitize;
use super::task::Task;
use super::verdicts::{self, Verdicts};
use crate::composition::SampleTable;
use crate::render::RenderOptions;
use crate::scene::{
    Camera, ClassicView, LoadedScene, OrbitView, PendingSampleSolid, Scene, SceneSource,
};
use crate::solid::samples::SampleSolid;
use layout::{Panel, Panels};
use prompt::Prompt;
use samples::{SampleInfo, Sheet};

/// Degrees a rotation key turns.
pub const ROTATE_STEP_DEG: f64 = 5.0;
/// Zoom factor a zoom key or wheel notch applies.
pub const ZOOM_STEP: f64 = 1.15;
/// Density factor a `[` or `]` applies (three steps double).
pub const DENSITY_STEP: f64 = 1.259_921_049_894_873;
const ZOOM_RANGE: (f64, f64) = (0.25, 40.0);
const DENSITY_RANGE: (f64, f64) = (1.0 / 64.0, 64.0);
/// Longest solid name and sample label shown.
const NAME_CHARS: usize = 40;

/// What `r` goes back to: the view, and each solid's visibility and density, as at the start.
#[derive(Debug, Clone)]
struct Home {
    view: OrbitView,
    camera: Option<Camera>,
    density_scale: f64,
    solids: Vec<(bool, f64)>,
}

/// What the user sees besides the view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UiState {
    Viewing,
    /// The key list covers the view; keys still act.
    Help,
    Quit,
}

/// Slow work that waits for the next draw, so the screen first says it is coming.
#[derive(Debug, Clone)]
pub(super) enum Job {
    /// A PNG of the view as it was when asked for; rendered once the levels it needs are built.
    SavePng {
        camera: Camera,
        options: RenderOptions,
    },
}

/// The sample solids left to build at start ([`crate::scene::load_deferred`]), built in the
/// background, in file order: each scene solid's index and the solid or why it is not.
type Building = Task<Vec<(usize, Result<Arc<SampleSolid>, BuildFailure>)>>;

/// Why a sample file's solid was not built: the file, as messages name it, and the message.
struct BuildFailure {
    source: String,
    message: String,
}

/// A file being opened (`O`) in the background.
struct Opening {
    /// As the user typed it, for messages.
    shown: String,
    task: Task<Result<LoadedScene, String>>,
}

/// A mouse drag in progress: where the pointer was last, and whether it moved at all (a press
/// and release in place is a click).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Drag {
    last: (u16, u16),
    moved: bool,
}

/// How the app starts, from the command line and the terminal's capabilities.
#[derive(Debug, Clone)]
pub struct AppSettings {
    pub view: OrbitView,
    /// A fixed camera (`--camera`): shown until the user steers, then turned into an orbit.
    pub camera: Option<Camera>,
    pub options: RenderOptions,
    pub capabilities: Capabilities,
    pub png_size: (u32, u32),
    /// Where `s`, `c` and `C` write their files, and where `O`'s relative paths start.
    pub png_dir: PathBuf,
    /// How `O` loads files: the sample solid's and the reader's options (the file lists are
    /// not used).
    pub open: SceneSource,
}

/// The terminal app: the scene, the view of it, and the UI state.
pub struct App {
    /// Shared with a render in progress (see `worker`); changed only between renders.
    pub(super) scene: Arc<Scene>,
    pub(super) render: RenderFn,
    pub(super) options: RenderOptions,
    pub(super) view: OrbitView,
    pub(super) camera: Option<Camera>,
    home: Home,
    pub(super) ui: UiState,
    drag: Option<Drag>,
    pub(super) graphics: Graphics,
    available: Vec<Graphics>,
    pub(super) color: ColorDepth,
    pub(super) cell_px: (u16, u16),
    /// The solid that space, `[` and `]` act on; `None`: all of them.
    pub(super) selected: Option<usize>,
    png_size: (u32, u32),
    png_dir: PathBuf,
    /// A one-off note for the status line (saved file, error).
    pub(super) message: Option<String>,
    /// Sanitized solid names.
    pub(super) names: Vec<String>,
    /// Samples inside a pattern, of all samples.
    pub(super) inside: (usize, usize),
    pub(super) canvas: Canvas,
    pub(super) dirty: bool,
    pub(super) clear_screen: bool,
    last_motion: Option<Instant>,
    pub(super) last_view: Option<Rect>,
    /// PNGs asked for, oldest first (`s` pressed during a save queues another).
    pub(super) jobs: VecDeque<Job>,
    /// A classic view (`v`) at its zoom, shown instead of the orbit until the user turns.
    pub(super) classic: Option<(ClassicView, f64)>,
    /// The open panels and which has the keys.
    pub(super) panels: Panels,
    /// The `O` prompt, while open.
    pub(super) prompt: Option<Prompt>,
    /// Per sample mark, what the table and the diagrams show.
    pub(super) samples: Vec<SampleInfo>,
    /// The sample files loaded, for `c` and the skipped rows (`!`).
    pub(super) tables: Vec<SampleTable>,
    /// Per sample file, the header of the column its samples are named by.
    name_headers: Vec<String>,
    /// The table's order and filter.
    pub(super) sheet: Sheet,
    /// The selected sample (a mark): highlighted, named in the status line.
    pub(super) picked: Option<usize>,
    /// The first row the table shows, and how many it showed (kept by the last draw).
    pub(super) table_scroll: Cell<usize>,
    pub(super) table_page: Cell<usize>,
    /// The first skipped row the `!` panel shows (kept in range by the draw).
    pub(super) skipped_scroll: Cell<usize>,
    pub(super) skipped_page: Cell<usize>,
    /// The marks against the patterns, once the background has them.
    pub(super) verdicts: Option<Verdicts>,
    classifying: Option<Task<Verdicts>>,
    /// `c` was pressed before the classification was ready: the CSV follows it.
    csv_waiting: bool,
    /// A file was opened since the marks were classified: the next classification decides
    /// their icons.
    marks_stale: bool,
    opening: Option<Opening>,
    /// The sample solids to build once the first picture is drawn (so it need not share
    /// the cores with their fits), and then being built; the scene holds
    /// [`crate::solid::UnbuiltSolid`]s for them meanwhile.
    to_build: Vec<PendingSampleSolid>,
    building: Option<Building>,
    open_options: SceneSource,
    /// The top of the thickness scale of the picture shown, in thickness mode.
    pub(super) thickness_top: Option<f64>,
    /// Builds tessellation levels in the background.
    pub(super) refiner: Refiner,
    /// The levels of the picture shown, and whether better ones are coming.
    pub(super) drawn: Choice,
}

impl App {
    /// The app on a scene (from files, with their tables, or made in code) and its first
    /// classification started in the background.
    pub fn new(loaded: impl Into<LoadedScene>, render: RenderFn, settings: AppSettings) -> App {
        let loaded = loaded.into();
        let samples = SampleInfo::of_scene(&loaded);
        let scene = loaded.scene;
        let caps = settings.capabilities;
        let refiner = Refiner::new(&scene);
        let home = Home {
            view: settings.view,
            camera: settings.camera.clone(),
            density_scale: settings.options.density_scale,
            solids: scene
                .solids
                .iter()
                .map(|s| (s.visible, s.density))
                .collect(),
        };
        let classifying = Some(verdicts::start(&scene));
        let mut app = App {
            scene: Arc::new(scene),
            render,
            // The view shows colour only; the thickness mode's scale comes with the frame.
            options: RenderOptions {
                thickness_channels: false,
                ..settings.options
            },
            view: settings.view,
            camera: settings.camera,
            home,
            ui: UiState::Viewing,
            drag: None,
            graphics: caps.graphics,
            available: caps.available,
            color: caps.color,
            cell_px: caps.cell_px,
            selected: None,
            png_size: settings.png_size,
            png_dir: settings.png_dir,
            message: caps.notice,
            names: Vec::new(),
            inside: (0, 0),
            canvas: Canvas::default(),
            dirty: true,
            clear_screen: false,
            last_motion: None,
            last_view: None,
            jobs: VecDeque::new(),
            classic: None,
            panels: Panels::default(),
            prompt: None,
            samples,
            name_headers: samples::name_headers(&loaded.sample_tables),
            tables: loaded.sample_tables,
            sheet: Sheet::default(),
            picked: None,
            table_scroll: Cell::new(0),
            table_page: Cell::new(1),
            skipped_scroll: Cell::new(0),
            skipped_page: Cell::new(1),
            verdicts: None,
            classifying,
            csv_waiting: false,
            marks_stale: false,
            opening: None,
            to_build: Vec::new(),
            building: None,
            open_options: settings.open,
            thickness_top: None,
            refiner,
            drawn: Choice::default(),
        };
        app.on_scene_changed();
        app
    }

    /// Names and counts again after the scene's solids or marks changed.
    fn on_scene_changed(&mut self) {
        self.names = self
            .scene
            .solids
            .iter()
            .map(|s| sanitize(&s.name, NAME_CHARS))
            .collect();
        let marks = &self.scene.samples;
        self.inside = (
            marks
                .iter()
                .filter(|s| s.inside_pattern == Some(true))
                .count(),
            marks.len(),
        );
    }

    pub fn ui(&self) -> UiState {
        self.ui
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    pub fn graphics(&self) -> Graphics {
        self.graphics
    }

    /// Whether something changed since the last draw.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Whether the view moved within `within` of `now` (then pictures may be coarser).
    pub fn is_moving(&self, now: Instant, within: Duration) -> bool {
        self.last_motion
            .is_some_and(|t| now.saturating_duration_since(t) < within)
    }

    /// The camera of the current view at a pixel size.
    pub fn camera_at(&self, width: u32, height: u32) -> Camera {
        match (&self.classic, &self.camera) {
            (Some((view, zoom)), _) => view.camera(width, height, *zoom),
            (None, Some(c)) => c.with_size(width, height),
            (None, None) => self.view.camera(width, height),
        }
    }

    /// The panels open, and which has the keys.
    pub fn panels(&self) -> &Panels {
        &self.panels
    }

    /// The selected sample, by mark index.
    pub fn picked(&self) -> Option<usize> {
        self.picked
    }

    // ---- input ----

    pub fn handle_event(&mut self, event: Event) {
        match event {
            Event::Key(key) => self.handle_key(key),
            Event::Mouse(m) => self.handle_mouse(m),
            Event::Resize(..) | Event::FocusGained => self.dirty = true,
            _ => {}
        }
    }

    /// A key: to the prompt while it is open (Ctrl-C still quits), else to the panel with the
    /// focus (see [`layout`]), else to the view.
    pub fn handle_key(&mut self, key: KeyEvent) {
        if self.prompt.is_some() {
            let ctrl_c =
                key.code == KeyCode::Char('c') && key.modifiers.contains(KeyModifiers::CONTROL);
            if ctrl_c {
                self.ui = UiState::Quit;
            } else {
                self.prompt_key(key);
            }
            return;
        }
        let action = match self.panels.focus() {
            Some(_) => panel_action_for(key),
            None => action_for(key),
        };
        if let Some(action) = action {
            self.apply(action);
        }
    }

    /// Whether keys are being typed into the prompt (then `q` is a letter, not a quit).
    pub fn is_typing(&self) -> bool {
        self.prompt.is_some()
    }

    pub fn apply(&mut self, action: Action) {
        self.message = None;
        self.dirty = true;
        match action {
            Action::RotateLeft => self.rotate(ROTATE_STEP_DEG, 0.0),
            Action::RotateRight => self.rotate(-ROTATE_STEP_DEG, 0.0),
            Action::RotateUp => self.rotate(0.0, ROTATE_STEP_DEG),
            Action::RotateDown => self.rotate(0.0, -ROTATE_STEP_DEG),
            Action::ZoomIn => self.zoom_by(ZOOM_STEP),
            Action::ZoomOut => self.zoom_by(1.0 / ZOOM_STEP),
            Action::SetMode(m) => self.set_mode(m),
            Action::NextMode => self.set_mode(self.options.mode.next()),
            Action::SelectNext => self.select_next(),
            Action::SelectPrevious => self.select_previous(),
            Action::ToggleVisible => self.toggle_visible(),
            Action::DensityUp => self.scale_density(DENSITY_STEP),
            Action::DensityDown => self.scale_density(1.0 / DENSITY_STEP),
            Action::ToggleOrthographic => self.toggle_orthographic(),
            Action::ToggleSpecular => self.options.specular = !self.options.specular,
            Action::ToggleIcons => self.options.icons = !self.options.icons,
            Action::TogglePrism => self.options.prism = !self.options.prism,
            Action::NextGraphics => self.next_graphics(),
            Action::Fit => self.fit(),
            Action::Reset => self.reset(),
            Action::NextView => self.next_view(),
            Action::ToggleTable => self.toggle_panel(Panel::Table),
            Action::ToggleDiagrams => self.toggle_panel(Panel::Diagrams),
            Action::ToggleSkipped => self.toggle_panel(Panel::Skipped),
            Action::SortPrevious => self.sort_by(-1),
            Action::SortNext => self.sort_by(1),
            Action::ToggleOutsideOnly => self.toggle_outside_only(),
            Action::OpenFile => self.open_prompt(),
            Action::SavePng => self.save_png(),
            Action::SaveCsv => self.save_csv(),
            Action::SaveCamera => self.save_camera(),
            Action::ToggleHelp => self.toggle_help(),
            Action::Back => self.back(),
            Action::Quit => self.ui = UiState::Quit,
            Action::Redraw => self.clear_screen = true,
            Action::RowUp => self.move_in_panel(-1),
            Action::RowDown => self.move_in_panel(1),
            Action::PageUp => self.move_in_panel(-self.page()),
            Action::PageDown => self.move_in_panel(self.page()),
            Action::FirstRow => self.move_in_panel(isize::MIN / 2),
            Action::LastRow => self.move_in_panel(isize::MAX / 2),
            Action::LeavePanel => self.panels.leave(),
        }
    }

    /// Drag orbits (a full view width turns 270°), the wheel zooms, a click names the sample
    /// under the pointer.
    pub fn handle_mouse(&mut self, m: MouseEvent) {
        let at = (m.column, m.row);
        match m.kind {
            MouseEventKind::Down(MouseButton::Left) => {
                self.drag = Some(Drag {
                    last: at,
                    moved: false,
                })
            }
            MouseEventKind::Drag(MouseButton::Left) => {
                let Some(drag) = self.drag else {
                    self.drag = Some(Drag {
                        last: at,
                        moved: false,
                    });
                    return;
                };
                let (dx, dy) = (
                    at.0 as f64 - drag.last.0 as f64,
                    at.1 as f64 - drag.last.1 as f64,
                );
                if dx != 0.0 || dy != 0.0 {
                    let (cols, rows) = self.view_cells();
                    self.message = None;
                    self.dirty = true;
                    self.rotate(-dx * 270.0 / cols, dy * 180.0 / rows);
                    self.drag = Some(Drag {
                        last: at,
                        moved: true,
                    });
                }
            }
            MouseEventKind::Up(MouseButton::Left) => {
                if let Some(Drag { moved: false, .. }) = self.drag.take() {
                    self.pick_sample_at(at);
                }
            }
            MouseEventKind::ScrollUp => self.apply(Action::ZoomIn),
            MouseEventKind::ScrollDown => self.apply(Action::ZoomOut),
            _ => {}
        }
    }

    /// The size of the view in cells at the last draw (80×23 before it).
    fn view_cells(&self) -> (f64, f64) {
        let v = self.last_view.unwrap_or(Rect::new(0, 0, 80, 23));
        (v.width.max(1) as f64, v.height.max(1) as f64)
    }

    pub fn toggle_help(&mut self) {
        self.ui = match self.ui {
            UiState::Help => UiState::Viewing,
            _ => UiState::Help,
        };
        self.on_help_changed();
    }

    /// Esc: closes the help, else a panel (see [`layout`]), else quits. (The prompt takes its
    /// own Esc.)
    pub fn back(&mut self) {
        if self.ui == UiState::Help {
            self.ui = UiState::Viewing;
        } else if self.panels.back() {
            return;
        } else {
            self.ui = UiState::Quit;
        }
        self.on_help_changed();
    }

    fn on_help_changed(&mut self) {
        // An image protocol's picture sits above the text: take it away under the help, and
        // redraw every cell when the help goes.
        if !self.graphics.is_cells() {
            self.canvas.hide_image();
            self.clear_screen = true;
        }
    }

    /// The view's area changed (a panel, the terminal's size): an image protocol's picture
    /// must go from where it was.
    pub(super) fn on_layout_changed(&mut self) {
        self.on_help_changed();
    }

    /// Selects the nearest sample icon within two cells of `at` (a click), or nothing when
    /// none is that near.
    fn pick_sample_at(&mut self, at: (u16, u16)) {
        let inside_view = self.last_view.is_some_and(|v| v.contains(at.into()));
        if !inside_view {
            return;
        }
        let (x, y) = (at.0 as f64 + 0.5, at.1 as f64 + 0.5);
        let nearest = self
            .scene
            .samples
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let (cx, cy, depth) = self.canvas.cell_of(s.position)?;
                // Cells are about twice as tall as wide.
                let d = (cx - x).powi(2) + (2.0 * (cy - y)).powi(2);
                (depth > 0.0 && d <= 4.0).then_some((d, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        self.pick(nearest.map(|(_, i)| i));
        self.dirty = true;
    }
}
