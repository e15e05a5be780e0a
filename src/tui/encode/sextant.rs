//! Sextants: each cell shows 2×3 pixels in two colours, the best two-colour fit of its six
//! pixels, drawn with the Unicode 13 block sextants (U+1FB00–U+1FB3B) and, for the patterns
//! those leave out, the left half block `▌` and a space.
//!
//! Pixel `k` of a cell (0–5) is at column `k % 2`, row `k / 2`; bit `k` of a *pattern* is set
//! where the cell shows its foreground. This is the order in which Unicode numbers the
//! sextants' segments (1 = top left … 6 = bottom right).

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

use super::{ColorDepth, RgbaImage};

/// Patterns of the left and right columns, which Unicode encodes as the half blocks.
const LEFT_HALF: u8 = 0b01_0101;
const RIGHT_HALF: u8 = 0b10_1010;

/// The character that shows `pattern` (bit k set = pixel k in the foreground).
pub fn pattern_char(pattern: u8) -> char {
    match pattern & 0b11_1111 {
        0 => ' ',
        LEFT_HALF => '▌',
        RIGHT_HALF => '▐',
        0b11_1111 => '█',
        p => {
            // U+1FB00 is pattern 1; the two half blocks are skipped in the sequence.
            let skipped = (p > LEFT_HALF) as u32 + (p > RIGHT_HALF) as u32;
            char::from_u32(0x1FB00 + p as u32 - 1 - skipped).unwrap_or('?')
        }
    }
}

/// The best two-colour fit of six pixels: the pattern, its foreground and its background.
///
/// Among the 31 ways to split six pixels into two non-empty sets (the set without pixel 5 is
/// the foreground), the one with the least squared error about the two means is chosen;
/// that split maximises |S_f|²/n_f + |S_b|²/n_b (S the channel sums, n the counts), scored
/// exactly in integers scaled by 60 = lcm(1…6). The first best split wins a tie. Six equal
/// pixels give pattern 0 with both colours equal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellFit {
    pub pattern: u8,
    pub fg: [u8; 3],
    pub bg: [u8; 3],
}

pub fn fit(px: &[[u8; 3]; 6]) -> CellFit {
    if px.iter().all(|p| *p == px[0]) {
        return CellFit {
            pattern: 0,
            fg: px[0],
            bg: px[0],
        };
    }
    // Sums of every subset of pixels 0–4, built from the subset without its lowest pixel.
    let mut sums = [[0i32; 3]; 32];
    for m in 1..32usize {
        let p = px[m.trailing_zeros() as usize];
        let rest = sums[m & (m - 1)];
        sums[m] = [
            rest[0] + p[0] as i32,
            rest[1] + p[1] as i32,
            rest[2] + p[2] as i32,
        ];
    }
    let last = px[5];
    let total = [
        sums[31][0] + last[0] as i32,
        sums[31][1] + last[1] as i32,
        sums[31][2] + last[2] as i32,
    ];
    // |S|² ≤ 3·(6·255)² and the scale 60/n ≤ 60, so a score stays below 2³¹.
    const SCALE: [i32; 7] = [0, 60, 30, 20, 15, 12, 10];
    let norm = |s: [i32; 3]| s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
    let mut best = (i32::MIN, 1usize);
    for (m, s) in sums.iter().enumerate().skip(1) {
        let n_f = m.count_ones() as usize;
        let b = [total[0] - s[0], total[1] - s[1], total[2] - s[2]];
        let score = norm(*s) * SCALE[n_f] + norm(b) * SCALE[6 - n_f];
        if score > best.0 {
            best = (score, m);
        }
    }
    let m = best.1;
    let n_f = m.count_ones() as i32;
    let s = sums[m];
    let b = [total[0] - s[0], total[1] - s[1], total[2] - s[2]];
    let mean = |v: [i32; 3], n: i32| v.map(|c| ((c + n / 2) / n) as u8);
    CellFit {
        pattern: m as u8,
        fg: mean(s, n_f),
        bg: mean(b, 6 - n_f),
    }
}

