//! The terminal app (DESIGN.md §9): the view of the scene fills the terminal above a status
//! line, steered by keys and the mouse, drawn by one of four graphics encoders.
//!
//! ```text
//! detect ──► run (terminal session, signals, event loop, pacing)
//!              └──► app (state, intents) ──► keymap (keys → actions)
//!                     └──► canvas (render → resample → encode) ──► encode::{halfblock, sextant, sixel, kitty}
//!                     └──► widgets (view, status line, help)
//! ```
//!
//! The renderer reaches the app as a [`RenderFn`], so tests drive the app with a cheap double.

pub mod app;
pub mod backend;
pub mod canvas;
pub mod detect;
mod draw;
pub mod encode;
pub mod keymap;
pub mod legend;
pub mod run;
pub mod sanitize;
pub mod snapshot;
pub mod terminal;
pub mod widgets;
pub mod worker;

pub use app::{App, AppSettings, UiState};
pub use canvas::RenderFn;
pub use detect::{Capabilities, ColorChoice, GraphicsChoice};
pub use encode::{ColorDepth, Graphics};
pub use run::{run, Launch};
