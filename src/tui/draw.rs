//! One screen update: announce slow work, paint the view, draw the widgets, then run what was
//! waiting for the announcement.

use std::time::Instant;

use ratatui::backend::Backend;
use ratatui::layout::{Position, Rect};
use ratatui::Terminal;

use super::app::{App, Job, UiState};
use super::canvas::PaintTarget;
use super::legend;
use super::widgets::Screen;
use super::worker;
use crate::render::lod;
use crate::scene::{Camera, Mode};
use crate::solid::TessellationLevels;

/// How many levels finer than asked a cached tessellation may be and still be used (each
/// level about doubles the triangles along each direction of the surface).
const FINER_LEVELS: u32 = 2;

impl App {
    /// Writes what the image protocols have pending (see [`Canvas::write_pending`]).
    ///
    /// [`Canvas::write_pending`]: super::canvas::Canvas::write_pending
    pub fn write_pending_image(&mut self, out: &mut impl std::io::Write) -> std::io::Result<bool> {
        self.canvas.write_pending(out)
    }

    /// Removes a kitty picture from the screen with the next [`App::write_pending_image`].
    pub fn hide_image(&mut self) {
        self.canvas.hide_image();
    }

    /// Seconds the last picture spent tessellating (a one-off cost, not a frame cost).
    pub fn last_tessellate_s(&self) -> f64 {
        self.canvas.stats().tessellate_s
    }

    /// Paints the view and draws the screen. `factor` > 1 renders at that fraction of the
    /// resolution (while the view moves), at the tessellation levels of the full picture, so
    /// that a preview never waits for a new tessellation.
    ///
    /// Renders run on a worker; while one runs, `interrupt` is asked every few milliseconds
    /// whether to give up (the user quit, a signal came): then the app quits.
    pub fn draw<B: Backend>(
        &mut self,
        terminal: &mut Terminal<B>,
        factor: u32,
        interrupt: &mut dyn FnMut() -> bool,
    ) -> Result<(), B::Error> {
        if std::mem::take(&mut self.clear_screen) {
            terminal.clear()?;
        }
        let size = terminal.size()?;
        let screen = Screen::of(Rect::from((Position::ORIGIN, size)));
        self.last_view = screen.view;
        let show_picture = self.graphics.is_cells() || self.ui != UiState::Help;
        if let (Some(area), true) = (screen.view, show_picture) {
            let full = PaintTarget {
                graphics: self.graphics,
                area,
                cell_px: self.cell_px,
                factor: 1,
            };
            let (w, h) = full.render_size();
            let mut levels = self.levels_for(&self.camera_at(w, h));
            let mut options = self.options.clone();
            // The cell encoders draw the legend in text (see `legend`).
            options.legend &= !self.graphics.is_cells();
            if options.max_error.is_none() {
                if let Some(l) = self.cached_level(&levels) {
                    // A finer level already built beats waiting for the one asked for.
                    options.max_error = Some(TessellationLevels::level_error(l));
                    levels.iter_mut().for_each(|(_, level)| *level = l);
                } else if factor > 1 {
                    // A preview keeps the full picture's levels (no level of its own).
                    options.max_error = levels
                        .iter()
                        .map(|&(_, l)| TessellationLevels::level_error(l))
                        .reduce(f64::max);
                }
            }
            if levels.iter().any(|l| !self.seen_levels.contains(l)) {
                // Tessellating can take seconds: say so on the screen first.
                let note = self.message.replace("tessellating the solids…".into());
                terminal.draw(|f| f.render_widget(&*self, f.area()))?;
                self.message = note;
            }
            let target = PaintTarget { factor, ..full };
            let (rw, rh) = target.render_size();
            let camera = self.camera_at(rw, rh);
            let t0 = Instant::now();
            let rendered =
                worker::render(self.render, &self.scene, camera.clone(), options, interrupt);
            let Some(frame) = rendered else {
                self.ui = UiState::Quit;
                return Ok(());
            };
            self.thickness_top =
                (self.options.mode == Mode::Thickness).then(|| legend::thickness_top(&frame));
            self.canvas.paint(&frame, camera, t0.elapsed(), &target);
            self.seen_levels.extend(levels);
        }
        terminal.draw(|f| f.render_widget(&*self, f.area()))?;
        self.dirty = false;
        if let Some(Job::SavePng) = self.job.take() {
            if !self.write_png(interrupt) {
                self.ui = UiState::Quit;
            }
        }
        Ok(())
    }

    /// The coarsest level built for every visible solid that is as fine as each asks for and
    /// at most [`FINER_LEVELS`] finer (more triangles, no waiting); `None` if there is none.
    fn cached_level(&self, levels: &[(usize, u32)]) -> Option<u32> {
        let (lo, hi) = levels.iter().fold((0, u32::MAX), |(lo, hi), &(_, l)| {
            (lo.max(l), hi.min(l + FINER_LEVELS))
        });
        (lo..=hi).find(|&l| {
            levels
                .iter()
                .all(|&(k, _)| self.seen_levels.contains(&(k, l)))
        })
    }

    /// The tessellation level the renderer will use for each visible solid with `camera`.
    fn levels_for(&self, camera: &Camera) -> Vec<(usize, u32)> {
        self.scene
            .solids
            .iter()
            .enumerate()
            .filter(|(_, s)| s.visible)
            .map(|(k, s)| {
                let error = self
                    .options
                    .max_error
                    .filter(|e| *e > 0.0)
                    .unwrap_or_else(|| lod::error_for(camera, s.surface().bounds()));
                (k, TessellationLevels::level_for(error))
            })
            .collect()
    }
}
