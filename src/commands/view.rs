//! `prismview [view]`: the interactive terminal view (DESIGN.md §9).

use super::UsageError;
use crate::scene::Scene;
use crate::tui;

/// What `prismview view` is called with: the starting view, render options, graphics and
/// colour choices, `--png-size` and `--fps` (see [`tui::Launch`] for each field).
pub use crate::tui::Launch as ViewArgs;

/// Runs the terminal view of `scene` until the user quits. A signal (SIGTERM, SIGHUP,
/// SIGINT) also ends it, as the error [`tui::run::Stopped`], after the terminal is restored.
pub fn run(args: &ViewArgs, scene: Scene) -> anyhow::Result<()> {
    let (w, h) = args.png_size;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(UsageError(format!("--png-size {w}x{h} is outside 1x1 … 16384x16384")).into());
    }
    if args.fps == 0 {
        return Err(UsageError("--fps must be at least 1".into()).into());
    }
    tui::run(scene, crate::render::render, args)
}
