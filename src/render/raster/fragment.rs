//! Per-pixel fragment lists: what scan conversion leaves at each covered pixel centre.
//!
//! A fragment is its view depth and its *source*: the triangle setup that made it, numbered
//! within the band of rows it lies in, whose [`Source`] entry holds the solid, the facing and
//! the tag of the source triangle. Packing a fragment into one u64 (depth above, source below)
//! makes a pixel's sort a sort of integers and keeps a band's lists small (8 bytes a fragment).
//!
//! Depth is kept as an f32 (relative precision 2⁻²⁴, DESIGN.md §1 allows it); rounding to f32
//! is monotone, so it never reorders two depths, and it merges the two copies of a face that
//! two solids share into one depth, so their events are applied together.

use std::cell::RefCell;

use crate::render::pool::Pool;

/// Recycled buffers of finished frames' bands, for the next frame.
static FRAGMENTS: Pool<Fragment> = Pool::new();
static RUNS: Pool<Run> = Pool::new();
static SOURCES: Pool<Source> = Pool::new();

/// A band's raw buffers, kept by each thread from band to band.
///
/// # Guarantees
/// `counts` is all zero between bands.
#[derive(Default)]
struct Scratch {
    raw: Vec<u64>,
    ends: Vec<u32>,
    planes: Vec<DepthPlane>,
    counts: Vec<u32>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// One fragment, packed for sorting: `depth_bits << 32 | source`, so fragments order by depth,
/// then by source (the order in which the band met their triangles).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Fragment(u64);

impl Fragment {
    /// A fragment at view depth `depth` from the band's source `source`.
    #[inline]
    pub fn new(depth: f64, source: u32) -> Fragment {
        Fragment::from_bits(depth_bits(depth), source)
    }

    #[inline]
    fn from_bits(depth_bits: u32, source: u32) -> Fragment {
        Fragment((u64::from(depth_bits) << 32) | u64::from(source))
    }

    /// View depth (prism units along the view axis).
    #[inline]
    pub fn depth(self) -> f32 {
        f32::from_bits(self.depth_bits())
    }

    /// The f32 bit pattern of the depth: equal patterns are equal depths.
    #[inline]
    pub fn depth_bits(self) -> u32 {
        (self.0 >> 32) as u32
    }

    /// The index of the fragment's [`Source`] in its band.
    #[inline]
    pub fn source(self) -> u32 {
        self.0 as u32
    }
}

/// The largest solid index a fragment can carry.
pub const MAX_SOLID: u32 = (1 << 31) - 1;

/// What a band's fragments of one triangle setup share: solid, facing and source triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Source {
    /// `solid << 1 | entering`.
    solid_facing: u32,
    /// Index of the source triangle in the concatenation of all meshes (for normals).
    tag: u32,
}

impl Source {
    #[inline]
    pub fn new(solid: u32, entering: bool, tag: u32) -> Source {
        Source {
            solid_facing: ((solid & MAX_SOLID) << 1) | u32::from(entering),
            tag,
        }
    }

    #[inline]
    pub fn solid(self) -> u32 {
        self.solid_facing >> 1
    }

    /// Whether the ray enters the solid here (a front face); otherwise it leaves.
    #[inline]
    pub fn entering(self) -> bool {
        self.solid_facing & 1 == 1
    }

    #[inline]
    pub fn tag(self) -> u32 {
        self.tag
    }
}

/// A fragment with its source resolved (what [`FragmentLists::at`] returns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    depth: f32,
    source: Source,
}

impl Crossing {
    /// View depth (prism units along the view axis).
    pub fn depth(&self) -> f32 {
        self.depth
    }

    pub fn solid(&self) -> u32 {
        self.source.solid()
    }

    /// Whether the ray enters the solid here (a front face); otherwise it leaves.
    pub fn entering(&self) -> bool {
        self.source.entering()
    }

    /// Index of the source triangle in the concatenation of all meshes.
    pub fn tag(&self) -> u32 {
        self.source.tag()
    }
}

/// Order-preserving bits of a depth: non-negative f32 patterns compare like the values.
/// Negative depths (rounding just in front of the near plane) become 0; NaN stays NaN and
/// sorts last, so it shows as a NaN pixel instead of vanishing.
#[inline]
pub fn depth_bits(depth: f64) -> u32 {
    // On the bits, so that it compiles to selects: a positive f32 is a positive i32.
    let bits = (depth as f32).to_bits();
    let kept = if (bits as i32) > 0 { bits } else { 0 };
    if bits & 0x7fff_ffff > f32::INFINITY.to_bits() {
        f32::NAN.to_bits()
    } else {
        kept
    }
}

