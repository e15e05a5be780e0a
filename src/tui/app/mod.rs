//! The terminal app: its state and what each key does to it (here); one screen update in
//! `draw.rs` (pictures at the levels built, the widgets, a PNG that waits); the widgets
//! themselves in [`widgets`] (`impl Widget for &App`). The terminal and the event loop are in
//! [`super::run`](mod@super::run).

mod draw;
pub mod widgets;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crossterm::event::{Event, KeyEvent, MouseButton, MouseEvent, MouseEventKind};
use ratatui::layout::Rect;

use super::canvas::{Canvas, RenderFn};
use super::detect::Capabilities;
use super::encode::{ColorDepth, Graphics};
use super::keymap::{action_for, Action};
use super::refine::{Choice, Purpose, Refiner};
use super::sanitize::sanitize;
use super::snapshot;
use super::worker;
use crate::render::Mode;
use crate::render::RenderOptions;
use crate::scene::{Camera, OrbitView, Projection, Scene};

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
    /// Where `s` writes PNGs.
    pub png_dir: PathBuf,
}

/// The terminal app: the scene, the view of it, and the UI state.
pub struct App {
    /// Shared with a render in progress (see `worker`); changed only between renders.
    pub(super) scene: Arc<Scene>,
    pub(super) render: RenderFn,
    pub(super) options: RenderOptions,
    pub(super) view: OrbitView,
    pub(super) camera: Option<Camera>,
    home: (OrbitView, Option<Camera>),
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
    /// A one-off note for the status line (saved file, sample name, error).
    pub(super) message: Option<String>,
    /// Sanitized solid names and sample labels.
    pub(super) names: Vec<String>,
    labels: Vec<String>,
    /// Samples inside a pattern, of all samples.
    pub(super) inside: (usize, usize),
    pub(super) canvas: Canvas,
    pub(super) dirty: bool,
    pub(super) clear_screen: bool,
    last_motion: Option<Instant>,
    pub(super) last_view: Option<Rect>,
    pub(super) job: Option<Job>,
    /// The top of the thickness scale of the picture shown, in thickness mode.
    pub(super) thickness_top: Option<f64>,
    /// Builds tessellation levels in the background.
    pub(super) refiner: Refiner,
    /// The levels of the picture shown, and whether better ones are coming.
    pub(super) drawn: Choice,
}

