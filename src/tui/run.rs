//! The event loop, built for slow links: nothing is drawn unless something changed; every
//! input event already waiting is handled before the next picture (a held arrow key or a drag
//! costs one picture per frame, not one per event); pictures come at most `fps` times a
//! second; while the view moves and full pictures are too slow for the frame budget (a slow
//! renderer or a slow link, whose writes block), pictures are rendered coarser, and the full
//! picture follows once the view rests. Tessellations are built in the background (see
//! `refine`); each one finished brings a redraw.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use anyhow::Context;
use crossterm::event::{Event, KeyCode, KeyModifiers};
use ratatui::backend::Backend;
use ratatui::Terminal;

use super::app::{App, AppSettings, UiState};
use super::canvas::RenderFn;
use super::detect::{self, ColorChoice, EnvHints, GraphicsChoice};
use super::input::Input;
use super::keymap::{action_for, Action};
use super::terminal::{Session, Signals};
use crate::render::RenderOptions;
use crate::scene::{Camera, LoadedScene, OrbitView, PendingSampleSolid, SceneSource};

/// How long the view must rest before the full picture replaces a coarse one.
pub const REFINE_DELAY: Duration = Duration::from_millis(150);
/// How often an idle loop looks at the signal flags.
const IDLE_POLL: Duration = Duration::from_millis(100);
/// How often a loop waiting for the background's tessellations looks for them.
const REFINE_POLL: Duration = Duration::from_millis(20);
/// Events handled at most before a picture, so a flood (a paste) cannot starve the screen.
const MAX_EVENTS_PER_FRAME: usize = 256;
/// The coarsest preview: 1/4 of the resolution in each direction.
const MAX_FACTOR: u32 = 4;

/// How the terminal app is started (`commands::view::ViewArgs` is this struct).
#[derive(Debug, Clone)]
pub struct Launch {
    /// The starting orbit (`--yaw --pitch --zoom --ortho`); `r` returns to it.
    pub view: OrbitView,
    /// A camera JSON (`--camera`), shown until the user steers; it overrides `view`.
    pub camera: Option<Camera>,
    pub options: RenderOptions,
    pub graphics: GraphicsChoice,
    pub color: ColorChoice,
    /// Size in pixels of the PNGs that `s` saves (`--png-size`, default 1600×1200).
    pub png_size: (u32, u32),
    /// Most pictures a second (`--fps`, default 30).
    pub fps: u32,
    /// How `O` loads files: the sample solid's and the reader's options of the command line
    /// (its file lists are not used).
    pub open: SceneSource,
}

impl Launch {
    pub const DEFAULT_PNG_SIZE: (u32, u32) = (1600, 1200);
    pub const DEFAULT_FPS: u32 = 30;
}

impl Default for Launch {
    fn default() -> Self {
        Launch {
            view: OrbitView::default(),
            camera: None,
            options: RenderOptions::default(),
            graphics: GraphicsChoice::Auto,
            color: ColorChoice::Auto,
            png_size: Self::DEFAULT_PNG_SIZE,
            fps: Self::DEFAULT_FPS,
            open: SceneSource::default(),
        }
    }
}

