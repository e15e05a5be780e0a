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
    rows: Vec<u32>,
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
        // Horizontal pass: sums per output column for every source row, with their counts.
        self.rows.clear();
        self.rows.resize(4 * width as usize * sh as usize, 0);
        for y in 0..sh as usize {
            let row = &data[4 * y * sw as usize..4 * (y + 1) * sw as usize];
            for x in 0..width {
                let (a, b) = span(x, sw, width);
                let o = 4 * (y * width as usize + x as usize);
                let mut s = [0u32; 4];
                for p in row[4 * a as usize..4 * b as usize].chunks_exact(4) {
                    for (sum, &v) in s.iter_mut().zip(p) {
                        *sum += v as u32;
                    }
                }
                let k = b - a;
                for (out, sum) in self.rows[o..o + 4].iter_mut().zip(s) {
                    *out = (sum + k / 2) / k;
                }
            }
        }
        // Vertical pass.
        for y in 0..height {
            let (a, b) = span(y, sh, height);
            let k = b - a;
            for x in 0..width as usize {
                for c in 0..4 {
                    let s: u32 = (a..b)
                        .map(|sy| self.rows[4 * (sy as usize * width as usize + x) + c])
                        .sum();
                    self.out[4 * (y as usize * width as usize + x) + c] = ((s + k / 2) / k) as u8;
                }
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

    #[test]
    fn the_same_size_is_the_same_image() {
        let src = image(3, 2, |x, y| [x as u8, y as u8, 7, 255]);
        let mut r = Resampler::default();
        let out = r.resample(RgbaImage::new(3, 2, &src).unwrap(), 3, 2);
        assert_eq!(out.data(), &src[..]);
    }
}
