//! The terminal app on ratatui's TestBackend, driven by key and mouse events, with a test
//! double renderer that paints a gradient depending on the camera. The help screen is a golden
//! buffer: `PRISMVIEW_BLESS=1 cargo test --test it tui_app::` rewrites tests/golden/tui/*.txt on
//! purpose.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::common::png_size;
use crossterm::event::{
    Event, KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use glam::DVec3;
use prismview::composition::PRISM;
use prismview::render::Mode;
use prismview::render::{Frame, RenderOptions, RenderStats};
use prismview::scene::{Camera, OrbitView, SampleMark, Scene, SceneSolid, SceneSource};
use prismview::solid::levels::COARSEST_ERROR;
use prismview::solid::Level;
use prismview::solid::SolidKind;
use prismview::solid::{Aabb, Surface, Tessellation, TriangleMesh};
use prismview::tui::canvas::render_size;
use prismview::tui::keymap::{Action, BINDINGS, PANEL_BINDINGS};
use prismview::tui::refine::FINER_LEVELS;
use prismview::tui::{App, AppSettings, Capabilities, ColorDepth, Graphics, UiState};
use ratatui::backend::TestBackend;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::Terminal;

/// A box solid, enough for a scene (its tessellations are empty: the double renderer draws
/// without them).
struct BoxSolid;

impl Surface for BoxSolid {
    fn tessellate(&self, _max_error: f64) -> Tessellation {
        Tessellation {
            mesh: TriangleMesh::default(),
            chordal_error: 0.0,
        }
    }
    fn contains(&self, p: DVec3) -> bool {
        p.cmpge(DVec3::ZERO).all() && p.cmple(DVec3::ONE).all()
    }
    fn bounds(&self) -> Aabb {
        Aabb {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        }
    }
    fn crossings(&self, _o: DVec3, _d: DVec3) -> Vec<(f64, bool)> {
        Vec::new()
    }
}

/// Red across, green down, blue from the view direction; 12 triangles per visible solid.
pub(crate) fn gradient(scene: &Scene, camera: &Camera, opts: &RenderOptions) -> Frame {
    let (w, h) = (camera.width, camera.height);
    let dir = (camera.target - camera.eye).normalize();
    let blue = ((dir.x.atan2(dir.y) + std::f64::consts::PI) * 40.0) as u8 ^ (opts.mode as u8 * 50);
    let rgba: Vec<u8> = (0..h)
        .flat_map(|y| {
            (0..w).flat_map(move |x| {
                [
                    (x * 255 / w.max(2).saturating_sub(1).max(1)) as u8,
                    (y * 255 / h.max(2).saturating_sub(1).max(1)) as u8,
                    blue,
                    255,
                ]
            })
        })
        .collect();
    let solids = scene.solids.len();
    Frame {
        width: w,
        height: h,
        rgba: rgba.into(),
        solids,
        thickness: vec![0.0; (solids + 1) * (w * h) as usize].into(),
        // As the renderer: in thickness mode, the nice ceiling of no thickness.
        color_top: (opts.mode == Mode::Thickness).then_some(1.0),
        stats: RenderStats {
            width: w,
            height: h,
            triangles: 12 * scene.solids.iter().filter(|s| s.visible).count(),
            ..Default::default()
        },
    }
}

fn scene() -> Scene {
    let mut pattern = SceneSolid::new("Norilsk trend", SolidKind::Pattern, Arc::new(BoxSolid));
    pattern.density = 1.0;
    let samples = SceneSolid::new(
        "evil\x1b[2J\x07name",
        SolidKind::Samples,
        Arc::new(BoxSolid),
    );
    Scene {
        solids: vec![pattern, samples],
        samples: vec![
            SampleMark {
                position: PRISM.centre(),
                label: "TK-7\x1b]52;c;x\x07".into(),
                solid: Some(1),
                inside_pattern: Some(true),
            },
            SampleMark {
                position: DVec3::new(0.9, 0.05, 0.95),
                label: "NK-2".into(),
                solid: Some(1),
                inside_pattern: Some(false),
            },
        ],
        ..Scene::default()
    }
}

pub(crate) fn settings(graphics: Graphics, png_dir: &std::path::Path) -> AppSettings {
    AppSettings {
        view: OrbitView::default(),
        camera: None,
        options: RenderOptions::default(),
        capabilities: Capabilities {
            graphics,
            available: vec![Graphics::Halfblock, Graphics::Sextant, Graphics::Sixel],
            color: ColorDepth::Truecolor,
            cell_px: (10, 20),
            notice: None,
        },
        png_size: (64, 48),
        png_dir: png_dir.to_path_buf(),
        open: SceneSource::default(),
    }
}

/// The app on a TestBackend, with a scratch directory for what it saves.
pub(crate) struct Harness {
    pub app: App,
    pub terminal: Terminal<TestBackend>,
    _dir: tempfile::TempDir,
}

impl Harness {
    fn new(w: u16, h: u16) -> Harness {
        Self::with(w, h, Graphics::Halfblock)
    }

    fn with(w: u16, h: u16, graphics: Graphics) -> Harness {
        let dir = tempfile::tempdir().unwrap();
        let app = App::new(scene(), gradient, settings(graphics, dir.path()));
        Self::of(app, dir, w, h)
    }

    /// `app` (saving into `dir`) on a `w`×`h` terminal, drawn once.
    pub(crate) fn of(app: App, dir: tempfile::TempDir, w: u16, h: u16) -> Harness {
        let mut h = Harness {
            app,
            terminal: Terminal::new(TestBackend::new(w, h)).unwrap(),
            _dir: dir,
        };
        h.draw();
        h
    }

    /// Draws, and again after each batch of background tessellations, until the picture is
    /// the one the view asks for.
    pub(crate) fn draw(&mut self) {
        self.app.draw(&mut self.terminal, 1, &mut || false).unwrap();
        while self.app.is_refining() {
            assert!(
                self.app.settle(Duration::from_secs(30)),
                "the background tessellations did not finish"
            );
            self.app.draw(&mut self.terminal, 1, &mut || false).unwrap();
        }
    }

    pub(crate) fn key(&mut self, code: KeyCode) {
        self.app
            .handle_event(Event::Key(KeyEvent::new(code, KeyModifiers::NONE)));
        self.draw();
    }

    pub(crate) fn mouse(&mut self, kind: MouseEventKind, column: u16, row: u16) {
        self.app.handle_event(Event::Mouse(MouseEvent {
            kind,
            column,
            row,
            modifiers: KeyModifiers::NONE,
        }));
        self.draw();
    }

    pub(crate) fn line(&self, y: u16) -> String {
        let buf = self.terminal.backend().buffer();
        (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect()
    }

    pub(crate) fn status(&self) -> String {
        self.line(self.terminal.backend().buffer().area.height - 1)
    }

    pub(crate) fn screen(&self) -> String {
        let h = self.terminal.backend().buffer().area.height;
        (0..h).map(|y| self.line(y) + "\n").collect()
    }

    pub(crate) fn dir(&self) -> &std::path::Path {
        self._dir.path()
    }
}

/// The frame time varies from run to run (and with its digits the padding after it).
fn mask_times(s: &str) -> String {
    s.lines()
        .map(|l| mask_line(l).trim_end().to_string() + "\n")
        .collect()
}

fn mask_line(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find(" ms") {
        let head = &rest[..i];
        let start = head
            .rfind(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map_or(0, |k| k + 1);
        out.push_str(&head[..start]);
        out.push_str("#.#");
        out.push_str(" ms");
        rest = &rest[i + 3..];
    }
    out.push_str(rest);
    out
}

#[test]
fn the_status_line_names_the_mode_angles_and_counts() {
    let mut h = Harness::new(120, 40);
    let s = h.status();
    for part in [
        " physical ",
        "yaw 30° pitch 20°",
        "zoom 1.00",
        "halfblock",
        " ms",
        "24 tri",
        "inside 1/2",
        "all solids ×1.00",
        "? help",
    ] {
        assert!(s.contains(part), "{part:?} missing from {s:?}");
    }
    h.key(KeyCode::Char('4'));
    assert!(h.status().contains(" intersection "), "{}", h.status());
    h.key(KeyCode::Char('m'));
    assert!(h.status().contains(" thickness "), "{}", h.status());
    h.key(KeyCode::Right);
    h.key(KeyCode::Char('k'));
    assert!(h.status().contains("yaw 25° pitch 25°"), "{}", h.status());
    h.key(KeyCode::Char('+'));
    h.key(KeyCode::Char('o'));
    assert!(h.status().contains("zoom 1.15 ortho"), "{}", h.status());
    h.key(KeyCode::Char('r'));
    assert!(h.status().contains("yaw 30° pitch 20°"), "{}", h.status());
    assert!(h.status().contains("zoom 1.00 │"), "{}", h.status());
}

#[test]
fn toggled_options_show_in_the_status_line() {
    let mut h = Harness::new(120, 40);
    for word in ["specular", "no icons", "no prism"] {
        assert!(!h.status().contains(word), "{}", h.status());
    }
    h.key(KeyCode::Char('e'));
    assert!(h.status().contains("│ specular │"), "{}", h.status());
    h.key(KeyCode::Char('i'));
    h.key(KeyCode::Char('p'));
    assert!(
        h.status().contains("specular · no icons · no prism"),
        "{}",
        h.status()
    );
    for key in ['e', 'i', 'p'] {
        h.key(KeyCode::Char(key));
    }
    for word in ["specular", "no icons", "no prism"] {
        assert!(!h.status().contains(word), "{}", h.status());
    }
}

#[test]
fn the_view_fills_the_screen_above_the_status_line() {
    let h = Harness::new(40, 12);
    let buf = h.terminal.backend().buffer();
    // Halfblock: cell (x, y) shows render pixels (x, 2y) and (x, 2y + 1) of a 40×22 render.
    // Row 0 carries the key of the solids.
    for (x, y) in [(0u16, 1u16), (39, 10), (17, 5)] {
        let cell = &buf[(x, y)];
        assert_eq!(cell.symbol(), "▀", "({x}, {y})");
        let Color::Rgb(r, g, _) = cell.fg else {
            panic!("{:?}", cell.fg)
        };
        assert_eq!(r as u32, x as u32 * 255 / 39);
        assert_eq!(g as u32, 2 * y as u32 * 255 / 21);
        let Color::Rgb(_, g2, _) = cell.bg else {
            panic!("{:?}", cell.bg)
        };
        assert_eq!(g2 as u32, (2 * y as u32 + 1) * 255 / 21);
    }
    assert!(h.status().starts_with(" physical "));
}

#[test]
fn a_key_names_the_visible_solids_and_thickness_mode_has_a_scale() {
    let mut h = Harness::new(100, 30);
    assert!(
        h.line(0).starts_with(" ■ Norilsk trend  ■ evil[2Jname "),
        "{}",
        h.line(0)
    );
    let blue = prismview::style::default_color(prismview::style::Group::Pattern, 0).0;
    assert_eq!(
        h.terminal.backend().buffer()[(1, 0)].fg,
        Color::Rgb(blue[0], blue[1], blue[2])
    );
    h.key(KeyCode::Tab);
    h.key(KeyCode::Char(' '));
    assert!(
        h.line(0).starts_with(" ■ evil[2Jname "),
        "hidden solids leave the key"
    );
    assert!(!h.line(28).contains("thickness 0"));
    h.key(KeyCode::Char('5'));
    // The double renderer's frames have no thickness: the scale tops at 1.
    assert!(
        h.line(28).contains(" thickness 0              1 "),
        "{:?}",
        h.line(28)
    );
}

#[test]
fn corner_labels_follow_the_prism() {
    let mut h = Harness::new(100, 40);
    let screen = h.screen();
    for c in &PRISM.corners {
        assert!(screen.contains(c.formula), "{} missing", c.formula);
    }
    h.key(KeyCode::Char('p'));
    assert!(
        !h.screen().contains("MgAl₂O₄"),
        "p hides the prism and its labels"
    );
}

/// Whether `c` is part of a corner formula (letters, digits, subscripts).
fn formula_char(c: char) -> bool {
    c.is_alphanumeric() || ('₀'..='₉').contains(&c)
}

/// At pitch 20° and at ±89° (where the corners above and below one another project close
/// together), at every eighth of a turn: no two labels run together, and none is written into
/// the status line.
#[test]
fn corner_labels_never_run_into_each_other() {
    for (w, h) in [(20, 8), (24, 9), (30, 10), (36, 12), (44, 14), (80, 24)] {
        let mut harness = Harness::new(w, h);
        // Pitch 20°, then up to 89° (14 steps of 5°), then down to −89°.
        for (steps, key) in [(0, KeyCode::Up), (14, KeyCode::Up), (36, KeyCode::Down)] {
            for _ in 0..steps {
                harness.key(key);
            }
            for _ in 0..8 {
                let screen = harness.screen();
                // The status line (last) and the solids' key (names, no subscripts) aside, every
                // run of formula characters that holds a subscript is one label, or a part of one
                // cut by the view's edge.
                for line in screen.lines().take(h as usize - 1) {
                    let chars: Vec<char> = line.chars().collect();
                    for run in chars.split(|&c| !formula_char(c)) {
                        let run: String = run.iter().collect();
                        if run.chars().any(|c| ('₀'..='₉').contains(&c)) {
                            assert!(
                                PRISM.corners.iter().any(|k| k.formula.contains(&run)),
                                "{w}×{h}: labels ran together into {run:?}:\n{screen}"
                            );
                        }
                    }
                }
                let status = harness.status();
                assert!(
                    !status.chars().any(|c| ('₀'..='₉').contains(&c)),
                    "{w}×{h}: a label in the status line {status:?}"
                );
                harness.key(KeyCode::Left);
            }
        }
        // The narrow status lines leave the angles out.
        let status = harness.status();
        assert!(w < 80 || status.contains("pitch -89°"), "{status}");
    }
}

#[test]
fn help_lists_every_key_and_esc_closes_it_first() {
    let mut h = Harness::new(100, 40);
    h.key(KeyCode::Char('?'));
    assert_eq!(h.app.ui(), UiState::Help);
    let screen = h.screen();
    for b in BINDINGS.iter().chain(PANEL_BINDINGS) {
        assert!(screen.contains(b.shown), "{:?} missing", b.shown);
        assert!(screen.contains(b.help), "{:?} missing", b.help);
    }
    for gesture in ["drag", "wheel", "click"] {
        assert!(screen.contains(gesture));
    }
    golden("help_100x40", &mask_times(&screen));
    // Keys still act under the help.
    h.key(KeyCode::Char('2'));
    assert!(h.status().contains(" pattern-first "));
    h.key(KeyCode::Esc);
    assert_eq!(h.app.ui(), UiState::Viewing);
    assert!(!h.screen().contains("close the help"));
    h.key(KeyCode::Esc);
    assert_eq!(h.app.ui(), UiState::Quit);
}

#[test]
fn help_on_an_80x24_screen_lists_every_key() {
    let mut h = Harness::new(80, 24);
    h.key(KeyCode::Char('?'));
    let screen = h.screen();
    for b in BINDINGS.iter().chain(PANEL_BINDINGS) {
        assert!(screen.contains(b.help), "{:?} missing at 80×24", b.help);
    }
}

fn golden(name: &str, actual: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/tui")
        .join(format!("{name}.txt"));
    if std::env::var_os("PRISMVIEW_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, actual).unwrap();
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (PRISMVIEW_BLESS=1 writes it)", path.display()));
    assert_eq!(actual, expected, "{} differs", path.display());
}

/// The level the view asks for the unit box at a camera size.
fn level_asked(width: u32, height: u32) -> Level {
    let camera = OrbitView::default().camera(width, height);
    let unit = Aabb {
        min: DVec3::ZERO,
        max: DVec3::ONE,
    };
    prismview::tui::refine::view_level(&camera, unit)
}

#[test]
fn a_smaller_view_draws_the_finer_levels_built_until_its_own_are_built() {
    let mut h = Harness::new(240, 80);
    let built = level_asked(240, 158);
    assert_eq!(h.app.drawn_levels(), [(0, built), (1, built)]);
    h.terminal.backend_mut().resize(120, 40);
    h.draw();
    let next = level_asked(120, 78);
    assert!(next < built);
    assert_eq!(
        h.app.drawn_levels(),
        [(0, built), (1, built)],
        "at once, the levels built for 240×80"
    );
    // Its own levels are built in the background, then drawn: fewer triangles a frame.
    assert!(h.app.settle(Duration::from_secs(30)));
    h.draw();
    assert_eq!(h.app.drawn_levels(), [(0, next), (1, next)]);
    // Much smaller: more than two levels coarser, so a level of its own, or one built
    // already that is at most FINER_LEVELS finer (the pattern's classification builds its
    // fine level in the background, so the pattern may have had no coarsest level drawn).
    h.terminal.backend_mut().resize(20, 5);
    h.draw();
    let (w, h_px) = render_size(Graphics::Halfblock, Rect::new(0, 0, 20, 4), (10, 20));
    let own = level_asked(w, h_px);
    assert!(own.finer(FINER_LEVELS) < built, "{own} {built}");
    let drawn = h.app.drawn_levels();
    assert_eq!(drawn.len(), 2);
    for &(_, level) in drawn {
        assert!(
            own.up_to(own.finer(FINER_LEVELS)).any(|l| l == level),
            "{drawn:?}, own {own}"
        );
    }
}

/// Opened by the test below: until then the box's fine levels cannot be built.
static GATE: AtomicBool = AtomicBool::new(false);

/// The box, with `before(max_error)` run before each tessellation (to make it slow).
struct SlowBox(fn(f64));

impl Surface for SlowBox {
    fn tessellate(&self, max_error: f64) -> Tessellation {
        (self.0)(max_error);
        BoxSolid.tessellate(max_error)
    }
    fn contains(&self, p: DVec3) -> bool {
        BoxSolid.contains(p)
    }
    fn bounds(&self) -> Aabb {
        BoxSolid.bounds()
    }
    fn crossings(&self, o: DVec3, d: DVec3) -> Vec<(f64, bool)> {
        BoxSolid.crossings(o, d)
    }
}

/// The box, whose levels finer than the coarsest wait for [`GATE`] (a slow tessellation).
const GATED_BOX: SlowBox = SlowBox(|max_error| {
    while max_error < COARSEST_ERROR && !GATE.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(2));
    }
});

/// The app on `source` loaded as `prismview` loads it (the sample solid left to build, and
/// given to the app to build), with the real renderer; the sample solid's index and the
/// directory it saves into.
fn deferred_app(source: &SceneSource) -> (App, usize, tempfile::TempDir) {
    let (loaded, pending) = prismview::scene::load_deferred(source).unwrap();
    let k = pending[0].solid;
    let dir = tempfile::tempdir().unwrap();
    let settings = settings(Graphics::Halfblock, dir.path());
    let mut app = App::new(loaded, prismview::render::render, settings);
    app.build_sample_solids(pending);
    (app, k, dir)
}

/// As `prismview` starts: the first picture shows the pattern and the marks while the
/// sample solid is built, the status line says so, and the solid then joins the scene as a
/// full load builds it.
#[test]
fn the_sample_solid_is_built_after_the_first_picture() {
    let source = SceneSource::default();
    let (mut app, k, _dir) = deferred_app(&source);
    let mut terminal = Terminal::new(TestBackend::new(160, 40)).unwrap();
    let status = |t: &Terminal<TestBackend>| {
        let buf = t.backend().buffer();
        (0..160).map(|x| buf[(x, 39)].symbol()).collect::<String>()
    };
    let level = Level::new(2);
    let triangles = |app: &App| app.scene().solids[k].levels.get(level).mesh.triangles.len();
    app.draw(&mut terminal, 1, &mut || false).unwrap();
    assert!(app.building_sample_solids());
    assert!(
        status(&terminal).contains("building sample solid…"),
        "{}",
        status(&terminal)
    );
    let start = std::time::Instant::now();
    while app.is_refining() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the build did not end"
        );
        app.settle(Duration::from_millis(50));
        app.draw(&mut terminal, 1, &mut || false).unwrap();
    }
    assert!(!app.building_sample_solids());
    assert!(
        !status(&terminal).contains("building"),
        "{}",
        status(&terminal)
    );
    let full = prismview::scene::load(&source).unwrap();
    let expected = full.scene.solids[k].levels.get(level).mesh.triangles.len();
    assert!(expected > 0);
    assert_eq!(triangles(&app), expected);
}

