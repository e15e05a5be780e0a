//! Colour: sRGB ↔ linear light, and the perceptual colormap of the thickness mode.
//!
//! All compositing happens in linear light (f32/f64 in [0, 1]); only the final image and the
//! 2-D legend are sRGB.

use bytemuck::cast;
use wide::{f32x4, u32x4, CmpGt, CmpLt};

use crate::style::Rgb;

/// Linear light of an sRGB channel (IEC 61966-2-1).
#[inline]
pub fn srgb_to_linear(c: u8) -> f64 {
    decode(c as f64 / 255.0)
}

/// Linear light of an sRGB value in [0, 1].
fn decode(s: f64) -> f64 {
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB channel of linear light, clamped to [0, 1] and rounded; NaN becomes 0.
#[inline]
pub fn linear_to_srgb(l: f64) -> u8 {
    let l = if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) };
    let c = if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

/// Linear light of an sRGB colour.
pub fn linear(c: Rgb) -> [f64; 3] {
    c.0.map(srgb_to_linear)
}

/// A table from linear light (quantised to 1/4095) to sRGB, for the final pass.
pub struct SrgbEncoder {
    table: Box<[u8; SrgbEncoder::STEPS]>,
}

/// 1.5·2²³: a value in [0, 2²²) plus this is rounded to an integer, which is then the low bits
/// of the sum.
const SHIFT: f32 = 12_582_912.0;

impl SrgbEncoder {
    const STEPS: usize = 4096;

    pub fn new() -> Self {
        let mut table = Box::new([0u8; Self::STEPS]);
        for (i, t) in table.iter_mut().enumerate() {
            *t = linear_to_srgb(i as f64 / (Self::STEPS - 1) as f64);
        }
        SrgbEncoder { table }
    }

    /// The encoder, made once for the process (its 4096 steps cost a `powf` each, which a
    /// frame would otherwise pay on one core before its bands start).
    pub fn shared() -> &'static SrgbEncoder {
        static SHARED: std::sync::OnceLock<SrgbEncoder> = std::sync::OnceLock::new();
        SHARED.get_or_init(SrgbEncoder::new)
    }

    /// sRGB of linear light `l` (its nearest table step; at most one level off the exact
    /// conversion in the darkest shades). NaN and negatives give 0.
    #[inline]
    pub fn encode(&self, l: f32) -> u8 {
        // Clamped by comparisons, which NaN fails; then adding 1.5·2²³ rounds to the nearest
        // step and leaves it in the low bits (no float-to-int conversion and its fix-ups).
        let l = if l > 0.0 { l } else { 0.0 };
        let l = if l < 1.0 { l } else { 1.0 };
        let step = (l * (Self::STEPS - 1) as f32 + SHIFT).to_bits() & (Self::STEPS as u32 - 1);
        self.table[step as usize]
    }

    /// [`SrgbEncoder::encode`] of four lanes.
    #[inline]
    pub fn encode4(&self, l: f32x4) -> [u8; 4] {
        let l = l.cmp_gt(f32x4::ZERO).blend(l, f32x4::ZERO);
        let l = l.cmp_lt(f32x4::ONE).blend(l, f32x4::ONE);
        let bits = cast::<f32x4, u32x4>(l * (Self::STEPS - 1) as f32 + SHIFT);
        let step = bits & u32x4::splat(Self::STEPS as u32 - 1);
        step.to_array().map(|s| self.table[s as usize])
    }
}

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

/// Viridis (van der Walt & Smith, matplotlib), 33 evenly spaced sRGB samples.
const VIRIDIS: [[u8; 3]; 33] = [
    [68, 1, 84],
    [71, 13, 96],
    [72, 24, 106],
    [72, 35, 116],
    [71, 45, 123],
    [69, 55, 129],
    [66, 64, 134],
    [62, 73, 137],
    [59, 82, 139],
    [55, 91, 141],
    [51, 99, 141],
    [47, 107, 142],
    [44, 114, 142],
    [41, 122, 142],
    [38, 130, 142],
    [35, 137, 142],
    [33, 145, 140],
    [31, 152, 139],
    [31, 160, 136],
    [34, 167, 133],
    [40, 174, 128],
    [50, 182, 122],
    [63, 188, 115],
    [78, 195, 107],
    [94, 201, 98],
    [112, 207, 87],
    [132, 212, 75],
    [152, 216, 62],
    [173, 220, 48],
    [194, 223, 35],
    [216, 226, 25],
    [236, 229, 27],
    [253, 231, 37],
];

/// The viridis colour of `t` ∈ [0, 1] (clamped), in linear light; the samples are interpolated
/// in sRGB, as the map is defined there.
pub fn viridis(t: f64) -> [f64; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    [0, 1, 2].map(|k| decode((a[k] as f64 * (1.0 - f) + b[k] as f64 * f) / 255.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips() {
        for c in 0..=255u8 {
            assert_eq!(linear_to_srgb(srgb_to_linear(c)), c);
        }
        let e = SrgbEncoder::new();
        for c in 0..=255u8 {
            let got = e.encode(srgb_to_linear(c) as f32) as i32;
            assert!((got - c as i32).abs() <= 1, "{c} → {got}");
        }
        assert_eq!(e.encode(f32::NAN), 0);
        assert_eq!(e.encode(7.0), 255);
        assert_eq!(
            (
                e.encode(-1.0),
                e.encode(f32::NEG_INFINITY),
                e.encode(f32::INFINITY)
            ),
            (0, 0, 255)
        );
        let special = [
            f32::NAN,
            -0.0,
            0.0,
            1.0,
            1.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.5,
        ];
        let ls: Vec<f32> = special
            .into_iter()
            .chain((0..20_000).map(|i| i as f32 / 19_000.0))
            .collect();
        for four in ls.windows(4) {
            let lanes = e.encode4(f32x4::new(four.try_into().unwrap()));
            assert_eq!(lanes, [0, 1, 2, 3].map(|k| e.encode(four[k])), "{four:?}");
        }
    }

    #[test]
    fn viridis_runs_dark_to_light() {
        let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut last = -1.0;
        for i in 0..=100 {
            let l = lum(viridis(i as f64 / 100.0));
            assert!(l > last);
            last = l;
        }
        assert_eq!(viridis(2.0), viridis(1.0));
    }
}