/// A pixel of a band with fragments, and where its list ends in the band's fragments.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Run {
    /// The pixel, row-major from the first row of its band.
    pub pixel: u32,
    pub end: u32,
}

/// The fragments of a band of rows, grouped by pixel and sorted within each pixel.
///
/// # Guarantees
/// `runs` lists the band's pixels that have fragments, increasing; run i's fragments are
/// `fragments[runs[i-1].end..runs[i].end]` (from 0 for the first), sorted by depth, then
/// source. Every source index is below `sources.len()`.
#[derive(Debug, Clone, Default)]
pub struct Band {
    pub y0: u32,
    pub rows: u32,
    fragments: Vec<Fragment>,
    runs: Vec<Run>,
    sources: Vec<Source>,
}

impl Drop for Band {
    fn drop(&mut self) {
        FRAGMENTS.give(std::mem::take(&mut self.fragments));
        RUNS.give(std::mem::take(&mut self.runs));
        SOURCES.give(std::mem::take(&mut self.sources));
    }
}

/// The depth interpolant of a triangle setup as a plane over its pixels: at pixel column
/// `x0 + dx` and row `y0 + dy` of its bounds it is `at_origin + dx·per_column + dy·per_row`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DepthPlane {
    pub at_origin: f64,
    pub per_column: f64,
    pub per_row: f64,
}

impl DepthPlane {
    #[inline]
    fn at(&self, dx: u32, dy: u32) -> f64 {
        self.at_origin + f64::from(dx) * self.per_column + f64::from(dy) * self.per_row
    }
}

/// A raw fragment: its pixel in the band and its column and row in its triangle's bounds
/// (each below 2¹⁶: viewports are at most 16384 a side).
#[inline]
pub fn raw_fragment(pixel: u32, dx: u32, dy: u32) -> u64 {
    (u64::from(pixel) << 32) | u64::from(dy << 16) | u64::from(dx & 0xffff)
}

/// How a raw fragment changes from one pixel to the next to its right.
pub const RAW_NEXT_COLUMN: u64 = (1 << 32) | 1;

/// A band's fragments as the coverage pass leaves them, before grouping by pixel.
///
/// # Guarantees
/// `raw[..len]` are the raw fragments (see [`raw_fragment`]); those of source s are
/// `raw[ends[s-1]..ends[s]]` (from 0 for the first) and lie on `planes[s]`; `counts[p]` is how
/// many raw fragments pixel p has. Slots beyond `len` are scratch.
pub struct RawBand {
    raw: Vec<u64>,
    len: usize,
    ends: Vec<u32>,
    planes: Vec<DepthPlane>,
    sources: Vec<Source>,
    counts: Vec<u32>,
}

impl RawBand {
    /// Empty buffers (recycled when possible) for a band of `pixels` pixels.
    pub fn new(pixels: u32) -> RawBand {
        let Scratch {
            raw,
            mut ends,
            mut planes,
            mut counts,
        } = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
        ends.clear();
        planes.clear();
        // The scratch counts are all zero (see `Band::new`).
        counts.resize(pixels as usize, 0);
        RawBand {
            raw,
            len: 0,
            ends,
            planes,
            sources: SOURCES.take(),
            counts,
        }
    }

    /// `n` scratch slots after the raw fragments so far, and the per-pixel counts. A caller
    /// writes candidates into the slots in order, keeps the first k (counting each in
    /// `counts`) and calls [`RawBand::commit`] with k.
    #[inline]
    pub fn slots(&mut self, n: usize) -> (&mut [u64], &mut [u32]) {
        let need = self.len + n;
        if self.raw.len() < need {
            self.raw.resize(need.max(2 * self.raw.len()), 0);
        }
        (&mut self.raw[self.len..need], &mut self.counts)
    }

    /// Keeps the first `k` slots as raw fragments of `source` on `plane` (nothing when k is 0).
    #[inline]
    pub fn commit(&mut self, k: usize, source: Source, plane: DepthPlane) {
        if k > 0 {
            self.len += k;
            self.ends.push(self.len as u32);
            self.planes.push(plane);
            self.sources.push(source);
        }
    }

