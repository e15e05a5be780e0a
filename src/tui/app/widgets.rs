//! Drawing the app: the view fills the terminal above a one-line status bar, with the open
//! panels beside or below it (see [`super::layout`]); the `O` prompt takes the status bar's
//! line; `?` lays the key list over the view; a terminal too small for both gets a message
//! instead.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};

use super::layout::{Panel, Screen};
use super::{App, UiState};
use crate::render::Mode;
use crate::scene::OrbitView;
use crate::tui::annotate;
use crate::tui::encode::ColorDepth;
use crate::tui::keymap::{BINDINGS, MOUSE_HELP, PANEL_BINDINGS};
use crate::tui::legend;

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let screen = Screen::of(area, &self.panels);
        let (Some(view), Some(status)) = (screen.view, screen.status) else {
            render_too_small(area, buf);
            return;
        };
        self.render_view(view, buf);
        for &(panel, rect) in &screen.panels {
            match panel {
                Panel::Table => self.render_table(rect, buf),
                Panel::Diagrams => self.render_diagrams(rect, buf),
                Panel::Skipped => self.render_skipped(rect, buf),
            }
        }
        match &self.prompt {
            Some(prompt) => super::panels::render_prompt(prompt, status, buf),
            None => self.render_status(status, screen.panels_hidden, buf),
        }
        if self.ui() == UiState::Help {
            render_help(view, buf);
        }
    }
}

fn render_too_small(area: Rect, buf: &mut Buffer) {
    let (w, h) = Screen::MIN;
    Paragraph::new(format!("prismview needs {w}×{h} cells or more"))
        .wrap(Wrap { trim: true })
        .render(area, buf);
}

/// Degrees rounded to a whole number, without a "-0".
fn whole_degrees(deg: f64) -> i64 {
    deg.round() as i64
}

/// A colour for each mode's name in the status line.
fn mode_color(mode: Mode) -> Color {
    match mode {
        Mode::Physical => Color::Indexed(33),
        Mode::PatternFirst => Color::Indexed(27),
        Mode::SamplesFirst => Color::Indexed(172),
        Mode::Intersection => Color::Indexed(161),
        Mode::Thickness => Color::Indexed(71),
    }
}

impl App {
    fn render_view(&self, area: Rect, buf: &mut Buffer) {
        self.canvas.draw_cells(area, self.graphics, self.color, buf);
        // The image protocols' pictures carry their markers, labels and legend in pixels; the
        // cell encoders get them in text.
        if !(self.graphics.is_cells() && self.canvas.shows(area, self.graphics)) {
            return;
        }
        let opts = &self.options;
        if opts.icons {
            annotate::draw_markers(&self.canvas, area, &self.scene, opts.mode, self.color, buf);
        }
        let mut blocked = Vec::new();
        if opts.legend {
            let (names, mode) = (&self.names, opts.mode);
            blocked.extend(legend::render_key(
                area,
                &self.scene,
                names,
                mode,
                opts.icons,
                self.color,
                buf,
            ));
            if let Some(top) = self.thickness_top {
                blocked.extend(legend::render_scale(area, top, self.color, buf));
            }
        }
        if opts.prism {
            annotate::draw_labels(&self.canvas, area, &blocked, self.color, buf);
        }
    }

    fn render_status(&self, area: Rect, panels_hidden: bool, buf: &mut Buffer) {
        let base = Style::new().bg(Color::Indexed(236)).fg(Color::Indexed(252));
        buf.set_style(area, base);
        let mode = self.options.mode;
        let mut segments: Vec<(u8, Span<'_>)> = vec![(
            0,
            Span::styled(
                format!(" {} ", mode.name()),
                Style::new()
                    .bg(mode_color(mode))
                    .fg(Color::Indexed(231))
                    .add_modifier(Modifier::BOLD),
            ),
        )];
        let mut push = |priority: u8, text: String| segments.push((priority, Span::raw(text)));
        if let Some(m) = &self.message {
            push(1, m.clone());
        }
        if let Some(note) = self.progress_note() {
            push(1, note.to_string());
        }
        if let Some(picked) = self.picked_text() {
            push(1, picked);
        }
        if let Some(opening) = &self.opening {
            push(1, format!("opening {}…", opening.shown));
        }
        if panels_hidden {
            push(2, "panels need a larger terminal".into());
        }
        let skipped = self.skipped_rows().count();
        if skipped > 0 {
            push(2, format!("{skipped} skipped (!)"));
        }
        // Passing, and said again where it matters (the diagrams' outlines, `c`): it goes
        // first on a narrow line.
        if self.classifying.is_some() {
            push(9, "classifying…".into());
        }
        match self.classic {
            Some((view, zoom)) => {
                push(2, view.name().to_string());
                push(7, format!("zoom {zoom:.2} ortho"));
            }
            None => {
                let radius = self.view.focus.radius;
                let orbit =
                    (self.camera.as_ref()).map_or(self.view, |c| OrbitView::of_camera(c, radius));
                push(
                    2,
                    format!(
                        "yaw {}° pitch {}°",
                        whole_degrees(orbit.yaw_deg),
                        whole_degrees(orbit.pitch_deg)
                    ),
                );
                push(
                    7,
                    format!(
                        "zoom {:.2}{}",
                        orbit.zoom,
                        if orbit.orthographic { " ortho" } else { "" }
                    ),
                );
            }
        }
        let depth = match (self.graphics.is_cells(), self.color) {
            (true, ColorDepth::Ansi256) => "·256",
            _ => "",
        };
        push(6, format!("{}{depth}", self.graphics.name()));
        // Toggles show only when they differ from the start (e, i, p), so the line stays short.
        let toggles: Vec<&str> = [
            (self.options.specular, "specular"),
            (!self.options.icons, "no icons"),
            (!self.options.prism, "no prism"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect();
        if !toggles.is_empty() {
            push(6, toggles.join(" · "));
        }
        let coarse = match self.canvas.factor() {
            0 | 1 => String::new(),
            f => format!(" 1/{f}"),
        };
        if self.canvas.is_painted() {
            push(
                3,
                format!(
                    "{:.1} ms{coarse}",
                    self.canvas.frame_time().as_secs_f64() * 1e3
                ),
            );
            push(8, format!("{} tri", self.canvas.stats().triangles));
        }
        let (inside, total) = self.inside;
        let patterns = self
            .scene
            .samples
            .iter()
            .any(|s| s.inside_pattern.is_some());
        if total > 0 {
            push(
                5,
                if patterns {
                    format!("inside {inside}/{total}")
                } else {
                    format!("{total} samples")
                },
            );
        }
        // A selection just made matters more than the idle "all solids".
        push(
            if self.selected.is_some() { 3 } else { 9 },
            self.selection_text(),
        );
        push(4, "? help".to_string());
        render_segments(segments, area, buf);
    }

    /// What the background is building for the view: the sample solids, their first levels,
    /// or finer ones.
    fn progress_note(&self) -> Option<&'static str> {
        if self.building_sample_solids() {
            Some("building sample solid…")
        } else if self.drawn.missing {
            Some("tessellating…")
        } else if self.drawn.refining {
            Some("refining…")
        } else {
            None
        }
    }

