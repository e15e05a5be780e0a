//! Per-pixel fragment lists: what scan conversion leaves at each covered pixel centre.
//!
//! A fragment is {view depth, solid, facing} plus the tag of its source triangle. Depth is kept
//! as an f32 (relative precision 2⁻²⁴, DESIGN.md §1 allows it); rounding to f32 is monotone, so
//! it never reorders two depths, and it merges the two copies of a face that two solids share
//! into one depth, so their events are applied together.

use std::cell::RefCell;

use super::pool::Pool;

/// Fragment buffers of finished frames, for the next one.
static BUFFERS: Pool<Fragment> = Pool::new();

thread_local! {
    /// The counting sort's counters and spare fragment buffer, one pair per thread.
    static SCRATCH: RefCell<(Vec<u32>, Vec<Fragment>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// An empty fragment buffer (recycled when possible).
pub fn buffer() -> Vec<Fragment> {
    BUFFERS.take()
}

/// One fragment, packed for sorting: the sort key orders by depth, then solid, then facing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Fragment {
    /// `depth_bits << 32 | solid << 1 | entering`.
    pub key: u64,
    /// Index of the source triangle in the concatenation of all meshes (for normals).
    pub tag: u32,
    /// The pixel, row-major from the first row of its band.
    pub pixel: u32,
}

/// The largest solid index a fragment can carry.
pub const MAX_SOLID: u32 = (1 << 31) - 1;

impl Fragment {
    #[inline]
    pub fn new(depth: f64, solid: u32, entering: bool, tag: u32, pixel: u32) -> Fragment {
        Fragment {
            key: (u64::from(depth_bits(depth)) << 32)
                | (u64::from(solid & MAX_SOLID) << 1)
                | u64::from(entering),
            tag,
            pixel,
        }
    }

    /// A fragment whose low key bits (`solid << 1 | entering`) are already packed.
    #[inline]
    pub fn with_low_bits(depth: f64, low_bits: u64, tag: u32, pixel: u32) -> Fragment {
        Fragment {
            key: (u64::from(depth_bits(depth)) << 32) | low_bits,
            tag,
            pixel,
        }
    }

    /// View depth (prism units along the view axis).
    #[inline]
    pub fn depth(self) -> f32 {
        f32::from_bits(self.depth_bits())
    }

    /// The f32 bit pattern of the depth: equal patterns are equal depths.
    #[inline]
    pub fn depth_bits(self) -> u32 {
        (self.key >> 32) as u32
    }

    #[inline]
    pub fn solid(self) -> u32 {
        ((self.key >> 1) as u32) & MAX_SOLID
    }

    /// Whether the ray enters the solid here (a front face); otherwise it leaves.
    #[inline]
    pub fn entering(self) -> bool {
        self.key & 1 == 1
    }
}

/// Order-preserving bits of a depth: non-negative f32 patterns compare like the values.
/// Negative depths (rounding just in front of the near plane) become 0; NaN stays NaN and
/// sorts last, so it shows as a NaN pixel instead of vanishing.
#[inline]
fn depth_bits(depth: f64) -> u32 {
    let d = depth as f32;
    if d.is_nan() {
        f32::NAN.to_bits()
    } else if d > 0.0 {
        d.to_bits()
    } else {
        0
    }
}

/// The fragments of a band of rows, grouped by pixel and sorted within each pixel.
///
/// # Guarantees
/// `fragments` is sorted by (pixel, key, tag): each pixel's list is one run, in pixel order,
/// sorted by depth, then solid, then facing (then tag).
#[derive(Debug, Clone, Default)]
pub struct Band {
    pub y0: u32,
    pub rows: u32,
    pub fragments: Vec<Fragment>,
}

impl Drop for Band {
    fn drop(&mut self) {
        BUFFERS.give(std::mem::take(&mut self.fragments));
    }
}

impl Band {
    /// Groups a band's fragments by pixel and sorts each pixel's list: a counting sort on the
    /// pixel index (stable), then an insertion sort of each pixel's run. `pixels` is the band's
    /// pixel count; fragments of pixels beyond it are dropped.
    pub fn new(y0: u32, rows: u32, pixels: u32, unsorted: Vec<Fragment>) -> Band {
        let (mut starts, mut fragments) = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
        starts.clear();
        starts.resize(pixels as usize + 1, 0);
        for f in &unsorted {
            if let Some(c) = starts.get_mut(f.pixel as usize + 1) {
                *c += 1;
            }
        }
        // Running sums: the start of each pixel's run (the loop has no bounds checks).
        let mut sum = 0;
        for s in starts.iter_mut() {
            sum += *s;
            *s = sum;
        }
        fragments.clear();
        fragments.resize(starts[pixels as usize] as usize, Fragment::default());
        for f in &unsorted {
            if let Some(s) = starts.get_mut(f.pixel as usize) {
                fragments[*s as usize] = *f;
                *s += 1;
            }
        }
        let mut a = 0;
        while a < fragments.len() {
            let mut b = a + 1;
            while b < fragments.len() && fragments[b].pixel == fragments[a].pixel {
                b += 1;
            }
            if b - a > 1 {
                sort_pixel(&mut fragments[a..b]);
            }
            a = b;
        }
        // The sorted copy is the band's; the input becomes the next band's scratch.
        SCRATCH.with(|s| *s.borrow_mut() = (starts, unsorted));
        Band {
            y0,
            rows,
            fragments,
        }
    }

    /// The sorted fragments of the band's pixel `p`.
    pub fn pixel(&self, p: u32) -> &[Fragment] {
        let a = self.fragments.partition_point(|f| f.pixel < p);
        let b = self.fragments.partition_point(|f| f.pixel <= p);
        &self.fragments[a..b]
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
    /// The sorted fragments at pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> &[Fragment] {
        let band = &self.bands[(y / self.band_rows) as usize];
        band.pixel((y - band.y0) * self.width + x)
    }

    /// Total number of fragments.
    pub fn len(&self) -> usize {
        self.bands.iter().map(|b| b.fragments.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Sorts one pixel's fragments by (key, tag): insertion sort, as lists are short (a few per
/// solid). All fragments of the list share their pixel.
#[inline]
pub fn sort_pixel(f: &mut [Fragment]) {
    if f.len() > 24 {
        f.sort_unstable();
        return;
    }
    for i in 1..f.len() {
        let x = f[i];
        let mut j = i;
        while j > 0 && (f[j - 1].key, f[j - 1].tag) > (x.key, x.tag) {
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
    fn keys_order_by_depth_then_solid() {
        let a = Fragment::new(1.0, 7, true, 0, 0);
        let b = Fragment::new(1.5, 0, false, 0, 0);
        let c = Fragment::new(1.5, 1, false, 0, 0);
        assert!(a < b && b < c);
        assert_eq!((b.solid(), b.entering(), b.depth()), (0, false, 1.5));
        assert_eq!((a.solid(), a.entering()), (7, true));
        assert_eq!(Fragment::new(-1e-9, 0, true, 0, 0).depth(), 0.0);
        let nan = Fragment::new(f64::NAN, 0, true, 0, 0);
        assert!(nan > Fragment::new(f64::INFINITY, 0, true, 0, 0));
        let mut v = vec![c, a, b, a];
        sort_pixel(&mut v);
        assert_eq!(v, vec![a, a, b, c]);
    }

    #[test]
    fn bands_group_by_pixel_and_sort() {
        let mut v = Vec::new();
        for k in 0..2000u32 {
            let pixel = (k * 7919) % 300_000 % 262_144;
            v.push(Fragment::new(
                f64::from(k % 13),
                k % 3,
                k % 2 == 0,
                k,
                pixel,
            ));
        }
        let band = Band::new(0, 16, 262_144, v.clone());
        let mut expected = v;
        expected.sort_by_key(|f| (f.pixel, f.key, f.tag));
        assert_eq!(band.fragments, expected);
        let p = expected[100].pixel;
        assert!(band.pixel(p).iter().all(|f| f.pixel == p) && !band.pixel(p).is_empty());
    }
}
