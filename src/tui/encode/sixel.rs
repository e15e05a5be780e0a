//! DEC sixel graphics with a fixed palette and ordered dithering.
//!
//! The palette is a 6×7×6 grid (red, green, blue levels; 252 registers, within the 256 that
//! sixel terminals offer). Its levels are whole percents, as sixel colour definitions are, so
//! the colours the terminal shows are exactly the ones dithered against. Each channel is
//! dithered independently with a 4×4 Bayer matrix: a value between two levels becomes the
//! upper one where its fraction exceeds the threshold, so every pixel is within one level step
//! of the input and a flat area's mean is kept to 1/16 of a step.
//!
//! The four registers left over hold *exact* colours the caller names (the renderer's
//! background): a pixel of exactly such a colour takes its register undithered, so the plain
//! background of a view is one colour in long runs instead of a dithered pattern of eight (a
//! third of the bytes, and less to encode). Their definitions are the nearest whole percents.
//!
//! Output: `ESC P 0;1;0 q`, raster attributes `"1;1;W;H`, the registers the image uses, then one
//! band of six rows at a time, one line per colour present in the band, in register order
//! (from column 0 to the colour's last column, runs of four or more as `!n`), `$` between
//! colours, `-` between bands, `ESC \`.

/// Green has the most levels: the eye is most sensitive to it.
const LEVELS_R: usize = 6;
const LEVELS_G: usize = 7;
const LEVELS_B: usize = 6;
/// Number of palette registers.
pub const PALETTE_SIZE: usize = LEVELS_R * LEVELS_G * LEVELS_B;
/// Registers after the palette for exact colours (sixel terminals offer 256).
pub const EXACT_COLORS: usize = 256 - PALETTE_SIZE;
/// Every register the encoder may use.
const REGISTERS: usize = PALETTE_SIZE + EXACT_COLORS;

const BAYER4: [u8; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];

/// The channel levels of `n` evenly spaced whole percents, as (percent, 8-bit value); the
/// 8-bit value is what terminals make of the percent, `(p·255 + 50) / 100`.
fn levels(n: usize) -> Vec<(u8, u8)> {
    (0..n)
        .map(|k| {
            let p = ((k * 100 + (n - 1) / 2) / (n - 1)) as u32;
            (p as u8, ((p * 255 + 50) / 100) as u8)
        })
        .collect()
}

/// Per channel: for each Bayer threshold and 8-bit value, the level index times the channel's
/// stride in the palette index.
fn dither_table(n: usize, stride: usize) -> Box<[[u8; 256]; 16]> {
    let lv = levels(n);
    let mut t = Box::new([[0u8; 256]; 16]);
    for (row, &bayer) in t.iter_mut().zip(BAYER4.iter()) {
        let threshold = (bayer as f64 + 0.5) / 16.0;
        for (v, entry) in row.iter_mut().enumerate() {
            let k = lv.iter().rposition(|&(_, l)| l as usize <= v).unwrap_or(0);
            let k = if k + 1 < n {
                let (lo, hi) = (lv[k].1 as f64, lv[k + 1].1 as f64);
                if (v as f64 - lo) / (hi - lo) > threshold {
                    k + 1
                } else {
                    k
                }
            } else {
                k
            };
            *entry = (k * stride) as u8;
        }
    }
    t
}

/// The sRGB colour of register `index`.
pub fn palette_rgb(index: u8) -> [u8; 3] {
    let i = index as usize;
    let (r, g, b) = (
        i / (LEVELS_G * LEVELS_B),
        i / LEVELS_B % LEVELS_G,
        i % LEVELS_B,
    );
    [
        levels(LEVELS_R)[r].1,
        levels(LEVELS_G)[g].1,
        levels(LEVELS_B)[b].1,
    ]
}

/// The largest difference, per channel, between an input value and the register it dithers
/// to: one level step.
pub fn max_channel_error() -> [u8; 3] {
    let step = |n: usize| {
        let lv = levels(n);
        lv.windows(2).map(|w| w[1].1 - w[0].1).max().unwrap_or(0)
    };
    [step(LEVELS_R), step(LEVELS_G), step(LEVELS_B)]
}