impl App {
    pub fn new(scene: Scene, render: RenderFn, settings: AppSettings) -> App {
        let names = scene
            .solids
            .iter()
            .map(|s| sanitize(&s.name, NAME_CHARS))
            .collect();
        let labels = scene
            .samples
            .iter()
            .map(|s| sanitize(&s.label, NAME_CHARS))
            .collect();
        let inside = (
            scene
                .samples
                .iter()
                .filter(|s| s.inside_pattern == Some(true))
                .count(),
            scene.samples.len(),
        );
        let caps = settings.capabilities;
        let refiner = Refiner::new(&scene);
        App {
            scene: Arc::new(scene),
            render,
            // The view shows colour only; the thickness mode's scale comes with the frame.
            options: RenderOptions {
                thickness_channels: false,
                ..settings.options
            },
            view: settings.view,
            camera: settings.camera.clone(),
            home: (settings.view, settings.camera),
            ui: UiState::Viewing,
            drag: None,
            graphics: caps.graphics,
            available: caps.available,
            color: caps.color,
            cell_px: caps.cell_px,
            selected: None,
            png_size: settings.png_size,
            png_dir: settings.png_dir,
            message: None,
            names,
            labels,
            inside,
            canvas: Canvas::default(),
            dirty: true,
            clear_screen: false,
            last_motion: None,
            last_view: None,
            job: None,
            thickness_top: None,
            refiner,
            drawn: Choice::default(),
        }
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
        match &self.camera {
            Some(c) => c.with_size(width, height),
            None => self.view.camera(width, height),
        }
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

    pub fn handle_key(&mut self, key: KeyEvent) {
        if let Some(action) = action_for(key) {
            self.apply(action);
        }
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
            Action::ResetView => self.reset_view(),
            Action::SavePng => self.save_png(),
            Action::ToggleHelp => self.toggle_help(),
            Action::Back => self.back(),
            Action::Quit => self.ui = UiState::Quit,
            Action::Redraw => self.clear_screen = true,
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
                    self.name_sample_at(at);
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

    // ---- intents ----

    /// Leaves a fixed camera for the orbit that looks the same way, so it can be steered.
    fn steer(&mut self) -> &mut OrbitView {
        if let Some(c) = self.camera.take() {
            self.view = orbit_of(&c);
        }
        self.last_motion = Some(Instant::now());
        &mut self.view
    }

    pub fn rotate(&mut self, yaw_deg: f64, pitch_deg: f64) {
        let v = self.steer();
        v.yaw_deg = (v.yaw_deg + yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
        v.pitch_deg = (v.pitch_deg + pitch_deg).clamp(-89.0, 89.0);
    }

    pub fn zoom_by(&mut self, factor: f64) {
        let v = self.steer();
        v.zoom = (v.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
    }

    pub fn set_mode(&mut self, mode: Mode) {
        self.options.mode = mode;
    }

    pub fn select_next(&mut self) {
        let n = self.scene.solids.len();
        self.selected = match self.selected {
            None if n > 0 => Some(0),
            Some(i) if i + 1 < n => Some(i + 1),
            _ => None,
        };
    }

    pub fn select_previous(&mut self) {
        let n = self.scene.solids.len();
        self.selected = match self.selected {
            None if n > 0 => Some(n - 1),
            Some(i) if i > 0 => Some(i - 1),
            _ => None,
        };
    }

    /// The scene to change: always available between renders (renders hold a share only
    /// while they run, see `worker`).
    fn scene_mut(&mut self) -> Option<&mut Scene> {
        Arc::get_mut(&mut self.scene)
    }

    /// Shows or hides the selected solid; with all selected, shows all if any is hidden, else
    /// hides all.
    pub fn toggle_visible(&mut self) {
        let selected = self.selected;
        let Some(scene) = self.scene_mut() else {
            return;
        };
        let solids = &mut scene.solids;
        match selected {
            Some(i) => solids[i].visible = !solids[i].visible,
            None => {
                let show = solids.iter().any(|s| !s.visible);
                solids.iter_mut().for_each(|s| s.visible = show);
            }
        }
    }

    /// Scales the selected solid's density, or with all selected the overall density scale.
    pub fn scale_density(&mut self, factor: f64) {
        let d = match self.selected {
            Some(i) => match Arc::get_mut(&mut self.scene) {
                Some(scene) => &mut scene.solids[i].density,
                None => return,
            },
            None => &mut self.options.density_scale,
        };
        *d = (*d * factor).clamp(DENSITY_RANGE.0, DENSITY_RANGE.1);
    }

    pub fn toggle_orthographic(&mut self) {
        let v = self.steer();
        v.orthographic = !v.orthographic;
    }

    /// Steps to the next graphics the terminal offers.
    pub fn next_graphics(&mut self) {
        let i = self.available.iter().position(|&g| g == self.graphics);
        let next = i.map_or(0, |i| (i + 1) % self.available.len().max(1));
        if let Some(&g) = self.available.get(next) {
            self.set_graphics(g);
        }
    }

    fn set_graphics(&mut self, g: Graphics) {
        if g != self.graphics {
            self.canvas.hide_image();
            self.clear_screen = true;
            self.graphics = g;
        }
    }

    pub fn reset_view(&mut self) {
        (self.view, self.camera) = self.home.clone();
        self.last_motion = None;
    }

    /// Asks for a PNG of the current view at `--png-size`; it is rendered after the next draw,
    /// which says so, once the (finer) levels it needs are built in the background.
    pub fn save_png(&mut self) {
        let (w, h) = self.png_size;
        let camera = self.camera_at(w.max(1), h.max(1));
        let options = RenderOptions {
            legend: true,
            ..self.options.clone()
        };
        self.job = Some(Job::SavePng { camera, options });
        self.message = Some(format!("rendering a {w}×{h} PNG…"));
    }

    /// Renders the PNG asked for at `--png-size` with the legend, if its levels are built, and
    /// writes it under a new name; the status line says where (or why not). Until the levels
    /// are built the job waits (the refiner's report brings another draw). `false` when
    /// `interrupt` gave up.
    pub(super) fn write_png(&mut self, interrupt: &mut dyn FnMut() -> bool) -> bool {
        let Some(Job::SavePng {
            camera,
            mut options,
        }) = self.job.take()
        else {
            return true;
        };
        let choice = self
            .refiner
            .choose(&self.scene, &camera, options.max_error, Purpose::Png);
        if !choice.is_exact() {
            self.job = Some(Job::SavePng { camera, options });
            return true;
        }
        self.refiner.drop_wants(Purpose::Png);
        options.solid_errors = choice.errors;
        let (w, h) = (camera.width, camera.height);
        let Some(frame) = worker::render(self.render, &self.scene, camera, options, interrupt)
        else {
            return false;
        };
        self.message = Some(match snapshot::save_png(&self.png_dir, &frame) {
            Ok(path) => format!("saved {} ({w}×{h})", path.display()),
            Err(e) => format!("not saved: {}", sanitize(&format!("{e:#}"), 200)),
        });
        self.dirty = true;
        true
    }

    pub fn toggle_help(&mut self) {
        self.ui = match self.ui {
            UiState::Help => UiState::Viewing,
            _ => UiState::Help,
        };
        self.on_help_changed();
    }

    /// Esc: closes the help, or quits.
    pub fn back(&mut self) {
        self.ui = match self.ui {
            UiState::Help => UiState::Viewing,
            _ => UiState::Quit,
        };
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

    /// Puts the nearest sample icon within two cells of `at` in the status line.
    fn name_sample_at(&mut self, at: (u16, u16)) {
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
        if let Some((_, i)) = nearest {
            let where_ = match self.scene.samples[i].inside_pattern {
                Some(true) => ": inside the pattern",
                Some(false) => ": outside the pattern",
                None => "",
            };
            self.message = Some(format!("sample {}{where_}", self.labels[i]));
            self.dirty = true;
        }
    }
}

/// The orbit about the prism centre that looks from a camera's direction at a similar
/// distance (the camera's own target is not kept: the orbit always aims at the centre).
pub fn orbit_of(camera: &Camera) -> OrbitView {
    let offset = camera.eye - camera.target;
    let d = offset.normalize_or_zero();
    let reference = OrbitView {
        zoom: 1.0,
        orthographic: camera.projection == Projection::Orthographic,
        ..OrbitView::default()
    }
    .camera(camera.width, camera.height);
    let zoom = match camera.projection {
        Projection::Perspective => (reference.eye - reference.target).length() / offset.length(),
        Projection::Orthographic => reference.ortho_height / camera.ortho_height,
    };
    OrbitView {
        yaw_deg: d.x.atan2(-d.y).to_degrees(),
        pitch_deg: d.z.clamp(-1.0, 1.0).asin().to_degrees(),
        zoom: if zoom.is_finite() && zoom > 0.0 {
            zoom
        } else {
            1.0
        },
        orthographic: reference.projection == Projection::Orthographic,
    }
}
