//! `prismview [view]`: the interactive terminal view (DESIGN.md §9).

use super::UsageError;
use crate::scene::{LoadedScene, PendingSampleSolid};
use crate::tui;

/// What `prismview view` is called with: the starting view, render options, graphics and
/// colour choices, `--png-size` and `--fps` (see [`tui::Launch`] for each field).
pub use crate::tui::Launch as ViewArgs;

/// The highest frame-rate cap: above it frames only queue up behind the terminal.
pub const MAX_FPS: u32 = 240;

/// An `--fps` within 1 … [`MAX_FPS`], else bad usage (checked as the command line is
/// parsed, and again by [`run`]).
pub fn check_fps(fps: u32) -> Result<u32, UsageError> {
    if (1..=MAX_FPS).contains(&fps) {
        Ok(fps)
    } else {
        Err(UsageError(format!("--fps {fps} is outside 1 … {MAX_FPS}")))
    }
}

/// Runs the terminal view of `scene` (its sample tables give the table, the classification
/// CSV and the skipped rows; the `pending` sample solids are built as it shows the rest)
/// until the user quits. A signal (SIGTERM, SIGHUP,
/// SIGINT) also ends it, as the error [`tui::run::Stopped`], after the terminal is restored.
pub fn run(
    args: &ViewArgs,
    scene: LoadedScene,
    pending: Vec<PendingSampleSolid>,
) -> anyhow::Result<()> {
    let (w, h) = args.png_size;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(UsageError(format!("--png-size {w}x{h} is outside 1x1 … 16384x16384")).into());
    }
    check_fps(args.fps)?;
    tui::run(scene, pending, crate::render::render, args)
}
