//! The compositor: a ray sink that turns each pixel's stretches into light (front to back,
//! overlay at its depth, highlights where the ray enters a solid), writes it as sRGB into the
//! frame and, when the frame carries them, fills its thickness channels. At the pixels of the
//! probes (the markers drawn over the image later) it measures the optical depth in front of
//! each probe's distance. The light of the common pixels is made after each band, in
//! [`deferred`].

mod deferred;

use super::color::{viridis, SrgbEncoder};
use super::optics::{Accumulator, Media};
use super::specular::Specular;
use super::sweep::{OneStretch, RaySink, RayWindow, TwoSolids};
use super::thickness::ThicknessSink;
use crate::render::overlay::{Overlay, OverlaySample};
use crate::render::pool::Pool;
use deferred::{composite_deferred, Deferred};

/// How strongly the overlay shows through the false colour where it lies behind the first
/// surface (the thickness mode has no media to attenuate it).
const BEHIND_FALSE_COLOR: f32 = 0.35;

/// Band buffers of finished frames, for the next frame (fresh pages cost a fault each).
static LENGTHS: Pool<[f32; 2]> = Pool::new();
/// The deferred pixels' records of finished bands, likewise.
static ONE: Pool<Deferred<1>> = Pool::new();
static TWO: Pool<Deferred<3>> = Pool::new();

/// What every band's compositor shares.
pub(crate) struct Look<'a> {
    pub media: Media,
    pub specular: Option<Specular<'a>>,
    pub overlay: &'a Overlay,
    /// Linear background colour, composited last.
    pub background: [f32; 3],
    pub encoder: &'static SrgbEncoder,
    pub width: u32,
    /// The thickness mode: record union thickness and first surface instead of light.
    pub false_color: bool,
    /// The scene's solids: the thickness channels are theirs, and the overlap channel.
    pub solids: usize,
    /// The solid of each source the sweep numbers, where sources are pieces of solids (see
    /// [`Media::of_sources`]); empty when source k is solid k.
    pub channel_of: Vec<u32>,
    /// Whether the frame is large enough to write its thickness channels' runs of empty pixels
    /// with streaming stores, past the cache (see `ThicknessSink::new`).
    pub streamed: bool,
    /// (pixel, distance along its ray) at which to measure the optical depth of the media in
    /// front, sorted by pixel ([`CompositeSink::probe_depths`]).
    pub probes: &'a [(u32, f32)],
}

impl Look<'_> {
    /// sRGB RGBA of linear light `c`.
    #[inline]
    pub fn encode_light(&self, c: [f32; 3]) -> [u8; 4] {
        let e = self.encoder;
        [e.encode(c[0]), e.encode(c[1]), e.encode(c[2]), 255]
    }
}

/// The compositor of one band of rows. Its output values are the band's sRGB RGBA bytes, four
/// a pixel (in the thickness mode they are left for [`CompositeSink::paint_false_color`], and
/// those of pixels it composites directly for [`RaySink::end_band`]).
pub(crate) struct CompositeSink<'a> {
    look: &'a Look<'a>,
    /// The band's thickness channels ((row, column, channel)) and what fills them, when the
    /// frame carries them.
    channels: Option<(ThicknessSink, &'a mut [f32])>,
    overlay: &'a [(u32, OverlaySample)],
    band_first_pixel: u32,
    cursor: usize,
    pending: Option<OverlaySample>,
    acc: Accumulator,
    at: (u32, u32),
    /// The band pixel of `at`.
    pixel: u32,
    union_length: f64,
    first_surface: f64,
    /// Bit p of word p / 64: band pixel p sees a solid (a stretch inside one).
    seen: Vec<u64>,
    /// Pixels whose light is left for [`RaySink::end_band`]: of one stretch, and of two solids
    /// (three stretches).
    one: Vec<Deferred<1>>,
    two: Vec<Deferred<3>>,
    /// Per pixel of the band in the thickness mode: [union thickness, distance of the first
    /// surface].
    pub lengths: Vec<[f32; 2]>,
    /// The probes of the band, the first not behind the current pixel, and those at it.
    probes: &'a [(u32, f32)],
    probe_cursor: usize,
    probing: std::ops::Range<usize>,
    /// Per probe of the band, the optical depth of the media (as in the physical mode) in
    /// front of its distance.
    pub probe_depths: Vec<f32>,
}

