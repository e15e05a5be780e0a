//! Fixed-point screen coordinates: every conversion between floating-point pixels and the
//! rasterizer's integers lives here.
//!
//! Screen space is in pixels, x to the right and y down, with pixel (i, j) covering
//! [i, i+1) × [j, j+1) and its centre at (i + ½, j + ½) (DESIGN.md §11).

/// Sub-pixel bits of a snapped coordinate.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in [`Fx8`] units.
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in [`Fx8`] units: the offset of a pixel centre.
pub const HALF: i64 = ONE / 2;

/// A snapped screen coordinate: pixels in 24.8 fixed point (8 sub-pixel bits), held in an i64 so
/// that edge functions of two differences multiply without overflow.
///
/// # Guarantees
/// Values made by [`snap`] lie within ±[`LIMIT`], so a difference fits in 31 bits, a product of
/// two differences in 62 bits, and an edge function (a difference of two such products) in i64.
pub type Fx8 = i64;

/// The largest snapped magnitude, 2²⁹ units (2²¹ pixels): the guard band keeps every
/// vertex inside it (see `clip`).
pub const LIMIT: Fx8 = 1 << 29;

/// The guard band, in pixels beyond the viewport on each side, that clipping keeps vertices
/// within; with a viewport of at most 16384 pixels a side every vertex stays inside [`LIMIT`].
pub const GUARD_PX: f64 = (1u64 << 20) as f64;

/// Snaps a pixel coordinate to the nearest 1/256 pixel (ties away from zero), clamped to
/// ±[`LIMIT`]. The one place a float becomes a fixed-point coordinate.
#[inline]
pub fn snap(px: f64) -> Fx8 {
    // Clamped first (LIMIT is whole, so this equals clamping the rounded value); NaN passes
    // the clamp and becomes 0, though clipping has already removed it.
    let v = (px * ONE as f64).clamp(-(LIMIT as f64), LIMIT as f64);
    // `f64::round` without its library call (the baseline x86-64 has no rounding
    // instruction): truncate, then step away from zero where the exact remainder is ≥ ½.
    let a = v.abs();
    let t = a as i64;
    let r = t + i64::from(a - t as f64 >= 0.5);
    if v < 0.0 {
        -r
    } else {
        r
    }
}

/// The pixel coordinate of a snapped value.
#[inline]
pub fn to_px(v: Fx8) -> f64 {
    v as f64 / ONE as f64
}

/// The snapped coordinate of the centre of pixel column (or row) `i`.
#[inline]
pub fn centre(i: i64) -> Fx8 {
    i * ONE + HALF
}

/// The first pixel index whose centre is at or after `v`.
#[inline]
pub fn first_centre_at_or_after(v: Fx8) -> i64 {
    (v - HALF).div_euclid(ONE) + i64::from((v - HALF).rem_euclid(ONE) != 0)
}

/// The last pixel index whose centre is at or before `v`.
#[inline]
pub fn last_centre_at_or_before(v: Fx8) -> i64 {
    (v - HALF).div_euclid(ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_round_trip() {
        for i in -5..5 {
            assert_eq!(snap(i as f64 + 0.5), centre(i));
            assert_eq!(first_centre_at_or_after(centre(i)), i);
            assert_eq!(last_centre_at_or_before(centre(i)), i);
            assert_eq!(first_centre_at_or_after(centre(i) + 1), i + 1);
            assert_eq!(last_centre_at_or_before(centre(i) - 1), i - 1);
        }
        assert_eq!(snap(1e30), LIMIT);
        assert_eq!(snap(-1e30), -LIMIT);
        assert_eq!(snap(f64::NEG_INFINITY), -LIMIT);
        // Exactly f64::round (half away from zero), also just below a half.
        let below_half = 0.5 - f64::EPSILON / 4.0;
        for px in [
            0.0,
            -0.0,
            1.0 / 512.0,
            -1.0 / 512.0,
            3.0 / 512.0,
            -3.0 / 512.0,
            below_half / 256.0,
            -below_half / 256.0,
            1234.567,
            -98765.4321,
            2.0e6 + 1.5 / 256.0,
        ] {
            let want = (px * ONE as f64)
                .round()
                .clamp(-(LIMIT as f64), LIMIT as f64) as Fx8;
            assert_eq!(snap(px), want, "{px}");
        }
        assert_eq!(snap(f64::NAN), 0);
        assert_eq!(to_px(snap(3.25)), 3.25);
    }
}