/// The app stopped because a signal arrived (the terminal has been restored).
#[derive(Debug, thiserror::Error)]
#[error("stopped by {0}")]
pub struct Stopped(pub &'static str);

/// Runs the app on the controlling terminal until the user quits or a signal arrives; the
/// terminal is restored in every case. The `pending` sample solids are built in the
/// background from the start, so the first picture shows the rest of the scene at once.
pub fn run(
    scene: LoadedScene,
    pending: Vec<PendingSampleSolid>,
    render: RenderFn,
    launch: &Launch,
) -> anyhow::Result<()> {
    if !std::io::stdout().is_terminal() {
        anyhow::bail!(
            "the view needs a terminal on standard output (use `prismview render` to write a PNG)"
        );
    }
    let signals = Signals::register().context("installing signal handlers")?;
    let session = Session::start().context("putting the terminal in raw mode")?;
    let os_cell_px = crossterm::terminal::window_size()
        .ok()
        .filter(|w| w.width > 0 && w.height > 0 && w.columns > 0 && w.rows > 0)
        .map(|w| (w.width / w.columns, w.height / w.rows));
    let env = EnvHints::from_env();
    let reply = if detect::needs_probe(launch.graphics, os_cell_px.is_some(), &env) {
        let query = detect::probe_query(&env);
        Some(detect::probe(query, detect::PROBE_TIMEOUT).context("probing the terminal")?)
    } else {
        None
    };
    let capabilities = detect::decide(
        launch.graphics,
        launch.color,
        &env,
        reply.as_ref(),
        os_cell_px,
    );
    let mut terminal = session
        .enter_screen()
        .context("entering the alternate screen")?;
    let settings = AppSettings {
        view: launch.view,
        camera: launch.camera.clone(),
        options: launch.options.clone(),
        capabilities,
        png_size: launch.png_size,
        png_dir: std::env::current_dir().context("the working directory")?,
        open: launch.open.clone(),
    };
    let mut app = App::new(scene, render, settings);
    app.build_sample_solids(pending);
    let result = event_loop(&mut terminal, &mut app, &signals, launch.fps);
    app.hide_image();
    let _ = app.write_pending_image(terminal.backend_mut());
    drop(session);
    result
}

/// Decides how coarse a picture may be while the view moves.
#[derive(Debug, Clone, Copy)]
pub struct Pacing {
    budget: Duration,
    /// The last full picture's cost: render, encode and write.
    full_cost: Option<Duration>,
    /// The cost of the last preview at each factor since that full picture.
    preview_cost: [Option<Duration>; MAX_FACTOR as usize + 1],
}

impl Pacing {
    pub fn new(fps: u32) -> Pacing {
        Pacing {
            budget: Duration::from_secs_f64(1.0 / fps.clamp(1, 240) as f64),
            full_cost: None,
            preview_cost: [None; MAX_FACTOR as usize + 1],
        }
    }

    pub fn budget(&self) -> Duration {
        self.budget
    }

    pub fn record(&mut self, factor: u32, cost: Duration) {
        match factor {
            0 | 1 => {
                self.full_cost = Some(cost);
                self.preview_cost = [None; MAX_FACTOR as usize + 1];
            }
            f => self.preview_cost[f.min(MAX_FACTOR) as usize] = Some(cost),
        }
    }

    /// The smallest factor (1…4) whose picture takes at most half the frame budget: as the
    /// last preview at that factor took, or else about 1/factor² of a full one (pixels; a
    /// mesh's triangles do not shrink with them, which the measured previews show).
    pub fn preview_factor(&self) -> u32 {
        let Some(full) = self.full_cost else {
            return 1;
        };
        (1..=MAX_FACTOR)
            .find(|&f| {
                let cost = match f {
                    1 => full,
                    f => self.preview_cost[f as usize].unwrap_or(full / (f * f)),
                };
                cost <= self.budget / 2
            })
            .unwrap_or(MAX_FACTOR)
    }
}

/// Drops the kitty probe's answer when it arrives after the probe gave up (a slow link):
/// crossterm reads `ESC _` as Alt-`_` and the rest as keys up to `ESC \` (Alt-`\`), which must
/// not turn into commands.
#[derive(Debug, Default)]
pub struct LateReplyFilter {
    inside: bool,
}

impl LateReplyFilter {
    pub fn pass(&mut self, event: &Event) -> bool {
        let Event::Key(k) = event else {
            return true;
        };
        let alt = k.modifiers.contains(KeyModifiers::ALT);
        match k.code {
            KeyCode::Char('_') if alt => self.inside = true,
            KeyCode::Char('\\') if alt && self.inside => {
                self.inside = false;
                return false;
            }
            _ => {}
        }
        !self.inside
    }
}

/// Whether an event asks to quit whatever else is going on (`q`, Ctrl-C; only Ctrl-C while
/// the user `typing` into the prompt): the only keys acted on while a render is still running.
fn is_quit(event: &Event, typing: bool) -> bool {
    let Event::Key(k) = event else {
        return false;
    };
    let ctrl_c = k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
    ctrl_c || (!typing && action_for(*k) == Some(Action::Quit))
}

/// Handles events and draws until the user quits or a signal arrives.
pub fn event_loop<B: Backend + Write>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    signals: &Signals,
    fps: u32,
) -> anyhow::Result<()>
where
    B::Error: Send + Sync + 'static,
{
    let mut pacing = Pacing::new(fps);
    let mut filter = LateReplyFilter::default();
    let mut input = Input::default();
    let mut next_frame = Instant::now();
    let mut refine_at: Option<Instant> = None;
    // Events that came while a render ran, handled after it in their order.
    let mut waiting: Vec<Event> = Vec::new();
    loop {
        if let Some(name) = signals.caught() {
            return Err(Stopped(name).into());
        }
        app.collect_refined();
        if app.tessellation_failed() {
            anyhow::bail!("tessellating a solid failed (the reason is printed above)");
        }
        let now = Instant::now();
        let poll = if app.is_refining() {
            REFINE_POLL
        } else {
            IDLE_POLL
        };
        let wake = match (app.is_dirty(), refine_at) {
            (true, _) => next_frame,
            (false, Some(t)) => t,
            (false, None) => now + poll,
        };
        let mut ready = !waiting.is_empty();
        if !ready {
            ready = input.poll(wake.saturating_duration_since(now).min(poll))?;
        }
        if ready {
            for e in waiting.drain(..) {
                app.handle_event(e);
            }
            for _ in 0..MAX_EVENTS_PER_FRAME {
                if !input.poll(Duration::ZERO)? {
                    break;
                }
                let e = input.read()?;
                if filter.pass(&e) {
                    app.handle_event(e);
                }
            }
        }
        if app.ui() == UiState::Quit {
            return Ok(());
        }
        let now = Instant::now();
        let refine = refine_at.is_some_and(|t| now >= t);
        if (app.is_dirty() && now >= next_frame) || refine {
            let factor = if app.is_moving(now, REFINE_DELAY) {
                pacing.preview_factor()
            } else {
                1
            };
            let typing = app.is_typing();
            let mut interrupt = || {
                if signals.caught().is_some() {
                    return true;
                }
                while let Ok(true) = input.poll(Duration::ZERO) {
                    let Ok(e) = input.read() else { break };
                    if !filter.pass(&e) {
                        continue;
                    }
                    if is_quit(&e, typing) {
                        return true;
                    }
                    waiting.push(e);
                }
                false
            };
            app.draw_screen(terminal, factor, &mut interrupt)?;
            app.write_pending_image(terminal.backend_mut())?;
            pacing.record(factor, now.elapsed());
            app.run_jobs(&mut interrupt);
            next_frame = now + pacing.budget();
            refine_at = (factor > 1).then(|| Instant::now() + REFINE_DELAY);
        }
    }
}

