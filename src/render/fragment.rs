//! Per-pixel fragment lists: what scan conversion leaves at each covered pixel centre.
//!
//! A fragment is {view depth, solid, facing} plus the tag of its source triangle. Depth is kept
//! as an f32 (relative precision 2⁻²⁴, DESIGN.md §1 allows it); rounding to f32 is monotone, so
//! it never reorders two depths, and it merges the two copies of a face that two solids share
//! into one depth, so their events are applied together.

/// One fragment, packed for sorting: the sort key orders by depth, then solid, then facing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Fragment {
    /// `depth_bits << 32 | solid << 1 | entering`.
    pub key: u64,
    /// Index of the source triangle in the concatenation of all meshes (for normals).
    pub tag: u32,
}

/// The largest solid index a fragment can carry.
pub const MAX_SOLID: u32 = (1 << 31) - 1;

impl Fragment {
    #[inline]
    pub fn new(depth: f64, solid: u32, entering: bool, tag: u32) -> Fragment {
        Fragment {
            key: (u64::from(depth_bits(depth)) << 32)
                | (u64::from(solid & MAX_SOLID) << 1)
                | u64::from(entering),
            tag,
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
/// `offsets.len() == rows · width + 1`; the fragments of the band's pixel p (row-major from the
/// band's first row) are `fragments[offsets[p]..offsets[p + 1]]`, sorted by (key, tag).
#[derive(Debug, Clone, Default)]
pub struct Band {
    pub y0: u32,
    pub rows: u32,
    pub offsets: Vec<u32>,
    pub fragments: Vec<Fragment>,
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
        let p = ((y - band.y0) * self.width + x) as usize;
        &band.fragments[band.offsets[p] as usize..band.offsets[p + 1] as usize]
    }

    /// Total number of fragments.
    pub fn len(&self) -> usize {
        self.bands.iter().map(|b| b.fragments.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Sorts one pixel's fragments: insertion sort, as lists are short (a few per solid).
#[inline]
pub fn sort_pixel(f: &mut [Fragment]) {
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
    fn keys_order_by_depth_then_solid() {
        let a = Fragment::new(1.0, 7, true, 0);
        let b = Fragment::new(1.5, 0, false, 0);
        let c = Fragment::new(1.5, 1, false, 0);
        assert!(a < b && b < c);
        assert_eq!((b.solid(), b.entering(), b.depth()), (0, false, 1.5));
        assert_eq!((a.solid(), a.entering()), (7, true));
        assert_eq!(Fragment::new(-1e-9, 0, true, 0).depth(), 0.0);
        assert!(Fragment::new(f64::NAN, 0, true, 0) > Fragment::new(f64::INFINITY, 0, true, 0));
        let mut v = vec![c, a, b, a];
        sort_pixel(&mut v);
        assert_eq!(v, vec![a, a, b, c]);
    }
}