    fn selection_text(&self) -> String {
        match self.selected {
            None => format!("all solids ×{:.2}", self.options.density_scale),
            Some(i) => {
                let s = &self.scene.solids[i];
                format!(
                    "▸ {} ×{:.2}{}",
                    self.names[i],
                    s.density,
                    if s.visible { "" } else { " hidden" }
                )
            }
        }
    }
}

/// Lays out status segments with separators, dropping the least important (highest
/// priority number) until the rest fit, and cutting the last one that does not.
fn render_segments(mut segments: Vec<(u8, Span<'_>)>, area: Rect, buf: &mut Buffer) {
    const SEP: &str = " │ ";
    let width = |s: &[(u8, Span<'_>)]| -> usize {
        let sep = Span::raw(SEP).width();
        s.iter().map(|(_, sp)| sp.width()).sum::<usize>() + sep * s.len().saturating_sub(1)
    };
    while segments.len() > 1 && width(&segments) > area.width as usize {
        let worst = segments
            .iter()
            .enumerate()
            .max_by_key(|(_, (p, _))| *p)
            .map_or(0, |(i, _)| i);
        segments.remove(worst);
    }
    let mut spans = Vec::with_capacity(2 * segments.len());
    for (k, (_, span)) in segments.into_iter().enumerate() {
        if k > 0 {
            spans.push(Span::raw(SEP));
        }
        spans.push(span);
    }
    buf.set_line(area.x, area.y, &Line::from(spans), area.width);
}

/// The key list, in as many columns as the view's height asks and its width allows (each
/// as wide as its longest entry), centred over the view; what still does not fit ends in a
/// line saying so.
fn render_help(view: Rect, buf: &mut Buffer) {
    const KEY_W: usize = 6;
    let mut entries: Vec<String> = BINDINGS
        .iter()
        .chain(PANEL_BINDINGS)
        .map(|b| format!("{:<KEY_W$}{}", b.shown, b.help))
        .collect();
    entries.extend(MOUSE_HELP.iter().map(|(k, h)| format!("{k:<KEY_W$}{h}")));
    let inner_h = (view.height as usize).saturating_sub(2).max(1);
    let inner_w = (view.width as usize).saturating_sub(2);
    // Per column, as wide as its longest entry and a space either side.
    let widths = |columns: usize| -> Vec<usize> {
        let rows = entries.len().div_ceil(columns);
        entries
            .chunks(rows.max(1))
            .map(|c| c.iter().map(|e| e.chars().count()).max().unwrap_or(0) + 2)
            .collect()
    };
    let fits = |columns: usize| widths(columns).iter().sum::<usize>() <= inner_w;
    let wanted = entries.len().div_ceil(inner_h).max(1);
    let columns = (1..=wanted).rev().find(|&c| fits(c)).unwrap_or(1);
    let rows = entries.len().div_ceil(columns);
    let col_w = widths(columns);
    let mut lines: Vec<Line<'_>> = (0..rows)
        .map(|r| {
            let text: String = (0..columns)
                .filter_map(|c| entries.get(c * rows + r).map(|e| (c, e)))
                .map(|(c, e)| format!(" {e:<0$}", col_w[c] - 1))
                .collect();
            Line::raw(text)
        })
        .collect();
    if lines.len() > inner_h {
        lines.truncate(inner_h.saturating_sub(1));
        lines.push(Line::raw(" … enlarge the terminal for every key"));
    }
    let w = (col_w.iter().sum::<usize>() + 2).min(view.width as usize) as u16;
    let h = (lines.len() + 2).min(view.height as usize) as u16;
    let area = Rect {
        x: view.x + (view.width - w) / 2,
        y: view.y + (view.height - h) / 2,
        width: w,
        height: h,
    };
    Clear.render(area, buf);
    Paragraph::new(lines)
        .block(
            Block::bordered()
                .title(" keys · Esc or ? closes ")
                .style(Style::new().bg(Color::Indexed(235)).fg(Color::Indexed(252))),
        )
        .render(area, buf);
}