/// The dithering tables: per channel, Bayer threshold and 8-bit value, the channel's part of
/// the register index; and the exact colours, as `0xRRGGBB`.
struct Dither {
    red: Box<[[u8; 256]; 16]>,
    green: Box<[[u8; 256]; 16]>,
    blue: Box<[[u8; 256]; 16]>,
    exact: Vec<u32>,
}

impl Dither {
    /// The register of an exact colour `p` (RGB, then any byte), if it is one.
    #[inline]
    fn exact_register(&self, p: [u8; 4]) -> Option<u8> {
        let rgb = (p[0] as u32) << 16 | (p[1] as u32) << 8 | p[2] as u32;
        let k = self.exact.iter().position(|&e| e == rgb)?;
        Some((PALETTE_SIZE + k) as u8)
    }

    /// The register of pixel (x, y) of colour `p` (RGB, then any byte).
    #[inline]
    fn register(&self, x: usize, y: usize, p: &[u8; 4]) -> u8 {
        if let Some(c) = self.exact_register(*p) {
            return c;
        }
        let [r, g, b, _] = *p;
        let t = ((y & 3) * 4 + (x & 3)) & 15;
        self.red[t][r as usize] + self.green[t][g as usize] + self.blue[t][b as usize]
    }
}

/// One worker's buffers: it encodes a run of whole bands into `out`.
///
/// A band is read column by column, so each register's columns come in order, and they are
/// stored sparsely: writing a register's line costs its columns, not the band's width (a
/// dithered band uses dozens of registers, each in scattered columns). A column of one exact
/// colour (the background, mostly) costs a comparison a pixel. Other columns take no branch on
/// their colours (dithered colours defeat branch prediction): each row writes its colour's
/// entry for the column at the end of the colour's list, and only the colour's first row in
/// the column lengthens the list.
struct BandWriter {
    /// `width` slots a register (register `c`'s from `c · width`): the columns of the current
    /// band where it appears, in order, each as `x << 6 | sixel bits`; the first `len[c]` are
    /// valid. 1 KiB a pixel of width (800 KiB at 800 pixels), allocated once per width.
    slots: Vec<u32>,
    len: Vec<u32>,
    /// The registers present in the current band, a bit each; all clear between bands.
    present: [u64; REGISTERS / 64],
    /// The registers its bands use, a bit each.
    used: [u64; REGISTERS / 64],
    out: Vec<u8>,
}

impl BandWriter {
    fn new() -> Self {
        BandWriter {
            slots: Vec::new(),
            len: vec![0; REGISTERS],
            present: [0; REGISTERS / 64],
            used: [0; REGISTERS / 64],
            out: Vec::new(),
        }
    }

    /// Encodes bands `bands` (of six rows; the last may be shorter) of `image` into `out`,
    /// each after a `-` except the image's first.
    fn encode(
        &mut self,
        image: super::RgbaImage<'_>,
        dither: &Dither,
        bands: std::ops::Range<usize>,
    ) {
        let (w, h) = (image.width() as usize, image.height() as usize);
        self.out.clear();
        self.used = [0; REGISTERS / 64];
        if self.slots.len() != REGISTERS * w {
            self.slots.clear();
            self.slots.resize(REGISTERS * w, 0);
        }
        for band in bands {
            if band > 0 {
                self.out.push(b'-');
            }
            let y0 = band * 6;
            let rows = &image.data()[4 * w * y0..4 * w * (y0 + 6).min(h)];
            self.collect_band(rows, w, y0, dither);
            self.write_band(w);
        }
    }

    /// Dithers the band's `rows` (of `w` pixels, the first at image row `y0`) into the
    /// registers' column lists.
    fn collect_band(&mut self, rows: &[u8], w: usize, y0: usize, dither: &Dither) {
        let mut band: [&[u8]; 6] = [&[]; 6];
        let mut n = 0;
        for (slot, row) in band.iter_mut().zip(rows.chunks_exact(4 * w)) {
            *slot = row;
            n += 1;
        }
        let band = &band[..n];
        let full = (1u32 << n) - 1;
        let mut c = [0u8; 6];
        for x in 0..w {
            let tag = (x as u32) << 6;
            let pixel = |row: &[u8]| -> [u8; 4] { row[4 * x..4 * x + 4].try_into().unwrap() };
            let top = pixel(band[0]);
            // One exact colour down the whole column: one entry, no dithering.
            if let Some(reg) = dither.exact_register(top) {
                if band[1..].iter().all(|row| pixel(row) == top) {
                    self.put(reg, w, tag | full, true);
                    continue;
                }
            }
            for (dy, row) in band.iter().enumerate() {
                c[dy] = dither.register(x, y0 + dy, &pixel(row));
            }
            for (dy, &reg) in c[..n].iter().enumerate() {
                let mut bits = 0u32;
                for (k, &other) in c[..n].iter().enumerate() {
                    bits |= u32::from(other == reg) << k;
                }
                self.put(reg, w, tag | bits, bits & ((1 << dy) - 1) == 0);
            }
        }
    }

