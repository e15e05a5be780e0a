//! e^(−x) without a libm call, one value or two lanes at a time (the frame's light: a call
//! would make a loop load its constants again, and libm has no two-lane `exp`).

use bytemuck::cast;
use wide::{f64x2, u64x2, CmpGt};

/// Table steps per octave.
const STEPS: usize = 128;

/// `2^(−j/STEPS)` for j in `0..STEPS`, to a few ulp: made at compile time from the Taylor
/// series of e^y (all terms positive, so nothing cancels) and a reciprocal.
const DECAY_STEPS: [f64; STEPS] = {
    let mut table = [0.0; STEPS];
    let mut j = 0;
    while j < STEPS {
        let y = j as f64 * (std::f64::consts::LN_2 / STEPS as f64);
        let (mut term, mut sum, mut n) = (1.0, 1.0, 1.0);
        while n < 24.0 {
            term = term * y / n;
            sum += term;
            n += 1.0;
        }
        table[j] = 1.0 / sum;
        j += 1;
    }
    table
};

// ln 2 / STEPS in two parts (fdlibm's ln 2): the high one has 32 significant bits, so k times
// it is exact for any k below 2²¹ (x ≤ 708 gives k < 2¹⁸).
const STEP_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000) / STEPS as f64;
const STEP_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76) / STEPS as f64;
const PER_STEP: f64 = STEPS as f64 / std::f64::consts::LN_2;
/// Adding 1.5·2⁵² rounds to an integer, which is then the low bits of the sum.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// Past this, e^(−x) < 4e-308 and is taken as 0.
const LAST: f64 = 708.0;

/// `e^(−x)` for `x ≥ 0`, to a relative error below 1e-15 (NaN gives NaN; past 708, where
/// the value is below 4e-308, 0).
///
/// x = (q·STEPS + j)·ln2/STEPS + r with |r| ≤ ln2/(2·STEPS), so e^(−x) is 2^(−q) (an
/// exponent), the table's step j and a degree-5 polynomial of r (its first omitted term is
/// r⁶/720 < 1e-18). This is libm's method inlined: no call, after which a loop's constants
/// would have to be loaded again (two-sphere frame: −0.2 ms).
#[inline]
pub fn decay(x: f64) -> f64 {
    let past = x > LAST;
    let x = if past { LAST } else { x };
    let shifted = x * PER_STEP + SHIFT;
    let k = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let kf = shifted - SHIFT;
    let r = (x - kf * STEP_HI) - kf * STEP_LO;
    let r2 = r * r;
    let p = (1.0 - r) + r2 * ((0.5 - r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 - r * (1.0 / 120.0)));
    // 2^(−q) for q = k / STEPS ≤ 1021: a normal number.
    let octave = f64::from_bits((1023 - ((k / STEPS as u64) & 0x3ff)) << 52);
    let value = octave * DECAY_STEPS[k as usize % STEPS] * p;
    if past {
        0.0
    } else {
        value
    }
}

/// [`decay`] of both lanes, bit for bit (the same operations in the same order).
#[inline]
pub fn decay2(x: f64x2) -> f64x2 {
    let past = x.cmp_gt(f64x2::splat(LAST));
    let x = past.blend(f64x2::splat(LAST), x);
    let shifted = x * PER_STEP + SHIFT;
    let k = cast::<f64x2, u64x2>(shifted) - u64x2::splat(SHIFT.to_bits());
    let kf = shifted - SHIFT;
    let r = (x - kf * STEP_HI) - kf * STEP_LO;
    let r2 = r * r;
    let p = (1.0 - r) + r2 * ((0.5 - r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 - r * (1.0 / 120.0)));
    let octave = (u64x2::splat(1023) - ((k >> STEPS.trailing_zeros()) & u64x2::splat(0x3ff))) << 52;
    let [ka, kb] = k.to_array();
    let step = f64x2::new([
        DECAY_STEPS[ka as usize % STEPS],
        DECAY_STEPS[kb as usize % STEPS],
    ]);
    let value = cast::<u64x2, f64x2>(octave) * step * p;
    past.blend(f64x2::ZERO, value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_is_exp_to_an_ulp_or_so() {
        for (j, &step) in DECAY_STEPS.iter().enumerate() {
            let exact = (-(j as f64) / STEPS as f64).exp2();
            assert!(
                (step - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{j}: {step} {exact}"
            );
        }
        let mut worst = 0f64;
        for i in 0..200_000 {
            // Dense over the range a frame meets, and across every table step and octave.
            let x = f64::from(i) * 3.5e-4 + f64::from(i % 7) * 1e-9;
            let exact = (-x).exp();
            worst = worst.max((decay(x) - exact).abs() / exact);
        }
        assert!(worst < 1e-15, "{worst:e}");
        assert_eq!(decay(0.0), 1.0);
        assert!(decay(f64::NAN).is_nan());
        assert_eq!(decay(f64::INFINITY), 0.0);
        assert_eq!(decay(708.5), 0.0);
        let last = decay(708.0);
        assert!((last - (-708f64).exp()).abs() < 1e-15 * last, "{last:e}");
    }

    #[test]
    fn two_lanes_decay_as_one() {
        let special = [0.0, -0.0, 1e-300, 1e-3, 0.5, 1.0, 707.9, 708.0, 708.5, 1e10];
        let more = [f64::INFINITY, f64::NAN, -1.0, 0.3e-2, 37.1, 200.0];
        let xs: Vec<f64> = special
            .iter()
            .chain(&more)
            .copied()
            .chain((0..5000).map(|i| f64::from(i) * 0.0137))
            .collect();
        for pair in xs.windows(2) {
            let two = decay2(f64x2::new([pair[0], pair[1]])).to_array();
            for (got, &x) in two.iter().zip(pair) {
                assert_eq!(got.to_bits(), decay(x).to_bits(), "{x}");
            }
        }
    }
}
