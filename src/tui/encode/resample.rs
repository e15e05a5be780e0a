//! Resizing a rendered image to an encoder's pixel grid: the renderer draws square pixels (and
//! fewer of them while the view moves), the encoders' grids are not always square (a sextant
//! is 2×3 in a cell about twice as tall as wide).
//!
//! Each output pixel is the mean of the source pixels `⌊d·s/D⌋ … ⌊(d+1)·s/D⌋ − 1` along each
//! axis (at least one), so shrinking averages and enlarging repeats pixels. Means are taken in
//! sRGB: this feeds a terminal preview, not a measurement.

use super::RgbaImage;

/// Reusable buffers, so resampling every frame allocates only when the size grows.
#[derive(Debug, Default)]
pub struct Resampler {
    /// Each output column's source span.
    spans: Vec<(u32, u32)>,
    /// The horizontal pass: per source row, each output column's mean (per channel).
    rows: Vec<u32>,
    sums: Vec<u32>,
    out: Vec<u8>,
}

/// The source range `[a, b)` that output index `d` of `dst` covers in `src`.
#[inline]
fn span(d: u32, src: u32, dst: u32) -> (u32, u32) {
    let a = (d as u64 * src as u64 / dst as u64) as u32;
    let b = ((d as u64 + 1) * src as u64 / dst as u64) as u32;
    (a.min(src - 1), b.max(a + 1).min(src))
}

impl Resampler {
    /// `src` at `width × height`; `src` itself when the size already matches. An empty source
    /// or target gives an empty image.
    pub fn resample<'a>(
        &'a mut self,
        src: RgbaImage<'a>,
        width: u32,
        height: u32,
    ) -> RgbaImage<'a> {
        if (src.width(), src.height()) == (width, height) {
            return src;
        }
        let n = 4 * width as usize * height as usize;
        self.out.clear();
        self.out.resize(n, 0);
        if src.width() == 0 || src.height() == 0 || n == 0 {
            self.out.clear();
            return RgbaImage::new(0, 0, &self.out).unwrap_or(src);
        }
        let (sw, sh) = (src.width(), src.height());
        let data = src.data();
        let row_len = 4 * width as usize;
        // Horizontal pass: each output column's rounded mean for every source row.
        self.spans.clear();
        self.spans.extend((0..width).map(|x| span(x, sw, width)));
        self.rows.clear();
        self.rows.resize(row_len * sh as usize, 0);
        for (y, means) in self.rows.chunks_exact_mut(row_len).enumerate() {
            let row = &data[4 * y * sw as usize..4 * (y + 1) * sw as usize];
            if sw == width {
                means.iter_mut().zip(row).for_each(|(m, &v)| *m = v as u32);
                continue;
            }
            for (mean, &(a, b)) in means.chunks_exact_mut(4).zip(&self.spans) {
                let mut s = [0u32; 4];
                for p in row[4 * a as usize..4 * b as usize].chunks_exact(4) {
                    for (sum, &v) in s.iter_mut().zip(p) {
                        *sum += v as u32;
                    }
                }
                let k = b - a;
                for (m, sum) in mean.iter_mut().zip(s) {
                    *m = (sum + k / 2) / k;
                }
            }
        }
        // Vertical pass: each output row the rounded mean of its source rows' means.
        for (y, out) in self.out.chunks_exact_mut(row_len).enumerate() {
            let (a, b) = span(y as u32, sh, height);
            let k = b - a;
            self.sums.clear();
            self.sums.resize(row_len, 0);
            for sy in a..b {
                let means = &self.rows[sy as usize * row_len..(sy as usize + 1) * row_len];
                self.sums.iter_mut().zip(means).for_each(|(s, &m)| *s += m);
            }
            for (o, &s) in out.iter_mut().zip(&self.sums) {
                *o = ((s + k / 2) / k) as u8;
            }
        }
        RgbaImage::new(width, height, &self.out).unwrap_or(src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
        let f = &f;
        (0..h)
            .flat_map(|y| (0..w).flat_map(move |x| f(x, y)))
            .collect()
    }

    #[test]
    fn enlarging_repeats_and_shrinking_averages() {
        let src = image(2, 2, |x, y| [(10 * x + 100 * y) as u8, 0, 0, 255]);
        let mut r = Resampler::default();
        let big = r.resample(RgbaImage::new(2, 2, &src).unwrap(), 4, 4);
        assert_eq!(big.rgb(1, 0), [0, 0, 0]);
        assert_eq!(big.rgb(2, 3), [110, 0, 0]);
        let big = big.data().to_vec();
        let mut r2 = Resampler::default();
        let small = r2.resample(RgbaImage::new(4, 4, &big).unwrap(), 1, 1);
        assert_eq!(small.rgb(0, 0), [55, 0, 0]);
    }

    #[test]
    fn four_rows_to_three_keep_a_flat_colour() {
        let src = image(5, 4, |_, _| [30, 60, 90, 255]);
        let mut r = Resampler::default();
        let out = r.resample(RgbaImage::new(5, 4, &src).unwrap(), 5, 3);
        assert!((0..3).all(|y| (0..5).all(|x| out.rgb(x, y) == [30, 60, 90])));
    }

    /// Each output pixel is the rounded mean over its rows' span of the rounded means over
    /// its columns' span, for shrinking, enlarging and mixed sizes.
    #[test]
    fn pixels_are_means_of_their_spans() {
        let src = image(13, 11, |x, y| {
            [
                (x * 19 + y * 7) as u8,
                (x * y * 3) as u8,
                (200 - x * y) as u8,
                255,
            ]
        });
        let at = |x: u32, y: u32, c: usize| src[4 * (y * 13 + x) as usize + c] as u32;
        let mut r = Resampler::default();
        for (w, h) in [(5, 4), (13, 8), (20, 11), (7, 23), (1, 1)] {
            let out = r.resample(RgbaImage::new(13, 11, &src).unwrap(), w, h);
            for y in 0..h {
                let (ya, yb) = span(y, 11, h);
                for x in 0..w {
                    let (xa, xb) = span(x, 13, w);
                    for c in 0..4 {
                        let mean = |sy| {
                            let s: u32 = (xa..xb).map(|sx| at(sx, sy, c)).sum();
                            (s + (xb - xa) / 2) / (xb - xa)
                        };
                        let s: u32 = (ya..yb).map(mean).sum();
                        let want = (s + (yb - ya) / 2) / (yb - ya);
                        let got = out.data()[4 * (y * w + x) as usize + c] as u32;
                        assert_eq!(got, want, "{w}×{h} at {x},{y} channel {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_same_size_is_the_same_image() {
        let src = image(3, 2, |x, y| [x as u8, y as u8, 7, 255]);
        let mut r = Resampler::default();
        let out = r.resample(RgbaImage::new(3, 2, &src).unwrap(), 3, 2);
        assert_eq!(out.data(), &src[..]);
    }
}