/// A sample solid that cannot be built leaves the view on the rest of the scene and says
/// why, naming the file.
#[test]
fn a_sample_solid_that_cannot_be_built_is_named_in_the_status_line() {
    let mut source = SceneSource::default();
    source.sample_solid.degree = 7;
    let (app, k, dir) = deferred_app(&source);
    let mut h = Harness::of(app, dir, 200, 40);
    let status = h.status();
    assert!(
        status.contains("not built: demo-samples.csv: cannot build the sample solid"),
        "{status}"
    );
    assert!(!h.app.building_sample_solids());
    assert!(h.app.scene().solids[k].surface().bounds().is_empty());
    // The view goes on: the pattern is drawn and the keys work.
    assert!(!h.app.scene().solids[0]
        .levels
        .get(Level::COARSEST)
        .mesh
        .triangles
        .is_empty());
    h.key(KeyCode::Char('m'));
    assert_ne!(h.app.ui(), UiState::Quit);
}

/// Two sample files whose solids cannot be built: the status line names both, the first
/// reason after them.
#[test]
fn every_sample_file_whose_solid_cannot_be_built_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut source = SceneSource::default();
    for name in ["first.csv", "second.csv"] {
        let path = dir.path().join(name);
        std::fs::write(&path, prismview::scene::load::DEMO_SAMPLES).unwrap();
        source.samples.push(path);
    }
    source.sample_solid.degree = 7;
    let (app, _, app_dir) = deferred_app(&source);
    let mut h = Harness::of(app, app_dir, 240, 40);
    let status = h.status();
    assert!(
        status.contains("2 sample solids not built (")
            && status.contains("first.csv, ")
            && status.contains("second.csv): ")
            && status.contains("cannot build the sample solid"),
        "{status}"
    );
    assert!(!h.app.building_sample_solids());
    h.key(KeyCode::Char('m'));
    assert_ne!(h.app.ui(), UiState::Quit);
}