impl<'a> CompositeSink<'a> {
    /// The compositor of the band of `rows` rows from `y0`; `channels` are the band's thickness
    /// channels, if the frame carries them.
    pub fn new(look: &'a Look<'a>, y0: u32, rows: u32, channels: Option<&'a mut [f32]>) -> Self {
        let (first, end) = (y0 * look.width, (y0 + rows) * look.width);
        let probes = {
            let p = look.probes;
            &p[p.partition_point(|q| q.0 < first)..p.partition_point(|q| q.0 < end)]
        };
        CompositeSink {
            look,
            channels: channels.map(|c| {
                let sink = if look.channel_of.is_empty() {
                    ThicknessSink::new(look.solids, look.streamed)
                } else {
                    ThicknessSink::of_pieces(look.solids, look.streamed, look.channel_of.clone())
                };
                (sink, c)
            }),
            overlay: look.overlay.range(first, end),
            band_first_pixel: first,
            cursor: 0,
            pending: None,
            acc: Accumulator::default(),
            at: (0, 0),
            pixel: 0,
            union_length: 0.0,
            first_surface: f64::INFINITY,
            seen: vec![0; (end - first).div_ceil(64) as usize],
            one: ONE.take(),
            two: TWO.take(),
            lengths: if look.false_color {
                LENGTHS.take()
            } else {
                Vec::new()
            },
            probes,
            probe_cursor: 0,
            probing: 0..0,
            probe_depths: vec![0.0; probes.len()],
        }
    }

    /// Whether the current pixel's light follows from its stretches' media alone: no thickness
    /// channels to fill, no overlay sample along it, no probe at it, no highlights, not the
    /// thickness mode.
    fn composites_directly(&self) -> bool {
        self.channels.is_none()
            && self.pending.is_none()
            && self.probing.is_empty()
            && self.look.specular.is_none()
            && !self.look.false_color
    }

    /// Sets [`CompositeSink::probing`] to the probes at band pixel `p` (pixels come in
    /// increasing order).
    fn find_probes(&mut self, p: u32) {
        let probes = self.probes;
        while self.probe_cursor < probes.len() && probes[self.probe_cursor].0 < p {
            self.probe_cursor += 1;
        }
        let end = self.probe_cursor
            + probes[self.probe_cursor..]
                .iter()
                .take_while(|q| q.0 == p)
                .count();
        self.probing = self.probe_cursor..end;
    }

    /// Adds the optical depth of the stretch `start..end` inside `inside` that lies in front of
    /// each probe at the current pixel.
    fn measure_probes(&mut self, start: f64, end: f64, inside: &[u32]) {
        let sigma = self.look.media.extinction(inside);
        for k in self.probing.clone() {
            let front = (end.min(f64::from(self.probes[k].1)) - start).max(0.0);
            self.probe_depths[k] += sigma * front as f32;
        }
    }

    /// Writes the light gathered, over the background, as the pixel's sRGB.
    #[inline]
    fn write_light(&self, out: &mut [u8]) {
        out.copy_from_slice(&self.look.encode_light(self.acc.over(self.look.background)));
    }

    /// The current pixel sees a solid.
    #[inline]
    fn mark_seen(&mut self) {
        let p = self.pixel;
        self.seen[(p / 64) as usize] |= 1 << (p % 64);
    }

    /// How many of the band's pixels `from..to` see a solid: a word of 64 pixels at a time
    /// (the legend asks this of every row of each place it might go).
    pub fn seeing(&self, from: u32, to: u32) -> u32 {
        if from >= to {
            return 0;
        }
        let (first, last) = ((from / 64) as usize, ((to - 1) / 64) as usize);
        // Bits of the first and last words that lie inside the range.
        let head = u64::MAX << (from % 64);
        let tail = u64::MAX >> (63 - (to - 1) % 64);
        if first == last {
            return (self.seen[first] & head & tail).count_ones();
        }
        let inner: u32 = self.seen[first + 1..last]
            .iter()
            .map(|w| w.count_ones())
            .sum();
        (self.seen[first] & head).count_ones() + inner + (self.seen[last] & tail).count_ones()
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
            self.acc.layer(o.color, o.alpha);
            self.pending = None;
        }
    }
}

impl Drop for CompositeSink<'_> {
    fn drop(&mut self) {
        LENGTHS.give(std::mem::take(&mut self.lengths));
        ONE.give(std::mem::take(&mut self.one));
        TWO.give(std::mem::take(&mut self.two));
    }
}

