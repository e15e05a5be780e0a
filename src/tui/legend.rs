//! The legend in text, for the cell encoders (the renderer's legend, drawn in pixels, would be
//! a smudge at two pixels a cell): a key along the view's top row of what is drawn — each
//! visible solid in its colour (not in the thickness mode, where none shows its own) and each
//! sample set's marker glyphs (filled inside a pattern, hollow outside) — and in the thickness
//! mode the colour scale along its bottom row.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};

use super::encode::ColorDepth;
use crate::render::resolve::color::{linear_to_srgb, viridis};
use crate::render::Mode;
use crate::scene::Scene;

/// Cells of colour in the bar.
const BAR_CELLS: u16 = 12;

/// `thickness 0 ▕bar▏ TOP` on the bottom row of `view`, right-aligned, when it fits; returns
/// the cells it covers.
pub fn render_scale(view: Rect, top: f64, depth: ColorDepth, buf: &mut Buffer) -> Option<Rect> {
    let text_top = format!(" {top} ");
    let label = " thickness 0 ";
    let width = label.chars().count() as u16 + BAR_CELLS + text_top.chars().count() as u16;
    if view.width < width + 2 || view.height < 3 {
        return None;
    }
    let y = view.bottom() - 1;
    let x0 = view.right() - width - 1;
    let style = Style::new().bg(Color::Indexed(236)).fg(Color::Indexed(252));
    buf.set_string(x0, y, label, style);
    let bar_x = x0 + label.chars().count() as u16;
    for k in 0..BAR_CELLS {
        let t = (k as f64 + 0.5) / BAR_CELLS as f64;
        let rgb = viridis(t).map(linear_to_srgb);
        if let Some(cell) = buf.cell_mut((bar_x + k, y)) {
            cell.set_symbol(" ");
            cell.bg = depth.color(rgb);
        }
    }
    buf.set_string(bar_x + BAR_CELLS, y, text_top, style);
    Some(Rect::new(x0, y, width, 1))
}

/// The key on the view's top row, from its left, as many entries as fit; returns the cells it
/// covers. Per solid: `■ name` in the solid's colour when it is visible (not in the thickness
/// mode), then, with `icons`, the marker glyphs of its samples that are drawn — filled for
/// those inside a pattern, hollow for those outside — in its colour (neutral in the thickness
/// mode). `names` are the sanitized names, by solid.
pub fn render_key(
    view: Rect,
    scene: &Scene,
    names: &[String],
    mode: Mode,
    icons: bool,
    depth: ColorDepth,
    buf: &mut Buffer,
) -> Option<Rect> {
    let style = Style::new().bg(Color::Indexed(236)).fg(Color::Indexed(252));
    let neutral = mode == Mode::Thickness;
    let mut x = view.x;
    for (k, (solid, name)) in scene.solids.iter().zip(names).enumerate() {
        let swatch = solid.visible && !neutral;
        let mut glyphs = String::new();
        if icons {
            for filled in [true, false] {
                let drawn = scene
                    .samples
                    .iter()
                    .any(|m| m.solid == Some(k) && (m.inside_pattern != Some(false)) == filled);
                if drawn {
                    glyphs.push(solid.marker.glyph(filled));
                }
            }
        }
        if !swatch && glyphs.is_empty() {
            continue;
        }
        let glyph_cells = if glyphs.is_empty() {
            0
        } else {
            glyphs.chars().count() as u16 + 1
        };
        let len = 1 + 2 * u16::from(swatch) + name.chars().count() as u16 + glyph_cells + 1;
        if x + len > view.right() {
            break;
        }
        let color = style.fg(if neutral {
            Color::Indexed(252)
        } else {
            depth.color(solid.color.0)
        });
        buf.set_string(x, view.y, " ", style);
        let mut at = x + 1;
        if swatch {
            buf.set_string(at, view.y, "■ ", color);
            at += 2;
        }
        buf.set_string(at, view.y, name, style);
        at += name.chars().count() as u16;
        if !glyphs.is_empty() {
            buf.set_string(at, view.y, " ", style);
            buf.set_string(at + 1, view.y, &glyphs, color);
            at += glyph_cells;
        }
        buf.set_string(at, view.y, " ", style);
        x += len;
    }
    (x > view.x).then(|| Rect::new(view.x, view.y, x - view.x, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_runs_from_dark_to_light() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 60, 5));
        render_scale(buf.area, 0.25, ColorDepth::Truecolor, &mut buf);
        let row: String = (0..60).map(|x| buf[(x, 4)].symbol()).collect();
        assert!(row.ends_with(" thickness 0              0.25  "), "{row:?}");
        let luma = |c: Color| match c {
            Color::Rgb(r, g, b) => r as u32 + g as u32 + b as u32,
            _ => 0,
        };
        let bar_x = 60 - 1 - (13 + 12 + 6);
        assert!(luma(buf[(bar_x + 13, 4)].bg) < luma(buf[(bar_x + 13 + 11, 4)].bg));
    }
}
