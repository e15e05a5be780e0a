//! Half blocks: each cell shows two pixels stacked, the upper as the foreground of `▀` and the
//! lower as the background. Two equal pixels make a space on that background (no glyph to
//! draw, and no foreground to send).

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

use super::{ColorDepth, RgbaImage};

/// The upper half block, U+2580.
pub const UPPER_HALF: &str = "▀";

/// Writes `image` into the cells of `area`: cell (c, r) of the area shows pixel (c, 2r) on top
/// and (c, 2r + 1) below. Cells outside the buffer or without both pixels are left alone, so
/// an image of the area's [`pixel_grid`](super::Graphics::pixel_grid) fills it exactly.
pub fn encode(image: RgbaImage<'_>, depth: ColorDepth, area: Rect, buf: &mut Buffer) {
    let area = area.intersection(buf.area);
    let cols = (area.width as u32).min(image.width());
    let rows = (area.height as u32).min(image.height() / 2);
    for r in 0..rows {
        let start = buf.index_of(area.x, area.y + r as u16);
        let cells = &mut buf.content[start..start + cols as usize];
        for (c, cell) in cells.iter_mut().enumerate() {
            let top = image.rgb(c as u32, 2 * r);
            let bottom = image.rgb(c as u32, 2 * r + 1);
            let (fg, bg) = (depth.color(top), depth.color(bottom));
            cell.set_symbol(if fg == bg { " " } else { UPPER_HALF });
            cell.fg = fg;
            cell.bg = bg;
        }
    }
}

#[cfg(test)]
mod tests {
    use ratatui::style::Color;

    use super::*;

    #[test]
    fn a_two_by_two_image_fills_two_cells() {
        let data = [
            10, 20, 30, 255, 40, 50, 60, 255, // row 0
            70, 80, 90, 255, 200, 210, 220, 255, // row 1
        ];
        let image = RgbaImage::new(2, 2, &data).unwrap();
        let mut buf = Buffer::empty(Rect::new(0, 0, 3, 2));
        encode(
            image,
            ColorDepth::Truecolor,
            Rect::new(1, 1, 2, 1),
            &mut buf,
        );
        let a = &buf[(1, 1)];
        assert_eq!(
            (a.symbol(), a.fg, a.bg),
            (UPPER_HALF, Color::Rgb(10, 20, 30), Color::Rgb(70, 80, 90))
        );
        let b = &buf[(2, 1)];
        assert_eq!(
            (b.symbol(), b.fg, b.bg),
            (
                UPPER_HALF,
                Color::Rgb(40, 50, 60),
                Color::Rgb(200, 210, 220)
            )
        );
        // Outside the area nothing changes.
        assert_eq!(buf[(0, 1)].symbol(), " ");
        assert_eq!(buf[(1, 0)].fg, Color::Reset);
    }

    #[test]
    fn equal_pixels_make_a_space() {
        let data = [5, 6, 7, 255, 5, 6, 7, 255];
        let image = RgbaImage::new(1, 2, &data).unwrap();
        let mut buf = Buffer::empty(Rect::new(0, 0, 1, 1));
        encode(image, ColorDepth::Truecolor, buf.area, &mut buf);
        let c = &buf[(0, 0)];
        assert_eq!((c.symbol(), c.bg), (" ", Color::Rgb(5, 6, 7)));
    }

    #[test]
    fn the_256_colour_fallback_uses_palette_entries() {
        let data = [255, 0, 0, 255, 128, 128, 128, 255];
        let image = RgbaImage::new(1, 2, &data).unwrap();
        let mut buf = Buffer::empty(Rect::new(0, 0, 1, 1));
        encode(image, ColorDepth::Ansi256, buf.area, &mut buf);
        assert_eq!(buf[(0, 0)].fg, Color::Indexed(196));
        assert_eq!(buf[(0, 0)].bg, Color::Indexed(244));
    }

    #[test]
    fn a_smaller_image_or_area_never_panics() {
        let data = [7u8; 4 * 3 * 3];
        let image = RgbaImage::new(3, 3, &data).unwrap();
        let mut buf = Buffer::empty(Rect::new(0, 0, 5, 5));
        encode(
            image,
            ColorDepth::Truecolor,
            Rect::new(3, 3, 10, 10),
            &mut buf,
        );
        assert_eq!(buf[(4, 3)].fg, Color::Rgb(7, 7, 7));
        assert_eq!(buf[(4, 4)].fg, Color::Reset);
    }
}