impl RaySink for CompositeSink<'_> {
    type Value = u8;

    fn begin(&mut self, x: u32, y: u32) {
        if let Some((t, _)) = &mut self.channels {
            t.begin(x, y);
        }
        self.at = (x, y);
        let p = y * self.look.width + x;
        self.pixel = p - self.band_first_pixel;
        self.find_probes(p);
        self.acc = Accumulator::default();
        self.union_length = 0.0;
        self.first_surface = f64::INFINITY;
        self.pending = self.overlay_at(p);
    }

    fn segment(&mut self, start: f64, end: f64, inside: &[u32]) {
        if let Some((t, _)) = &mut self.channels {
            t.segment(start, end, inside);
        }
        self.mark_seen();
        if !self.probing.is_empty() {
            self.measure_probes(start, end, inside);
        }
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
            self.acc.medium(sigma, e, (mid - start) as f32);
            self.overlay_before(mid);
            self.acc.medium(sigma, e, (end - mid) as f32);
        } else {
            self.acc.medium(sigma, e, (end - start) as f32);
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
            self.acc.reflect([h as f32; 3]);
        }
    }

    fn invalid(&mut self) {
        if let Some((t, _)) = &mut self.channels {
            t.invalid();
        }
        self.acc.color = [f32::NAN; 3];
    }

    // Inlined into the sweep, which then keeps `one` in registers.
    #[inline]
    fn one_stretch(&mut self, one: OneStretch, out: &mut [u8]) {
        // The commonest pixel, when nothing else lies along its ray: one stretch of one
        // medium over the background.
        if !self.composites_directly() {
            one.replay(self);
            self.finish(out);
            return;
        }
        let length = one.exit - one.enter;
        if length > 0.0 {
            self.mark_seen();
        }
        let stretches = [(self.look.media.alone(one.solid), length as f32)];
        self.one.push(Deferred::new(self.pixel, stretches));
    }

    fn end_band(&mut self, out: &mut [u8]) {
        if let Some((t, channels)) = &mut self.channels {
            t.end_band(channels);
        }
        composite_deferred(self.look, &self.one, out);
        composite_deferred(self.look, &self.two, out);
        self.one.clear();
        self.two.clear();
    }

    fn two_solids(&mut self, two: &TwoSolids<'_>, window: RayWindow, out: &mut [u8]) {
        // The next commonest pixel, on the same conditions and where the media of its three
        // stretches were made ahead (scenes of at most 16 solids): the stretches in the order
        // the sweep would give them, from where the first solid is left.
        let (first, second) = (two.first, two.second);
        let both = [first.min(second), first.max(second)];
        let (middle, last): (&[u32], &[u32]) = match two.first_exit {
            1 => (&[], &[second]),
            2 => (&both, &[second]),
            _ => (&both, &[first]),
        };
        let insides = [&[first][..], middle, last];
        let media = &self.look.media;
        let keys = self
            .composites_directly()
            .then(|| insides.map(|inside| media.key(inside)));
        let Some([Some(a), Some(b), Some(c)]) = keys else {
            two.replay(window, self);
            self.finish(out);
            return;
        };
        let t = two.distances(window);
        let lengths = [t[1] - t[0], t[2] - t[1], t[3] - t[2]];
        if (0..3).any(|k| !insides[k].is_empty() && lengths[k] > 0.0) {
            self.mark_seen();
        }
        let stretches = [
            (a, lengths[0] as f32),
            (b, lengths[1] as f32),
            (c, lengths[2] as f32),
        ];
        self.two.push(Deferred::new(self.pixel, stretches));
    }

    fn empty(&mut self, x: u32, y: u32, n: u32, out: &mut [u8]) {
        if let Some((t, channels)) = &mut self.channels {
            let (c, first) = (
                self.look.solids + 1,
                (y * self.look.width + x - self.band_first_pixel) as usize,
            );
            t.empty(x, y, n, &mut channels[first * c..(first + n as usize) * c]);
        }
        if self.look.false_color {
            self.lengths
                .extend(std::iter::repeat_n([0.0, f32::INFINITY], n as usize));
            return;
        }
        let background = self.look.encode_light(self.look.background);
        let first = y * self.look.width + x;
        let (mut p, end) = (first, first + n);
        let byte = |p: u32| 4 * (p - first) as usize;
        // Runs of plain background between the overlay's pixels, written in bulk.
        while p < end {
            while self.cursor < self.overlay.len() && self.overlay[self.cursor].0 < p {
                self.cursor += 1;
            }
            let next = self.overlay.get(self.cursor).map_or(end, |o| o.0.min(end));
            for o in out[byte(p)..byte(next)].chunks_exact_mut(4) {
                o.copy_from_slice(&background);
            }
            if next == end {
                break;
            }
            let o = self.overlay[self.cursor].1;
            let mut acc = Accumulator::default();
            acc.layer(o.color, o.alpha);
            out[byte(next)..byte(next + 1)]
                .copy_from_slice(&self.look.encode_light(acc.over(self.look.background)));
            p = next + 1;
        }
    }

    fn finish(&mut self, out: &mut [u8]) {
        if let Some((t, channels)) = &mut self.channels {
            let c = self.look.solids + 1;
            let p = self.pixel as usize;
            t.finish(&mut channels[p * c..(p + 1) * c]);
        }
        if self.look.false_color {
            self.lengths
                .push([self.union_length as f32, self.first_surface as f32]);
            return;
        }
        self.overlay_before(f64::INFINITY);
        self.write_light(out);
    }
}

