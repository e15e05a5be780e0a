//! One screen update: paint the view at tessellation levels already built, draw the widgets,
//! then save a PNG that was waiting for its announcement (and its levels).

use std::time::Instant;

use ratatui::backend::Backend;
use ratatui::layout::{Position, Rect};
use ratatui::Terminal;

use super::layout::Screen;
use super::{App, UiState};
use crate::render::lod::Level;
use crate::tui::canvas::PaintTarget;
use crate::tui::highlight;
use crate::tui::refine::Purpose;
use crate::tui::worker;

impl App {
    /// Writes what the image protocols have pending (see [`Canvas::write_pending`]).
    ///
    /// [`Canvas::write_pending`]: crate::tui::canvas::Canvas::write_pending
    pub fn write_pending_image(&mut self, out: &mut impl std::io::Write) -> std::io::Result<bool> {
        self.canvas.write_pending(out)
    }

    /// Removes a kitty picture from the screen with the next [`App::write_pending_image`].
    pub fn hide_image(&mut self) {
        self.canvas.hide_image();
    }

    /// Takes in the tessellations, the classification and the files finished in the
    /// background; `true` (and the app needs a draw) if any came.
    pub fn collect_refined(&mut self) -> bool {
        let any = self.refiner.collect() | self.collect_background();
        self.dirty |= any;
        any
    }

    /// Whether a better picture or more to show is coming: the view is drawn at levels other
    /// than those it asks for, a PNG or the CSV waits, the samples are being classified or a
    /// file opened.
    pub fn is_refining(&self) -> bool {
        !self.drawn.is_exact() || !self.jobs.is_empty() || self.background_busy()
    }

    /// Waits up to `timeout` until the background has built every level asked for and
    /// finished classifying and opening; `true` if it has (then [`App::draw`] shows the
    /// refined picture, and may ask for more).
    pub fn settle(&mut self, timeout: std::time::Duration) -> bool {
        let start = Instant::now();
        let levels = self.refiner.settle(timeout);
        let rest = self.settle_background(timeout.saturating_sub(start.elapsed()));
        self.collect_refined();
        levels && rest
    }

    /// Whether a tessellation failed in the background (it panicked; the panic hook has
    /// reported it).
    pub fn tessellation_failed(&self) -> bool {
        self.refiner.failed()
    }

    /// The (solid, tessellation level) pairs of the last full-resolution choice (a preview
    /// may draw coarser ones).
    pub fn drawn_levels(&self) -> &[(usize, Level)] {
        &self.drawn.levels
    }

    /// [`App::draw_screen`], then [`App::run_jobs`].
    pub fn draw<B: Backend>(
        &mut self,
        terminal: &mut Terminal<B>,
        factor: u32,
        interrupt: &mut dyn FnMut() -> bool,
    ) -> Result<(), B::Error> {
        self.draw_screen(terminal, factor, interrupt)?;
        self.run_jobs(interrupt);
        Ok(())
    }

    /// Paints the view and draws the screen. `factor` > 1 renders at that fraction of the
    /// resolution (while the view moves), at levels no finer than the full picture's and no
    /// coarser than the preview needs (see [`Refiner::choose_preview`]).
    ///
    /// [`Refiner::choose_preview`]: crate::tui::refine::Refiner::choose_preview
    ///
    /// Each solid is drawn at a level already built, the one the full picture asks for if it
    /// is there, else the nearest (the coarsest at first); the background builds what is
    /// missing and the status line says it is refining. Until a solid has any level at all the
    /// view keeps its last picture (none at first).
    ///
    /// Renders run on a worker; while one runs, `interrupt` is asked every few milliseconds
    /// whether to give up (the user quit, a signal came): then the app quits.
    pub fn draw_screen<B: Backend>(
        &mut self,
        terminal: &mut Terminal<B>,
        factor: u32,
        interrupt: &mut dyn FnMut() -> bool,
    ) -> Result<(), B::Error> {
        if std::mem::take(&mut self.clear_screen) {
            terminal.clear()?;
        }
        let size = terminal.size()?;
        let screen = Screen::of(Rect::from((Position::ORIGIN, size)), &self.panels);
        if self.last_view.is_some() && self.last_view != screen.view {
            // The panels or the terminal changed the view's area: an image protocol's
            // picture goes from where it was.
            self.on_layout_changed();
            if std::mem::take(&mut self.clear_screen) {
                terminal.clear()?;
            }
        }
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
            let camera = self.camera_at(w, h);
            let choice = self.refiner.choose(
                &self.scene,
                &camera,
                self.options.lod.fixed(),
                Purpose::View,
            );
            if !choice.missing {
                let target = PaintTarget { factor, ..full };
                let (rw, rh) = target.render_size();
                let camera = self.camera_at(rw, rh);
                let mut options = self.options.clone();
                // The cell encoders write the legend, the markers and the labels in text (see
                // `legend` and `annotate`).
                let pixels = !self.graphics.is_cells();
                options.legend &= pixels;
                options.icons &= pixels;
                options.labels &= pixels;
                options.lod = if factor > 1 {
                    // Fewer pixels, and coarser meshes where they are built already.
                    let preview =
                        self.refiner
                            .choose_preview(&camera, self.options.lod.fixed(), &choice);
                    preview.policy()
                } else {
                    choice.policy()
                };
                let t0 = Instant::now();
                let rendered =
                    worker::render(self.render, &self.scene, camera.clone(), options, interrupt);
                let Some(mut frame) = rendered else {
                    self.ui = UiState::Quit;
                    return Ok(());
                };
                if let Some(mark) = self.picked.and_then(|k| self.scene.samples.get(k)) {
                    let (x, y, depth) = camera.project(mark.position);
                    if depth > 0.0 {
                        highlight::ring(&mut frame, (x, y), highlight::ring_radius(camera.height));
                    }
                }
                self.thickness_top = frame.color_top;
                self.canvas.paint(&frame, camera, t0.elapsed(), &target);
            }
            self.drawn = choice;
        }
        terminal.draw(|f| f.render_widget(&*self, f.area()))?;
        self.dirty = false;
        Ok(())
    }

    /// Runs the slow work the last screen announced (a PNG, once its levels are built) and
    /// starts the sample solids' build that waited for the first picture; if `interrupt`
    /// gives up on the PNG, the app quits.
    pub fn run_jobs(&mut self, interrupt: &mut dyn FnMut() -> bool) {
        self.start_building();
        if !self.write_png(interrupt) {
            self.ui = UiState::Quit;
        }
    }
}
