//! The compositor: a ray sink that turns each pixel's stretches into light (front to back,
//! overlay at its depth, highlights where the ray enters a solid) while it fills the thickness
//! channels of the frame.

use super::color::{viridis, SrgbEncoder};
use super::optics::{Accumulator, Media};
use super::overlay::{Overlay, OverlaySample};
use super::pool::Pool;
use super::specular::Specular;
use super::sweep::RaySink;
use super::thickness::ThicknessSink;

/// How strongly the overlay shows through the false colour where it lies behind the first
/// surface (the thickness mode has no media to attenuate it).
const BEHIND_FALSE_COLOR: f64 = 0.35;

/// Band buffers of finished frames, for the next frame (fresh pages cost a fault each).
static COLORS: Pool<[u8; 4]> = Pool::new();
static LENGTHS: Pool<[f32; 2]> = Pool::new();

/// What every band's compositor shares.
pub(crate) struct Look<'a> {
    pub media: Media,
    pub specular: Option<Specular<'a>>,
    pub overlay: &'a Overlay,
    /// Linear background colour, composited last.
    pub background: [f64; 3],
    pub encoder: SrgbEncoder,
    pub width: u32,
    /// The thickness mode: record union thickness and first surface instead of light.
    pub false_color: bool,
    pub solids: usize,
}

/// The compositor of one band of rows.
pub(crate) struct CompositeSink<'a> {
    look: &'a Look<'a>,
    thickness: ThicknessSink,
    overlay: &'a [(u32, OverlaySample)],
    band_first_pixel: u32,
    cursor: usize,
    pending: Option<OverlaySample>,
    acc: Accumulator,
    at: (u32, u32),
    union_length: f64,
    first_surface: f64,
    /// Per pixel of the band: the sRGB colour (RGBA), except in the thickness mode.
    pub rgba: Vec<[u8; 4]>,
    /// Per pixel of the band in the thickness mode: [union thickness, distance of the first
    /// surface].
    pub lengths: Vec<[f32; 2]>,
}

impl<'a> CompositeSink<'a> {
    pub fn new(look: &'a Look<'a>, y0: u32, rows: u32) -> Self {
        let (first, end) = (y0 * look.width, (y0 + rows) * look.width);
        CompositeSink {
            look,
            thickness: ThicknessSink::new(look.solids),
            overlay: look.overlay.range(first, end),
            band_first_pixel: first,
            cursor: 0,
            pending: None,
            acc: Accumulator::default(),
            at: (0, 0),
            union_length: 0.0,
            first_surface: f64::INFINITY,
            rgba: if look.false_color {
                Vec::new()
            } else {
                COLORS.take()
            },
            lengths: if look.false_color {
                LENGTHS.take()
            } else {
                Vec::new()
            },
        }
    }

    /// The overlay sample of pixel `p`; pixels come in increasing order.
    fn overlay_at(&mut self, p: u32) -> Option<OverlaySample> {
        while self.cursor < self.overlay.len() && self.overlay[self.cursor].0 < p {
            self.cursor += 1;
        }
        self.overlay
            .get(self.cursor)
            .filter(|o| o.0 == p)
            .map(|o| o.1)
    }

    /// Lays the overlay down if it lies in front of `distance`.
    fn overlay_before(&mut self, distance: f64) {
        if let Some(o) = self.pending.filter(|o| f64::from(o.distance) <= distance) {
            self.acc.layer(o.color.map(f64::from), f64::from(o.alpha));
            self.pending = None;
        }
    }
}

impl Drop for CompositeSink<'_> {
    fn drop(&mut self) {
        COLORS.give(std::mem::take(&mut self.rgba));
        LENGTHS.give(std::mem::take(&mut self.lengths));
    }
}

