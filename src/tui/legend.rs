//! The legend in text, for the cell encoders (the renderer's legend, drawn in pixels, would be
//! a smudge at two pixels a cell): a key of the visible solids along the view's top row, and in
//! thickness mode the colour scale along its bottom row.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};

use super::encode::ColorDepth;
use crate::render::resolve::color::{linear_to_srgb, viridis};
use crate::scene::Scene;

/// Cells of colour in the bar.
const BAR_CELLS: u16 = 12;

/// `thickness 0 ▕bar▏ TOP` on the bottom row of `view`, right-aligned, when it fits.
pub fn render_scale(view: Rect, top: f64, depth: ColorDepth, buf: &mut Buffer) {
    let text_top = format!(" {top} ");
    let label = " thickness 0 ";
    let width = label.chars().count() as u16 + BAR_CELLS + text_top.chars().count() as u16;
    if view.width < width + 2 || view.height < 3 {
        return;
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
}

/// `■ name` per visible solid, in the solid's colour, from the view's top-left corner, as many
/// as fit. `names` are the sanitized names, by solid.
pub fn render_key(
    view: Rect,
    scene: &Scene,
    names: &[String],
    depth: ColorDepth,
    buf: &mut Buffer,
) {
    let style = Style::new().bg(Color::Indexed(236)).fg(Color::Indexed(252));
    let mut x = view.x;
    for (solid, name) in scene.solids.iter().zip(names).filter(|(s, _)| s.visible) {
        let len = name.chars().count() as u16 + 4;
        if x + len > view.right() {
            break;
        }
        buf.set_string(x, view.y, " ■ ", style.fg(depth.color(solid.color.0)));
        buf.set_string(x + 3, view.y, format!("{name} "), style);
        x += len;
    }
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