    /// Writes register `reg`'s entry (`x << 6 | bits`) for column x past the end of its list,
    /// and keeps it if `first` (the colour's first row in the column). A later row writes the
    /// same entry one slot past the list or, the list being full, over its own column's entry.
    #[inline]
    fn put(&mut self, reg: u8, w: usize, entry: u32, first: bool) {
        let r = reg as usize;
        let len = self.len[r] as usize;
        self.slots[r * w + len.min(w - 1)] = entry;
        self.len[r] += u32::from(first);
        self.present[r / 64] |= 1 << (r % 64);
    }

    /// Writes one line per register present in the band, in register order (from column 0 to
    /// the register's last column, `$` between them), and clears the band's lists.
    fn write_band(&mut self, w: usize) {
        let mut first = true;
        for word in 0..self.present.len() {
            let mut bits = std::mem::take(&mut self.present[word]);
            self.used[word] |= bits;
            while bits != 0 {
                let c = word * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if !first {
                    self.out.push(b'$');
                }
                first = false;
                self.out.push(b'#');
                push_number(&mut self.out, c as u32);
                let len = std::mem::take(&mut self.len[c]) as usize;
                write_line(&mut self.out, &self.slots[c * w..c * w + len]);
            }
        }
    }

    fn uses(&self, register: usize) -> bool {
        self.used[register / 64] >> (register % 64) & 1 == 1
    }
}

/// One register's line of a band from its columns (`x << 6 | sixel bits`, in order): the
/// columns between them are empty (`?`), equal neighbours make runs.
fn write_line(out: &mut Vec<u8>, columns: &[u32]) {
    // The pending run: sixel bits and length; the columns before `next` are written.
    let (mut run, mut next) = ((0u8, 0u32), 0u32);
    for &e in columns {
        let (x, bits) = (e >> 6, (e & 63) as u8);
        if x > next || bits != run.0 {
            push_run(out, 63 + run.0, run.1);
            push_run(out, b'?', x - next);
            run = (bits, 0);
        }
        run.1 += 1;
        next = x + 1;
    }
    push_run(out, 63 + run.0, run.1);
}

/// A sixel encoder; it keeps its tables and buffers between frames. Bands are independent
/// (the palette is fixed), so runs of them are encoded on all cores and joined in order: the
/// bytes do not depend on the thread count.
pub struct SixelEncoder {
    dither: Dither,
    /// Register definitions, `#i;2;r;g;b` with percents, by register.
    definitions: Vec<Vec<u8>>,
    writers: Vec<BandWriter>,
    out: Vec<u8>,
}

impl Default for SixelEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl SixelEncoder {
    /// An encoder of the fixed palette alone.
    pub fn new() -> Self {
        Self::with_exact_colors(&[])
    }