impl RaySink for CompositeSink<'_> {
    type Value = f32;

    fn begin(&mut self, x: u32, y: u32) {
        self.thickness.begin(x, y);
        self.at = (x, y);
        self.acc = Accumulator::default();
        self.union_length = 0.0;
        self.first_surface = f64::INFINITY;
        self.pending = self.overlay_at(y * self.look.width + x);
    }

    fn segment(&mut self, start: f64, end: f64, inside: &[u32]) {
        self.thickness.segment(start, end, inside);
        if self.look.false_color {
            self.union_length += end - start;
            self.first_surface = self.first_surface.min(start);
            return;
        }
        let Some((sigma, e)) = self.look.media.medium(inside) else {
            self.overlay_before(end);
            return;
        };
        if let Some(o) = self.pending.filter(|o| f64::from(o.distance) < end) {
            let mid = f64::from(o.distance).max(start);
            self.acc.medium(sigma, e, mid - start);
            self.overlay_before(mid);
            self.acc.medium(sigma, e, end - mid);
        } else {
            self.acc.medium(sigma, e, end - start);
        }
    }

    fn enter(&mut self, _solid: u32, distance: f64, tag: u32) {
        if self.look.false_color {
            self.first_surface = self.first_surface.min(distance);
            return;
        }
        if let Some(s) = &self.look.specular {
            self.overlay_before(distance);
            let h = s.highlight(tag, self.at.0, self.at.1);
            self.acc.reflect([h; 3]);
        }
    }

    fn invalid(&mut self) {
        self.thickness.invalid();
        self.acc.color = [f64::NAN; 3];
    }

    fn empty(&mut self, x: u32, y: u32, n: u32, _: &mut [f32]) {
        let row = y * self.look.width;
        if self.look.false_color {
            self.lengths
                .extend(std::iter::repeat_n([0.0, f32::INFINITY], n as usize));
            return;
        }
        let background = self.encode_light(self.look.background);
        // Runs of plain background between the overlay's pixels, written in bulk.
        let (mut p, end) = (row + x, row + x + n);
        while p < end {
            while self.cursor < self.overlay.len() && self.overlay[self.cursor].0 < p {
                self.cursor += 1;
            }
            let next = self.overlay.get(self.cursor).map_or(end, |o| o.0.min(end));
            self.rgba
                .extend(std::iter::repeat_n(background, (next - p) as usize));
            if next == end {
                break;
            }
            let o = self.overlay[self.cursor].1;
            let mut acc = Accumulator::default();
            acc.layer(o.color.map(f64::from), f64::from(o.alpha));
            self.rgba
                .push(self.encode_light(acc.over(self.look.background)));
            p = next + 1;
        }
    }

    fn finish(&mut self, out: &mut [f32]) {
        self.thickness.finish(out);
        if self.look.false_color {
            self.lengths
                .push([self.union_length as f32, self.first_surface as f32]);
            return;
        }
        self.overlay_before(f64::INFINITY);
        let c = self.encode_light(self.acc.over(self.look.background));
        self.rgba.push(c);
    }
}

impl CompositeSink<'_> {
    fn encode_light(&self, c: [f64; 3]) -> [u8; 4] {
        let e = &self.look.encoder;
        [
            e.encode(c[0] as f32),
            e.encode(c[1] as f32),
            e.encode(c[2] as f32),
            255,
        ]
    }

    /// Writes this band's pixels as sRGB RGBA into `out` (the band's rows of the frame). In the
    /// thickness mode, `scale` is the thickness at the top of the colormap; the overlay is laid
    /// over the false colour, faint where it lies behind the first surface.
    pub fn encode(&self, scale: f64, out: &mut [u8]) {
        let look = self.look;
        if !look.false_color {
            for (o, c) in out.chunks_exact_mut(4).zip(&self.rgba) {
                o.copy_from_slice(c);
            }
            return;
        }
        let mut overlay = self.overlay.iter().peekable();
        for (i, (px, rgba)) in self.lengths.iter().zip(out.chunks_exact_mut(4)).enumerate() {
            let [length, front] = *px;
            let mut c = if length > 0.0 {
                viridis(f64::from(length) / scale)
            } else {
                look.background
            };
            let p = self.band_first_pixel + i as u32;
            while overlay.peek().is_some_and(|o| o.0 < p) {
                overlay.next();
            }
            if let Some((_, o)) = overlay.peek().filter(|o| o.0 == p) {
                let k = if o.distance <= front {
                    1.0
                } else {
                    BEHIND_FALSE_COLOR
                };
                let a = f64::from(o.alpha) * k;
                for (c, &o) in c.iter_mut().zip(&o.color) {
                    *c = f64::from(o) * k + (1.0 - a) * *c;
                }
            }
            rgba.copy_from_slice(&self.encode_light(c));
        }
    }
}
