//! The terminal app (DESIGN.md §9): the view of the scene fills the terminal above a status
//! line, steered by keys and the mouse, drawn by one of four graphics encoders; panels beside
//! or below it list the samples, draw the binary diagrams and the skipped rows.
//!
//! ```text
//! detect (probe, env hints) ──► run (terminal session, signals, event loop, pacing)
//!   └──► app (state, intents; layout and focus, samples, prompt) ◄── keymap (keys → actions)
//!          ├──► task: verdicts (classification, outlines), opening files — off the input thread
//!          └──► app::draw: refine (the scheduler; worker, the tessellation thread; policy,
//!                                  the level each solid is asked for and drawn at)
//!                          worker (render off the input thread) ──► highlight (the selection)
//!                            ──► canvas (fit to the grid,
//!                            encode::{halfblock, sextant, sixel, kitty, ansi256, resample})
//!          └──► app::widgets (view, legend, status line, help; panels, diagrams;
//!                             annotate: markers and labels in text) ──► backend
//!          └──► snapshot (PNG, CSV and camera JSON under new names)
//! ```
//!
//! The renderer reaches the app as a [`RenderFn`], so tests drive the app with a cheap double.

pub mod annotate;
pub mod app;
pub mod backend;
pub mod canvas;
pub mod detect;
pub mod encode;
pub mod highlight;
pub mod input;
pub mod keymap;
pub mod legend;
pub mod refine;
pub mod run;
pub mod sanitize;
pub mod snapshot;
pub mod task;
pub mod terminal;
pub mod verdicts;
pub mod worker;

pub use app::{App, AppSettings, UiState};
pub use canvas::RenderFn;
pub use detect::{Capabilities, ColorChoice, GraphicsChoice};
pub use encode::{ColorDepth, Graphics};
pub use run::{run, Launch};