    /// The raw fragments so far.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Band {
    /// Groups a band's raw fragments by pixel and sorts each pixel's list: a counting sort on
    /// the pixel (whose counts the coverage pass made), then an insertion sort of each list.
    /// `depth_of` turns a depth interpolant into view depth.
    pub fn new(y0: u32, rows: u32, raw: RawBand, depth_of: impl Fn(f64) -> f64) -> Band {
        let RawBand {
            raw,
            len,
            ends,
            planes,
            sources,
            mut counts,
        } = raw;
        let mut runs = RUNS.take();
        // Counts of non-empty pixels become their first slot, and those pixels the runs. Most
        // of an image is empty: blocks of empty pixels are passed over whole.
        let mut total = 0u32;
        for (block, cs) in counts.chunks_mut(16).enumerate() {
            if cs.iter().fold(0, |a, &c| a | c) == 0 {
                continue;
            }
            for (k, c) in cs.iter_mut().enumerate() {
                let n = *c;
                if n != 0 {
                    *c = total;
                    total += n;
                    runs.push(Run {
                        pixel: (block * 16 + k) as u32,
                        end: total,
                    });
                }
            }
        }
        // Every slot is written below.
        let mut fragments = FRAGMENTS.take_stale(total as usize, Fragment::default());
        let mut start = 0usize;
        for (s, (&end, plane)) in ends.iter().zip(&planes).enumerate() {
            for &r in &raw[start..(end as usize).min(len)] {
                let slot = &mut counts[(r >> 32) as usize];
                let depth = depth_of(plane.at(r as u32 & 0xffff, (r as u32) >> 16));
                fragments[*slot as usize] = Fragment::from_bits(depth_bits(depth), s as u32);
                *slot += 1;
            }
            start = end as usize;
        }
        let mut a = 0usize;
        for run in &runs {
            let b = run.end as usize;
            if b - a > 1 {
                sort_pixel(&mut fragments[a..b]);
            }
            a = b;
        }
        // Back to all zero for the next band: only the counts of pixels with fragments moved.
        for run in &runs {
            counts[run.pixel as usize] = 0;
        }
        SCRATCH.with(|s| {
            *s.borrow_mut() = Scratch {
                raw,
                ends,
                planes,
                counts,
            }
        });
        Band {
            y0,
            rows,
            fragments,
            runs,
            sources,
        }
    }

    /// The band's sources, indexed by [`Fragment::source`].
    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    /// Every pixel with fragments, increasing, with its sorted list.
    pub fn pixels(&self) -> impl Iterator<Item = (u32, &[Fragment])> + '_ {
        let mut start = 0usize;
        self.runs.iter().map(move |r| {
            let list = &self.fragments[start..r.end as usize];
            start = r.end as usize;
            (r.pixel, list)
        })
    }

    /// The sorted fragments of the band's pixel `p`.
    pub fn pixel(&self, p: u32) -> &[Fragment] {
        let i = self.runs.partition_point(|r| r.pixel < p);
        match self.runs.get(i) {
            Some(r) if r.pixel == p => {
                let a = if i == 0 { 0 } else { self.runs[i - 1].end };
                &self.fragments[a as usize..r.end as usize]
            }
            _ => &[],
        }
    }

    /// Number of fragments.
    pub fn len(&self) -> usize {
        self.fragments.len()
    }

    pub fn is_empty(&self) -> bool {
        self.fragments.is_empty()
    }
}

/// Where a sweep gets the bands of an image: made ahead ([`FragmentLists`]) or made when asked
/// for (the rasterizer's `Prepared`).
///
/// # Guarantees
/// Band b covers rows `b · band_rows` up to the next band or `height`; its pixels are numbered
/// row-major from its first row, `width` a row. Asking twice for a band gives the same band.
pub trait BandSource: Sync {
    fn width(&self) -> u32;
    fn height(&self) -> u32;
    fn band_rows(&self) -> u32;

    /// How many bands cover the image.
    fn bands(&self) -> usize {
        self.height().div_ceil(self.band_rows()) as usize
    }

    /// Calls `f` with band `b`.
    fn with_band<R>(&self, b: usize, f: impl FnOnce(&Band) -> R) -> R;
}

impl BandSource for FragmentLists {
    fn width(&self) -> u32 {
        self.width
    }

    fn height(&self) -> u32 {
        self.height
    }

    fn band_rows(&self) -> u32 {
        self.band_rows
    }

    fn with_band<R>(&self, b: usize, f: impl FnOnce(&Band) -> R) -> R {
        f(&self.bands[b])
    }
}

