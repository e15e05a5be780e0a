//! Drawing the app: the view fills the terminal above a one-line status bar; `?` lays the key
//! list over the view; a terminal too small for both gets a message instead.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};

use super::{orbit_of, App, UiState};
use crate::composition::PRISM;
use crate::render::pipeline::MIN_LABEL_HEIGHT;
use crate::render::Mode;
use crate::tui::encode::{ansi256, ColorDepth};
use crate::tui::keymap::{BINDINGS, MOUSE_HELP};
use crate::tui::legend;

/// Where things go on a screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Screen {
    /// `None` on a screen below [`Screen::MIN`].
    pub view: Option<Rect>,
    pub status: Option<Rect>,
}

impl Screen {
    /// The smallest screen (columns, rows) that gets a view and a status line.
    pub const MIN: (u16, u16) = (20, 4);

    pub fn of(area: Rect) -> Screen {
        if area.width < Self::MIN.0 || area.height < Self::MIN.1 {
            return Screen {
                view: None,
                status: None,
            };
        }
        let view = Rect {
            height: area.height - 1,
            ..area
        };
        let status = Rect {
            y: area.bottom() - 1,
            height: 1,
            ..area
        };
        Screen {
            view: Some(view),
            status: Some(status),
        }
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let screen = Screen::of(area);
        let (Some(view), Some(status)) = (screen.view, screen.status) else {
            render_too_small(area, buf);
            return;
        };
        self.render_view(view, buf);
        self.render_status(status, buf);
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

/// Near-black on a light background, near-white on a dark one (the picture's colour behind a
/// label decides).
fn contrasting(bg: Color, depth: ColorDepth) -> Color {
    let rgb = match bg {
        Color::Rgb(r, g, b) => [r, g, b],
        Color::Indexed(i) => ansi256::rgb(i),
        _ => [0, 0, 0],
    };
    // Rec. 709 luma of the sRGB values: good enough to pick black or white.
    let luma = 0.2126 * rgb[0] as f64 + 0.7152 * rgb[1] as f64 + 0.0722 * rgb[2] as f64;
    let light = luma > 140.0;
    match (depth, light) {
        (ColorDepth::Truecolor, true) => Color::Rgb(20, 20, 20),
        (ColorDepth::Truecolor, false) => Color::Rgb(245, 245, 245),
        (ColorDepth::Ansi256, true) => Color::Indexed(233),
        (ColorDepth::Ansi256, false) => Color::Indexed(255),
    }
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
        // The renderer labels the corners itself in pictures tall enough to read them.
        let unlabelled = self.canvas.render_height() < MIN_LABEL_HEIGHT;
        if self.options.prism
            && unlabelled
            && self.graphics.is_cells()
            && self.canvas.shows(area, self.graphics)
        {
            self.render_corner_labels(area, buf);
        }
        if self.options.legend && self.graphics.is_cells() && self.canvas.shows(area, self.graphics)
        {
            legend::render_key(area, &self.scene, &self.names, self.color, buf);
            if let Some(top) = self.thickness_top {
                legend::render_scale(area, top, self.color, buf);
            }
        }
    }

    /// The corners' formulas next to where the prism's corners fall, on the side away from
    /// the prism's centre, in text that contrasts with the picture behind it. Cell graphics
    /// only: an image protocol's picture covers text. A label that would touch one already
    /// placed on its row (a small view) is left out rather than run into it.
    fn render_corner_labels(&self, area: Rect, buf: &mut Buffer) {
        let Some((centre_x, _, _)) = self.canvas.cell_of(PRISM.centre()) else {
            return;
        };
        // (row, first column, last column + 1) of the labels placed.
        let mut placed: Vec<(u16, f64, f64)> = Vec::new();
        for corner in &PRISM.corners {
            let Some((x, y, depth)) = self.canvas.cell_of(corner.position) else {
                continue;
            };
            if depth <= 0.0 || !(y >= area.top() as f64 && y < area.bottom() as f64) {
                continue;
            }
            let len = corner.formula.chars().count() as f64;
            let start = if x >= centre_x {
                x + 1.0
            } else {
                x - 1.0 - len
            };
            let row = y as u16;
            // One blank cell at least between two labels.
            let touches = |&(r, a, b): &(u16, f64, f64)| {
                r == row && start.floor() <= b && a <= (start + len).floor()
            };
            if placed.iter().any(touches) {
                continue;
            }
            placed.push((row, start.floor(), (start + len).floor()));
            for (k, ch) in corner.formula.chars().enumerate() {
                let col = (start + k as f64).floor();
                if col < area.left() as f64 || col >= area.right() as f64 {
                    continue;
                }
                if let Some(cell) = buf.cell_mut((col as u16, row)) {
                    cell.set_char(ch);
                    cell.fg = contrasting(cell.bg, self.color);
                    cell.modifier = Modifier::BOLD;
                }
            }
        }
    }

    fn render_status(&self, area: Rect, buf: &mut Buffer) {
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
        let orbit = self.camera.as_ref().map_or(self.view, orbit_of);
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

    /// What the background is building for the view: its first levels, or finer ones.
    fn progress_note(&self) -> Option<&'static str> {
        if self.drawn.missing {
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

/// The key list, in as many columns as the view's height asks and its width allows, centred
/// over the view; what still does not fit ends in a line saying so.
fn render_help(view: Rect, buf: &mut Buffer) {
    const KEY_W: usize = 7;
    let mut entries: Vec<String> = BINDINGS
        .iter()
        .map(|b| format!("{:<KEY_W$}{}", b.shown, b.help))
        .collect();
    entries.extend(MOUSE_HELP.iter().map(|(k, h)| format!("{k:<KEY_W$}{h}")));
    let entry_w = entries.iter().map(|e| e.chars().count()).max().unwrap_or(0) + 2;
    let inner_h = (view.height as usize).saturating_sub(2).max(1);
    let fit_w = ((view.width as usize).saturating_sub(2) / entry_w).max(1);
    let columns = entries.len().div_ceil(inner_h).clamp(1, fit_w);
    let rows = entries.len().div_ceil(columns);
    let mut lines: Vec<Line<'_>> = (0..rows)
        .map(|r| {
            let text: String = (0..columns)
                .filter_map(|c| entries.get(c * rows + r))
                .map(|e| format!(" {e:<0$}", entry_w - 1))
                .collect();
            Line::raw(text)
        })
        .collect();
    if lines.len() > inner_h {
        lines.truncate(inner_h.saturating_sub(1));
        lines.push(Line::raw(" … enlarge the terminal for every key"));
    }
    let w = (columns * entry_w + 2).min(view.width as usize) as u16;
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