impl CompositeSink<'_> {
    /// In the thickness mode, writes this band's pixels as sRGB RGBA into `out` (the band's
    /// rows of the frame), once the sweep is done: `top` is the thickness at the top of the
    /// colormap; the overlay is laid over the false colour, faint where it lies behind the
    /// first surface.
    pub fn paint_false_color(&self, top: f64, out: &mut [u8]) {
        let look = self.look;
        let mut overlay = self.overlay.iter().peekable();
        for (i, (px, rgba)) in self.lengths.iter().zip(out.chunks_exact_mut(4)).enumerate() {
            let [length, front] = *px;
            let mut c = if length > 0.0 {
                viridis(f64::from(length) / top).map(|c| c as f32)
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
                let a = o.alpha * k;
                for (c, &o) in c.iter_mut().zip(&o.color) {
                    *c = o * k + (1.0 - a) * *c;
                }
            }
            rgba.copy_from_slice(&self.look.encode_light(c));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::mode::Mode;
    use crate::render::pipeline::BACKGROUND;
    use crate::render::resolve::color::linear;
    use crate::render::resolve::sweep::two_solid_cases;
    use crate::scene::{Scene, SceneSolid};
    use crate::solid::SolidKind;
    use crate::solid::{shapes::icosphere, MeshSolid};
    use glam::DVec3;
    use std::sync::Arc;

    /// Whether the band's pixel `p` sees a solid, read bit by bit.
    fn sees(sink: &CompositeSink<'_>, p: u32) -> bool {
        sink.seen[(p / 64) as usize] >> (p % 64) & 1 == 1
    }

    /// Pixel 1's bytes and whether it sees a solid, made once by `fast` (and the band's end,
    /// where the sink may write them) and once by `slow` followed by `finish`.
    fn both_ways<'a>(
        sink: &mut CompositeSink<'a>,
        fast: impl FnOnce(&mut CompositeSink<'a>, &mut [u8]),
        slow: impl FnOnce(&mut CompositeSink<'a>),
    ) -> [([u8; 4], bool); 2] {
        let (mut band, mut b) = ([0u8; 16], [0u8; 4]);
        sink.begin(1, 0);
        fast(sink, &mut band[4..8]);
        sink.end_band(&mut band);
        let a: [u8; 4] = band[4..8].try_into().unwrap();
        let a_seen = sees(sink, 1);
        sink.seen.fill(0);
        sink.begin(1, 0);
        slow(sink);
        sink.finish(&mut b);
        let b_seen = sees(sink, 1);
        sink.seen.fill(0);
        [(a, a_seen), (b, b_seen)]
    }

    static NO_OVERLAY: std::sync::LazyLock<Overlay> = std::sync::LazyLock::new(Overlay::default);

    /// The compositor's `Look` at the pattern and sample solids of `scene` in `mode`.
    fn look_of(scene: &Scene, mode: Mode, overlay: &'static Overlay) -> Look<'static> {
        Look {
            media: Media::new(scene, mode, 1.0),
            specular: None,
            overlay,
            background: linear(BACKGROUND).map(|c| c as f32),
            encoder: SrgbEncoder::shared(),
            width: 4,
            false_color: false,
            solids: scene.solids.len(),
            channel_of: Vec::new(),
            streamed: false,
            probes: &[],
        }
    }

    /// Two solids of density 1 and one of none (nothing absorbs along it).
    fn three_solids() -> Scene {
        let solid = |kind, density| {
            let mesh = icosphere(1, DVec3::splat(0.5), 0.2);
            let mut s = SceneSolid::new("s", kind, Arc::new(MeshSolid::new(mesh).unwrap()));
            s.density = density;
            s
        };
        Scene {
            solids: vec![
                solid(SolidKind::Pattern, 1.0),
                solid(SolidKind::Samples, 0.0),
                solid(SolidKind::Samples, 1.0),
            ],
            ..Scene::default()
        }
    }

    #[test]
    fn seeing_counts_what_sees_would() {
        let look = look_of(&three_solids(), Mode::Physical, &NO_OVERLAY);
        let mut sink = CompositeSink::new(&look, 0, 50, None);
        // A scatter of pixels over the band's 200 (4 × 50), words and their ends among them.
        for p in (0..200u32).filter(|p| p * 7919 % 13 < 5 || [63, 64, 127, 128].contains(p)) {
            sink.pixel = p;
            sink.mark_seen();
        }
        for from in 0..200 {
            for to in from..=200 {
                let one_by_one = (from..to).filter(|&p| sees(&sink, p)).count() as u32;
                assert_eq!(sink.seeing(from, to), one_by_one, "{from}..{to}");
            }
        }
    }

    #[test]
    fn two_solids_composite_what_the_sweep_would() {
        let scene = three_solids();
        // Solid 1 has no density.
        for mode in [Mode::Physical, Mode::Intersection, Mode::SamplesFirst] {
            let look = look_of(&scene, mode, &NO_OVERLAY);
            let mut sink = CompositeSink::new(&look, 0, 1, None);
            for order in two_solid_cases::ORDERS {
                for depths in [[1.0, 1.25, 2.5, 3.0], [0.1, 0.2, 0.7, 1e6]] {
                    let (fragments, sources) = two_solid_cases::pixel(&order, depths);
                    let two = TwoSolids::of(&fragments, &sources, 3).expect("two solids");
                    // A near plane past the first crossings clamps them to it, and so does
                    // a window's end the last ones.
                    for window in [
                        RayWindow::from_near(0.0, 1.0),
                        RayWindow::from_near(1.5, 1.3),
                        RayWindow::new(0.2, 2.0, 1.3),
                    ] {
                        let [fast, slow] = both_ways(
                            &mut sink,
                            |s, out| s.two_solids(&two, window, out),
                            |s| two.replay(window, s),
                        );
                        assert_eq!(fast, slow, "{mode:?} {order:?} {depths:?} {window:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn deferred_pixels_four_at_a_time_are_one_at_a_time() {
        let scene = three_solids();
        let lengths = [
            0.0,
            -0.5,
            f32::NAN,
            1e-9,
            1e-3,
            0.0017,
            0.3,
            1.0,
            50.0,
            1e6,
            f32::INFINITY,
        ];
        for mode in [Mode::Physical, Mode::Intersection, Mode::SamplesFirst] {
            let look = look_of(&scene, mode, &NO_OVERLAY);
            let media = &look.media;
            // Each solid alone (solid 1 has no density), a pair, nothing, and past the solids.
            let keys = [
                media.alone(0),
                media.alone(1),
                media.alone(2),
                media.key(&[0, 2]).unwrap(),
                media.key(&[]).unwrap(),
                media.alone(7),
            ];
            let stretch = |i: usize| {
                (
                    keys[i % keys.len()],
                    lengths[i / keys.len() % lengths.len()],
                )
            };
            let n = keys.len() * lengths.len();
            let one: Vec<Deferred<1>> = (0..n)
                .map(|i| Deferred::new(i as u32, [stretch(i)]))
                .collect();
            let three: Vec<Deferred<3>> = (0..n)
                .map(|i| {
                    Deferred::new(
                        i as u32,
                        [stretch(i), stretch(i * 7 + 3), stretch(i * 13 + 5)],
                    )
                })
                .collect();
            let (mut together, mut alone) = (vec![0u8; 4 * n], vec![0u8; 4 * n]);
            composite_deferred(&look, &one, &mut together);
            for d in one.chunks(1) {
                composite_deferred(&look, d, &mut alone);
            }
            assert_eq!(together, alone, "{mode:?}, one stretch");
            composite_deferred(&look, &three, &mut together);
            for d in three.chunks(1) {
                composite_deferred(&look, d, &mut alone);
            }
            assert_eq!(together, alone, "{mode:?}, three stretches");
        }
    }

    #[test]
    fn one_stretch_composites_what_the_sweep_would() {
        let scene = three_solids();
        for mode in [Mode::Physical, Mode::Intersection] {
            let look = look_of(&scene, mode, &NO_OVERLAY);
            let mut sink = CompositeSink::new(&look, 0, 1, None);
            // Solid 1 has no density: nothing absorbs along it.
            for (solid, enter, exit) in [(0, 1.0, 1.3), (0, 2.0, 2.0), (1, 0.5, 0.9), (0, 0.1, 1e6)]
            {
                let one = OneStretch {
                    solid,
                    enter,
                    exit,
                    tag: 3,
                    entered: true,
                };
                let [fast, slow] = both_ways(
                    &mut sink,
                    |s, out| s.one_stretch(one, out),
                    |s| one.replay(s),
                );
                assert_eq!(fast, slow, "{mode:?} {one:?}");
            }
        }
    }
}