/// Every pixel's fragment list for one view.
#[derive(Debug, Clone)]
pub struct FragmentLists {
    pub width: u32,
    pub height: u32,
    pub band_rows: u32,
    /// Bands of `band_rows` rows from the top (the last may be shorter).
    pub bands: Vec<Band>,
}

impl FragmentLists {
    /// The sorted fragments at pixel (x, y), their sources resolved.
    pub fn at(&self, x: u32, y: u32) -> Vec<Crossing> {
        let band = &self.bands[(y / self.band_rows) as usize];
        band.pixel((y - band.y0) * self.width + x)
            .iter()
            .map(|f| Crossing {
                depth: f.depth(),
                source: band.sources[f.source() as usize],
            })
            .collect()
    }

    /// Total number of fragments.
    pub fn len(&self) -> usize {
        self.bands.iter().map(Band::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Sorts one pixel's fragments: insertion sort, as lists are short (a few per solid).
#[inline]
pub fn sort_pixel(f: &mut [Fragment]) {
    if let [a, b] = f {
        // The commonest list: one solid entered and left.
        if *a > *b {
            std::mem::swap(a, b);
        }
        return;
    }
    if f.len() > 24 {
        f.sort_unstable();
        return;
    }
    for i in 1..f.len() {
        let x = f[i];
        let mut j = i;
        while j > 0 && f[j - 1] > x {
            f[j] = f[j - 1];
            j -= 1;
        }
        f[j] = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragments_order_by_depth_then_source() {
        let a = Fragment::new(1.0, 7);
        let b = Fragment::new(1.5, 0);
        let c = Fragment::new(1.5, 1);
        assert!(a < b && b < c);
        assert_eq!((b.source(), b.depth()), (0, 1.5));
        assert_eq!(Fragment::new(-1e-9, 0).depth(), 0.0);
        assert_eq!(Fragment::new(-0.0, 0).depth_bits(), 0);
        assert_eq!(Fragment::new(f64::INFINITY, 0).depth(), f32::INFINITY);
        assert!(Fragment::new(-f64::NAN, 0).depth().is_nan());
        let nan = Fragment::new(f64::NAN, 0);
        assert!(nan > Fragment::new(f64::INFINITY, 3));
        let mut v = vec![c, a, b, a];
        sort_pixel(&mut v);
        assert_eq!(v, vec![a, a, b, c]);
        let s = Source::new(MAX_SOLID, true, 9);
        assert_eq!((s.solid(), s.entering(), s.tag()), (MAX_SOLID, true, 9));
    }

    #[test]
    fn bands_group_by_pixel_and_sort() {
        let pixels = 262_144u32;
        let mut raw = RawBand::new(pixels);
        let mut expected = Vec::new();
        let plane = DepthPlane {
            at_origin: 1.0,
            per_column: 0.5,
            per_row: 2.0,
        };
        for s in 0..200u32 {
            let (slots, counts) = raw.slots(12);
            for k in 0..10u32 {
                let i = s * 10 + k;
                let pixel = (i * 7919) % 300_000 % pixels;
                let (dx, dy) = (i % 13, i % 5);
                slots[k as usize] = raw_fragment(pixel, dx, dy);
                counts[pixel as usize] += 1;
                let z = 1.0 + 0.5 * f64::from(dx) + 2.0 * f64::from(dy);
                expected.push((pixel, Fragment::new(2.0 * z, s)));
            }
            // Two candidates past the kept ones, which must not count.
            slots[10] = raw_fragment(0, 1, 1);
            raw.commit(10, Source::new(s % 3, s % 2 == 0, s), plane);
        }
        raw.commit(0, Source::new(0, true, 999), plane);
        assert_eq!(raw.len(), 2000);
        let band = Band::new(0, 16, raw, |z| 2.0 * z);
        expected.sort();
        let got: Vec<(u32, Fragment)> = band
            .pixels()
            .flat_map(|(p, l)| l.iter().map(move |&f| (p, f)))
            .collect();
        assert_eq!(got, expected);
        let p = expected[100].0;
        assert_eq!(
            band.pixel(p).len(),
            expected.iter().filter(|e| e.0 == p).count()
        );
        assert!(band.pixel(pixels - 1).is_empty() || expected.iter().any(|e| e.0 == pixels - 1));
        assert_eq!(band.sources()[5], Source::new(2, false, 5));
    }
}