/// Writes `image` into the cells of `area`: cell (c, r) shows pixels (2c…2c+1, 3r…3r+2).
/// Cells outside the buffer or without all six pixels are left alone.
pub fn encode(image: RgbaImage<'_>, depth: ColorDepth, area: Rect, buf: &mut Buffer) {
    let area = area.intersection(buf.area);
    let cols = (area.width as usize).min(image.width() as usize / 2);
    let rows = (area.height as usize).min(image.height() as usize / 3);
    let stride = 4 * image.width() as usize;
    let data = image.data();
    let mut px = [[0u8; 3]; 6];
    for r in 0..rows {
        let start = buf.index_of(area.x, area.y + r as u16);
        let cells = &mut buf.content[start..start + cols];
        let band = &data[3 * r * stride..(3 * r + 3) * stride];
        for (c, cell) in cells.iter_mut().enumerate() {
            for (k, p) in px.iter_mut().enumerate() {
                let i = (k / 2) * stride + 4 * (2 * c + (k & 1));
                *p = [band[i], band[i + 1], band[i + 2]];
            }
            let f = fit(&px);
            cell.set_char(pattern_char(f.pattern));
            cell.fg = depth.color(f.fg);
            cell.bg = depth.color(f.bg);
        }
    }
}

#[cfg(test)]
mod tests {
    use ratatui::style::Color;

    use super::*;

    #[test]
    fn characters_follow_the_unicode_sequence() {
        assert_eq!(pattern_char(0b00_0001), '\u{1FB00}'); // sextant-1
        assert_eq!(pattern_char(0b00_0011), '\u{1FB02}'); // sextant-12
        assert_eq!(pattern_char(0b01_0100), '\u{1FB13}'); // sextant-35
        assert_eq!(pattern_char(0b01_0110), '\u{1FB14}'); // sextant-235, after ▌
        assert_eq!(pattern_char(0b10_1011), '\u{1FB28}'); // sextant-1246, after ▐
        assert_eq!(pattern_char(0b11_1110), '\u{1FB3B}'); // sextant-23456, the last
        let distinct: std::collections::HashSet<char> = (0..64).map(pattern_char).collect();
        assert_eq!(distinct.len(), 64);
    }

    #[test]
    fn a_known_two_colour_cell() {
        let (red, blue) = ([200, 10, 10], [10, 10, 200]);
        // Top row and bottom-left red, the rest blue: pattern 1+2+5 with red in front.
        let px = [red, red, blue, blue, red, blue];
        let f = fit(&px);
        assert_eq!(
            f,
            CellFit {
                pattern: 0b01_0011,
                fg: red,
                bg: blue
            }
        );
        let data: Vec<u8> = px.iter().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        let image = RgbaImage::new(2, 3, &data).unwrap();
        let mut buf = Buffer::empty(Rect::new(0, 0, 1, 1));
        encode(image, ColorDepth::Truecolor, buf.area, &mut buf);
        let cell = &buf[(0, 0)];
        assert_eq!(cell.symbol(), "\u{1FB12}"); // sextant-125
        assert_eq!(
            (cell.fg, cell.bg),
            (Color::Rgb(200, 10, 10), Color::Rgb(10, 10, 200))
        );
    }

    #[test]
    fn columns_use_the_half_block_and_flat_cells_a_space() {
        let (a, b) = ([0, 0, 0], [255, 255, 255]);
        let f = fit(&[a, b, a, b, a, b]);
        assert_eq!((pattern_char(f.pattern), f.fg, f.bg), ('▌', a, b));
        let f = fit(&[[9, 9, 9]; 6]);
        assert_eq!(
            (pattern_char(f.pattern), f.fg, f.bg),
            (' ', [9, 9, 9], [9, 9, 9])
        );
    }

    /// The fit is the least-squares best over all splits (checked by brute force on real
    /// floating point errors).
    #[test]
    #[allow(clippy::needless_range_loop)] // channels index the pixels of each set
    fn the_fit_is_optimal() {
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (seed >> 16) as u8
        };
        for _ in 0..2000 {
            let px: [[u8; 3]; 6] = std::array::from_fn(|_| [next(), next(), next()]);
            let err = |m: usize| -> f64 {
                let mut e = 0.0;
                for side in [true, false] {
                    let set: Vec<_> = (0..6).filter(|&k| ((m >> k) & 1 == 1) == side).collect();
                    for ch in 0..3 {
                        let mean =
                            set.iter().map(|&k| px[k][ch] as f64).sum::<f64>() / set.len() as f64;
                        e += set
                            .iter()
                            .map(|&k| (px[k][ch] as f64 - mean).powi(2))
                            .sum::<f64>();
                    }
                }
                e
            };
            let best = (1..32).map(err).fold(f64::INFINITY, f64::min);
            let f = fit(&px);
            assert!(err(f.pattern as usize) <= best + 1e-6, "{px:?}");
        }
    }
}