#[test]
fn the_first_picture_does_not_wait_for_the_fine_levels() {
    let mut scene = scene();
    scene.solids[1] = SceneSolid::new("slow", SolidKind::Samples, Arc::new(GATED_BOX));
    let dir = tempfile::tempdir().unwrap();
    let mut app = App::new(scene, gradient, settings(Graphics::Halfblock, dir.path()));
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let status = |t: &Terminal<TestBackend>| {
        let buf = t.backend().buffer();
        (0..120).map(|x| buf[(x, 39)].symbol()).collect::<String>()
    };
    // Draws as the event loop does: each time the background finishes something.
    let mut draw_until = |app: &mut App, what: &str, done: &dyn Fn(&App) -> bool| {
        let start = std::time::Instant::now();
        loop {
            app.draw(&mut terminal, 1, &mut || false).unwrap();
            if done(app) {
                return status(&terminal);
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "waiting for {what}"
            );
            app.settle(Duration::from_millis(20));
        }
    };
    let built = level_asked(120, 78);
    let s = draw_until(&mut app, "a picture of both", &|a| {
        a.drawn_levels().len() == 2
    });
    let coarsest = Level::COARSEST;
    // The slow one at its coarsest; the box at whichever level is built first: its coarsest
    // from the view's thread, or a fine one that the classification (started with the app,
    // sharing the level cache) built before it, as on a loaded machine.
    let drawn = app.drawn_levels().to_vec();
    assert_eq!(drawn[1], (1, coarsest), "the coarsest first");
    let classified = Level::for_error(prismview::analysis::classify::CLASSIFY_MAX_ERROR);
    assert!(
        drawn[0] == (0, coarsest) || drawn[0] == (0, classified),
        "{drawn:?}"
    );
    assert!(s.contains("refining…"), "{s}");
    let s = draw_until(&mut app, "the pattern refined", &|a| {
        a.drawn_levels()[0] == (0, built)
    });
    // The slow one is still shown at its coarsest.
    assert_eq!(app.drawn_levels(), [(0, built), (1, coarsest)]);
    assert!(s.contains("refining…") && s.contains("24 tri"), "{s}");
    // Keys act while the fine level is being built.
    app.handle_key(KeyEvent::new(KeyCode::Right, KeyModifiers::NONE));
    let s = draw_until(&mut app, "the turn", &|_| true);
    assert!(s.contains("yaw 25°") && s.contains("refining…"), "{s}");
    assert!(app.is_refining());
    GATE.store(true, Ordering::SeqCst);
    let s = draw_until(&mut app, "the fine level", &|a| !a.is_refining());
    assert_eq!(app.drawn_levels(), [(0, built), (1, built)]);
    assert!(
        !s.contains("refining…") && !s.contains("tessellating…"),
        "{s}"
    );
}