#[cfg(test)]
mod tests {
    use crossterm::event::KeyEvent;

    use super::*;

    #[test]
    fn previews_are_coarse_only_when_full_pictures_are_slow() {
        let mut p = Pacing::new(30);
        assert_eq!(p.preview_factor(), 1);
        p.record(1, Duration::from_millis(5));
        assert_eq!(p.preview_factor(), 1);
        p.record(1, Duration::from_millis(40));
        assert_eq!(p.preview_factor(), 2);
        p.record(2, Duration::from_millis(1));
        assert_eq!(p.preview_factor(), 2, "a cheap preview keeps its factor");
        p.record(2, Duration::from_millis(30));
        assert_eq!(p.preview_factor(), 3, "a slow one steps down");
        p.record(1, Duration::from_millis(40));
        assert_eq!(p.preview_factor(), 2, "a full picture starts over");
        p.record(1, Duration::from_secs(2));
        assert_eq!(p.preview_factor(), 4);
    }

    #[test]
    fn a_late_kitty_answer_is_not_taken_as_keys() {
        let key = |c: char, m: KeyModifiers| Event::Key(KeyEvent::new(KeyCode::Char(c), m));
        let mut f = LateReplyFilter::default();
        let alt = KeyModifiers::ALT;
        let none = KeyModifiers::NONE;
        assert!(f.pass(&key('4', none)));
        let reply = [
            key('_', alt),
            key('G', none),
            key('i', none),
            key('3', none),
        ];
        assert!(reply.iter().all(|e| !f.pass(e)));
        assert!(!f.pass(&key('\\', alt)));
        assert!(f.pass(&key('q', none)));
        assert!(
            f.pass(&key('\\', alt)),
            "outside a reply Alt-\\ is just a key"
        );
    }
}
