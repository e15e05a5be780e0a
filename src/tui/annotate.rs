//! What the cell graphics write in text over the picture, where the renderer's pixels would be
//! a smudge at two or six pixels a cell: the sample markers, one glyph a cell in the set's
//! colour and shape (filled inside a pattern, hollow outside) on the cell's own colour, so a
//! marker never hides the solid under it; and the labels of the renderer's [`axes`] (corners,
//! arrows to corners out of view, ticks with values), placed so that none overlaps another,
//! the legend's rows or the status line.
//!
//! [`axes`]: crate::render::overlay::axes

use glam::DVec2;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier};

use super::canvas::Canvas;
use super::encode::{ansi256, ColorDepth};
use crate::render::overlay::axes::{annotations, Metrics};
use crate::render::overlay::place::{Bounds, Placer, Wish};
use crate::render::Mode;
use crate::scene::Scene;

/// The sRGB of a cell colour.
fn rgb_of(c: Color) -> [u8; 3] {
    match c {
        Color::Rgb(r, g, b) => [r, g, b],
        Color::Indexed(i) => ansi256::rgb(i),
        _ => [0, 0, 0],
    }
}

/// Near-black on a light colour, near-white on a dark one.
pub fn contrasting(bg: [u8; 3], depth: ColorDepth) -> Color {
    // Rec. 709 luma of the sRGB values: good enough to pick black or white.
    let luma = 0.2126 * bg[0] as f64 + 0.7152 * bg[1] as f64 + 0.0722 * bg[2] as f64;
    depth.color(if luma > 140.0 {
        [20, 20, 20]
    } else {
        [245, 245, 245]
    })
}

/// Writes `text` from cell `(x, y)` in a colour that contrasts with the picture, each cell on
/// its own mean colour.
fn write(canvas: &Canvas, text: &str, x: u16, y: u16, depth: ColorDepth, buf: &mut Buffer) {
    for (k, ch) in text.chars().enumerate() {
        let col = x + k as u16;
        let Some(cell) = buf.cell_mut((col, y)) else {
            continue;
        };
        let bg = canvas.cell_color(col, y).unwrap_or_else(|| rgb_of(cell.bg));
        cell.set_char(ch);
        cell.bg = depth.color(bg);
        cell.fg = contrasting(bg, depth);
        cell.modifier = Modifier::BOLD;
    }
}

/// The sample markers of `scene` in the picture of `area`: per cell the nearest sample's, in
/// its set's colour (neutral black or white, whichever shows, in the thickness mode).
pub fn draw_markers(
    canvas: &Canvas,
    area: Rect,
    scene: &Scene,
    mode: Mode,
    depth: ColorDepth,
    buf: &mut Buffer,
) {
    let mut marks: Vec<(f64, u16, u16, usize)> = scene
        .samples
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let (x, y, d) = canvas.cell_of(m.position)?;
            let inside = d > 0.0
                && x >= area.left() as f64
                && y >= area.top() as f64
                && x < area.right() as f64
                && y < area.bottom() as f64;
            inside.then_some((d, x as u16, y as u16, i))
        })
        .collect();
    // Farthest first: the nearest sample of a cell is written last.
    marks.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, x, y, i) in marks {
        let m = &scene.samples[i];
        let set = m.solid.and_then(|k| scene.solids.get(k));
        let shape = set.map(|s| s.marker).unwrap_or_default();
        let Some(cell) = buf.cell_mut((x, y)) else {
            continue;
        };
        let bg = canvas.cell_color(x, y).unwrap_or_else(|| rgb_of(cell.bg));
        cell.set_char(shape.glyph(m.inside_pattern != Some(false)));
        cell.bg = depth.color(bg);
        cell.fg = match (mode, set) {
            (Mode::Thickness, _) | (_, None) => contrasting(bg, depth),
            (_, Some(s)) => depth.color(s.color.0),
        };
        cell.modifier = Modifier::empty();
    }
}

/// The corner labels and ticks of the picture of `area` as text, clear of the rows of
/// `blocked` (the legend's).
pub fn draw_labels(
    canvas: &Canvas,
    area: Rect,
    blocked: &[Rect],
    depth: ColorDepth,
    buf: &mut Buffer,
) {
    let Some(camera) = canvas.camera() else {
        return;
    };
    // Render pixels per cell.
    let (sx, sy) = (
        camera.width as f64 / area.width.max(1) as f64,
        camera.height as f64 / area.height.max(1) as f64,
    );
    let metrics = Metrics {
        tick: 0.0,
        min_spacing: 6.0 * sx,
    };
    let to_cells = |p: DVec2| DVec2::new(area.x as f64 + p.x / sx, area.y as f64 + p.y / sy);
    let rect = |r: &Rect| {
        Bounds::new(
            DVec2::new(r.left() as f64, r.top() as f64),
            DVec2::new(r.right() as f64, r.bottom() as f64),
        )
    };
    let mut placer = Placer::on_grid(rect(&area), DVec2::new(1.0, 0.0));
    for b in blocked {
        placer.block(rect(b));
    }
    for a in annotations(camera, metrics) {
        let away = DVec2::new(a.away.x / sx, a.away.y / sy).normalize_or_zero();
        let wish = Wish {
            anchor: to_cells(a.anchor),
            away,
            gap: 0.5,
            size: DVec2::new(a.text.chars().count() as f64, 1.0),
        };
        if let Some(b) = placer.place(&wish) {
            write(canvas, &a.text, b.min.x as u16, b.min.y as u16, depth, buf);
        }
    }
}