#[test]
fn q_quits_while_a_tessellation_runs() {
    // Never finishes a fine level: quitting must not wait for it.
    let stuck = SlowBox(|max_error| {
        if max_error < COARSEST_ERROR {
            std::thread::sleep(Duration::from_secs(3600));
        }
    });
    let scene = Scene {
        solids: vec![SceneSolid::new("stuck", SolidKind::Mesh, Arc::new(stuck))],
        samples: Vec::new(),
        ..Scene::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut app = App::new(scene, gradient, settings(Graphics::Halfblock, dir.path()));
    let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let start = std::time::Instant::now();
    while app.drawn_levels().is_empty() {
        app.draw(&mut terminal, 1, &mut || false).unwrap();
        app.settle(Duration::from_millis(20));
        assert!(start.elapsed() < Duration::from_secs(30));
    }
    app.draw(&mut terminal, 1, &mut || false).unwrap();
    assert!(app.is_refining());
    app.handle_key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE));
    assert_eq!(app.ui(), UiState::Quit);
    // Dropping the app (as `run` does on quit) does not join the stuck thread.
    let t = std::time::Instant::now();
    drop(app);
    assert!(t.elapsed() < Duration::from_secs(1));
}

#[test]
fn q_quits() {
    let mut h = Harness::new(30, 10);
    h.key(KeyCode::Char('q'));
    assert_eq!(h.app.ui(), UiState::Quit);
}