    /// An encoder that shows the first [`EXACT_COLORS`] of `colors` (sRGB) undithered.
    pub fn with_exact_colors(colors: &[[u8; 3]]) -> Self {
        let (lr, lg, lb) = (levels(LEVELS_R), levels(LEVELS_G), levels(LEVELS_B));
        let exact = &colors[..colors.len().min(EXACT_COLORS)];
        let percent = |v: u8| (v as u32 * 100 + 127) / 255;
        let definitions = (0..PALETTE_SIZE)
            .map(|i| {
                let r = lr[i / (LEVELS_G * LEVELS_B)].0;
                let g = lg[i / LEVELS_B % LEVELS_G].0;
                let b = lb[i % LEVELS_B].0;
                format!("#{i};2;{r};{g};{b}").into_bytes()
            })
            .chain(exact.iter().enumerate().map(|(k, c)| {
                let [r, g, b] = c.map(percent);
                format!("#{};2;{r};{g};{b}", PALETTE_SIZE + k).into_bytes()
            }))
            .collect();
        SixelEncoder {
            dither: Dither {
                red: dither_table(LEVELS_R, LEVELS_G * LEVELS_B),
                green: dither_table(LEVELS_G, LEVELS_B),
                blue: dither_table(LEVELS_B, 1),
                exact: exact
                    .iter()
                    .map(|c| (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32)
                    .collect(),
            },
            definitions,
            writers: Vec::new(),
            out: Vec::new(),
        }
    }

    /// The register pixel (x, y) of colour `rgb` dithers to.
    pub fn register(&self, x: u32, y: u32, rgb: [u8; 3]) -> u8 {
        let [r, g, b] = rgb;
        self.dither.register(x as usize, y as usize, &[r, g, b, 0])
    }

    /// The complete sixel sequence for `image`. An empty image gives an empty sequence.
    pub fn encode(&mut self, image: super::RgbaImage<'_>) -> &[u8] {
        use rayon::prelude::*;
        self.out.clear();
        let (w, h) = (image.width() as usize, image.height() as usize);
        if w == 0 || h == 0 {
            return &self.out;
        }
        let bands = h.div_ceil(6);
        // A few runs of bands a thread, so an uneven band costs little idle time.
        let runs = (2 * rayon::current_num_threads()).clamp(1, bands);
        if self.writers.len() < runs {
            self.writers.resize_with(runs, BandWriter::new);
        }
        let dither = &self.dither;
        self.writers[..runs]
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, writer)| {
                writer.encode(image, dither, k * bands / runs..(k + 1) * bands / runs)
            });
        self.out.extend_from_slice(b"\x1bP0;1;0q\"1;1;");
        push_number(&mut self.out, w as u32);
        self.out.push(b';');
        push_number(&mut self.out, h as u32);
        for i in 0..self.definitions.len() {
            if self.writers[..runs].iter().any(|wr| wr.uses(i)) {
                self.out.extend_from_slice(&self.definitions[i]);
            }
        }
        for writer in &self.writers[..runs] {
            self.out.extend_from_slice(&writer.out);
        }
        self.out.extend_from_slice(b"\x1b\\");
        &self.out
    }
}

/// `count` copies of `ch`, as `!count ch` from four on.
#[inline]
fn push_run(out: &mut Vec<u8>, ch: u8, count: u32) {
    match count {
        0 => {}
        1..=3 => out.extend_from_slice(&[ch; 3][..count as usize]),
        _ => {
            out.push(b'!');
            push_number(out, count);
            out.push(ch);
        }
    }
}

#[inline]
fn push_number(out: &mut Vec<u8>, mut n: u32) {
    let mut digits = [0u8; 10];
    let mut k = digits.len();
    loop {
        k -= 1;
        digits[k] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[k..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_whole_percents_and_span_the_range() {
        assert_eq!(
            levels(7),
            vec![
                (0, 0),
                (17, 43),
                (33, 84),
                (50, 128),
                (67, 171),
                (83, 212),
                (100, 255)
            ]
        );
        assert_eq!(levels(6)[5], (100, 255));
        assert_eq!(palette_rgb(PALETTE_SIZE as u8 - 1), [255, 255, 255]);
        assert_eq!(max_channel_error(), [51, 44, 51]);
    }

    #[test]
    fn palette_colours_are_kept_exactly() {
        let data: Vec<u8> = (0..PALETTE_SIZE as u8)
            .flat_map(|i| {
                let c = palette_rgb(i);
                [c[0], c[1], c[2], 255]
            })
            .collect();
        let e = SixelEncoder::new();
        for (x, p) in data.chunks_exact(4).enumerate() {
            for y in 0..4 {
                assert_eq!(e.register(x as u32, y, [p[0], p[1], p[2]]), x as u8);
            }
        }
    }

    #[test]
    fn runs_and_numbers() {
        let mut v = Vec::new();
        push_run(&mut v, b'~', 3);
        push_run(&mut v, b'?', 12);
        push_number(&mut v, 0);
        push_number(&mut v, 4096);
        assert_eq!(v, b"~~~!12?04096");
    }
}