#[test]
fn tiny_terminals_get_a_message() {
    for (w, h) in [(1, 1), (2, 1), (5, 3), (19, 10), (80, 3), (20, 4)] {
        let mut t = Harness::new(w, h);
        t.key(KeyCode::Right);
        t.key(KeyCode::Char('?'));
        let screen = t.screen();
        if w < 20 || h < 4 {
            assert!(screen.starts_with('p'), "{w}×{h}: {screen:?}");
            assert!(!screen.contains('▀'), "{w}×{h}");
        } else {
            assert!(t.status().contains("physical"), "{w}×{h}: {}", t.status());
        }
    }
}

#[test]
fn names_from_files_are_sanitized() {
    let mut h = Harness::new(120, 40);
    h.key(KeyCode::Tab);
    assert!(
        h.status().contains("▸ Norilsk trend ×1.00"),
        "{}",
        h.status()
    );
    h.key(KeyCode::Tab);
    let s = h.status();
    assert!(s.contains("▸ evil[2Jname ×1.00"), "{s}");
    assert!(!h.screen().chars().any(|c| c.is_control() && c != '\n'));
    h.key(KeyCode::Tab);
    assert!(h.status().contains("all solids"));
}

#[test]
fn selection_hides_solids_and_changes_density() {
    let mut h = Harness::new(160, 40);
    h.key(KeyCode::Tab);
    h.key(KeyCode::Char(' '));
    assert!(h.status().contains("hidden"), "{}", h.status());
    assert!(h.status().contains("12 tri"), "{}", h.status());
    h.key(KeyCode::Char(']'));
    assert!(h.status().contains("×1.26 hidden"), "{}", h.status());
    assert!((h.app.scene().solids[0].density - 1.259921).abs() < 1e-6);
    h.key(KeyCode::BackTab);
    h.key(KeyCode::Char('['));
    h.key(KeyCode::Char('['));
    h.key(KeyCode::Char('['));
    assert!(h.status().contains("all solids ×0.50"), "{}", h.status());
    assert!((h.app.options().density_scale - 0.5).abs() < 1e-12);
    h.key(KeyCode::Char(' '));
    assert!(
        h.status().contains("24 tri"),
        "all shown again: {}",
        h.status()
    );
    h.key(KeyCode::Char('e'));
    h.key(KeyCode::Char('i'));
    assert!(h.app.options().specular && !h.app.options().icons);
}

/// `f` aims the view at the data (the samples, here: the box solids have no mesh) at zoom 1
/// from where it looks; `r` brings back the start's view, visibility and densities.
#[test]
fn f_fits_the_data_and_r_resets_view_visibility_and_densities() {
    let mut h = Harness::new(160, 40);
    let start = h.app.camera_at(100, 80);
    h.key(KeyCode::Tab);
    h.key(KeyCode::Char(' '));
    h.key(KeyCode::Char(']'));
    h.key(KeyCode::Tab);
    h.key(KeyCode::Tab);
    h.key(KeyCode::Char('['));
    h.key(KeyCode::Char('+'));
    h.key(KeyCode::Char('+'));
    h.key(KeyCode::Left);
    h.key(KeyCode::Char('f'));
    let focus = h.app.scene().focus();
    let fitted = h.app.camera_at(100, 80);
    assert!(h.status().contains("yaw 35° pitch 20°"), "{}", h.status());
    assert!(h.status().contains("zoom 1.00"), "{}", h.status());
    assert!(
        fitted.target.distance(focus.centre) < 1e-12,
        "{fitted:?} {focus:?}"
    );
    assert!(
        fitted.target.distance(start.target) > 0.05,
        "the samples' centre is not the prism's"
    );
    h.key(KeyCode::Char('r'));
    assert_eq!(h.app.camera_at(100, 80), start);
    let solids = &h.app.scene().solids;
    assert!(solids.iter().all(|s| s.visible && s.density == 1.0));
    assert_eq!(h.app.options().density_scale, 1.0);
}

#[test]
fn s_saves_a_new_png_and_says_where() {
    let mut h = Harness::new(120, 40);
    h.key(KeyCode::Char('s'));
    assert!(
        h.status().contains("rendering a 64×48 PNG…"),
        "{}",
        h.status()
    );
    h.draw();
    let first = h.dir().join("prismview-0001.png");
    assert!(h.status().contains("saved"), "{}", h.status());
    assert!(
        h.status().contains("prismview-0001.png (64×48)"),
        "{}",
        h.status()
    );
    assert_eq!(png_size(&first), (64, 48));
    h.key(KeyCode::Char('s'));
    assert!(h.dir().join("prismview-0002.png").exists());
    // The message lasts until the next key.
    h.key(KeyCode::Left);
    assert!(!h.status().contains("saved"));
    // Presses during a save are queued, and each is saved in turn.
    h.app.apply(Action::SavePng);
    h.app.apply(Action::SavePng);
    h.app
        .draw_screen(&mut h.terminal, 1, &mut || false)
        .unwrap();
    assert!(h.status().contains("(1 more queued)"), "{}", h.status());
    h.draw();
    h.draw();
    for n in [3, 4] {
        let path = h.dir().join(format!("prismview-{n:04}.png"));
        assert_eq!(png_size(&path), (64, 48), "{}", path.display());
    }
    assert!(!h.dir().join("prismview-0005.png").exists());
}

#[test]
fn g_cycles_the_graphics_and_sextants_draw_two_colour_cells() {
    let mut h = Harness::new(80, 20);
    h.key(KeyCode::Char('g'));
    assert_eq!(h.app.graphics(), Graphics::Sextant);
    assert!(h.status().contains("sextant"));
    let buf = h.terminal.backend().buffer();
    let sextants = (0..80)
        .flat_map(|x| (1..19).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            let c = buf[(x as u16, y as u16)].symbol().chars().next().unwrap();
            ('\u{1FB00}'..='\u{1FB3B}').contains(&c) || "▌▐█ ".contains(c)
        })
        .count();
    // Every other cell holds a letter of a label or tick, or a marker.
    assert!(sextants > 80 * 18 - 150, "{sextants} sextant cells");
    h.key(KeyCode::Char('g'));
    assert_eq!(h.app.graphics(), Graphics::Sixel);
    h.key(KeyCode::Char('g'));
    assert_eq!(h.app.graphics(), Graphics::Halfblock);
}

#[test]
fn sixel_pictures_are_written_beside_ratatui() {
    let mut h = Harness::with(100, 40, Graphics::Sixel);
    let mut out = Vec::new();
    assert!(h.app.write_pending_image(&mut out).unwrap());
    let s = String::from_utf8_lossy(&out);
    // Cursor to the view's top-left, then DCS with the raster size 100·10 × 39·20.
    assert!(
        s.contains("\x1b[1;1H\x1bP0;1;0q\"1;1;1000;780"),
        "{:?}",
        &s[..60]
    );
    assert!(s.contains("\x1b\\"));
    assert!(
        !h.app.write_pending_image(&mut out).unwrap(),
        "written once"
    );
    assert!(h.status().contains("sixel"));
    // The help hides the picture; closing it brings a new one.
    h.key(KeyCode::Char('?'));
    assert!(h.screen().contains("this help"));
    h.key(KeyCode::Char('?'));
    assert!(h.app.write_pending_image(&mut Vec::new()).unwrap());
}

#[test]
fn kitty_pictures_replace_in_place_and_leave_under_the_help() {
    let mut h = Harness::with(100, 40, Graphics::Kitty);
    let mut out = Vec::new();
    assert!(h.app.write_pending_image(&mut out).unwrap());
    let s = String::from_utf8_lossy(&out).to_string();
    // Scaled by the terminal to the view's 100×39 cells, under the same ids every frame.
    assert!(
        s.contains("\x1b[1;1H\x1b_Ga=T,f=24,o=z,s=1000,v=780,c=100,r=39,i="),
        "{}",
        &s[..80]
    );
    assert!(s.contains(",p=1,q=2,C=1,m=1;"));
    let id = s
        .split("i=")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .to_string();
    h.key(KeyCode::Right);
    let mut again = Vec::new();
    h.app.write_pending_image(&mut again).unwrap();
    assert!(String::from_utf8_lossy(&again).contains(&format!("i={id},p=1,")));
    h.key(KeyCode::Char('?'));
    let mut gone = Vec::new();
    assert!(h.app.write_pending_image(&mut gone).unwrap());
    let gone = String::from_utf8_lossy(&gone).to_string();
    assert!(
        gone.contains(&format!("\x1b_Ga=d,d=I,i={id},q=2\x1b\\")),
        "{gone:?}"
    );
    assert!(h.screen().contains("this help"));
}

#[test]
fn dragging_orbits_and_a_click_names_a_sample() {
    let mut h = Harness::new(100, 40);
    h.mouse(MouseEventKind::Down(MouseButton::Left), 50, 20);
    h.mouse(MouseEventKind::Drag(MouseButton::Left), 60, 20);
    h.mouse(MouseEventKind::Up(MouseButton::Left), 60, 20);
    // 10 of 100 columns: 27° to the right, so the yaw goes down.
    assert!(h.status().contains("yaw 3° pitch 20°"), "{}", h.status());
    h.mouse(MouseEventKind::ScrollUp, 60, 20);
    assert!(h.status().contains("zoom 1.15"), "{}", h.status());
    h.key(KeyCode::Char('r'));
    // The prism's centre is where the first sample is; the view's centre cell shows it.
    let (x, y) = (50, 39 / 2);
    h.mouse(MouseEventKind::Down(MouseButton::Left), x, y);
    h.mouse(MouseEventKind::Up(MouseButton::Left), x, y);
    let s = h.status();
    assert!(
        s.contains("◉ TK-7]52;c;x · Cr# 0.500 Fe3# 0.333 Fe2# 0.500"),
        "{s}"
    );
    assert_eq!(h.app.picked(), Some(0));
    // A click away from every sample lets the selection go.
    h.mouse(MouseEventKind::Down(MouseButton::Left), 2, 2);
    h.mouse(MouseEventKind::Up(MouseButton::Left), 2, 2);
    assert_eq!(h.app.picked(), None);
    assert!(!h.status().contains('◉'), "{}", h.status());
}

#[test]
fn a_fixed_camera_is_kept_until_steered() {
    let dir = tempfile::tempdir().unwrap();
    let camera = OrbitView {
        yaw_deg: -60.0,
        pitch_deg: 10.0,
        zoom: 2.0,
        orthographic: false,
        ..OrbitView::default()
    }
    .camera(800, 600);
    let mut s = settings(Graphics::Halfblock, dir.path());
    s.camera = Some(camera);
    let mut app = App::new(scene(), gradient, s);
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    app.draw(&mut terminal, 1, &mut || false).unwrap();
    let status = |t: &Terminal<TestBackend>| {
        let b = t.backend().buffer();
        (0..120).map(|x| b[(x, 39)].symbol()).collect::<String>()
    };
    assert!(
        status(&terminal).contains("yaw -60° pitch 10° │ zoom 2.00"),
        "{}",
        status(&terminal)
    );
    app.handle_event(Event::Key(KeyEvent::new(
        KeyCode::Char('h'),
        KeyModifiers::NONE,
    )));
    app.draw(&mut terminal, 1, &mut || false).unwrap();
    assert!(
        status(&terminal).contains("yaw -55° pitch 10° │ zoom 2.00"),
        "{}",
        status(&terminal)
    );
}
