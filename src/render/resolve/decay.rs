//! e^(−x) in f32 without a libm call, one value or four lanes at a time (the frame's light: a
//! call would make a loop load its constants again, and libm has no four-lane `exp`).

use bytemuck::cast;
use wide::{f32x4, u32x4, CmpGt};

/// Table steps per octave.
const STEPS: usize = 32;

/// `2^(−j/STEPS)` for j in `0..STEPS`, rounded to f32: made at compile time in f64 from the
/// Taylor series of e^y (all terms positive, so nothing cancels) and a reciprocal.
const DECAY_STEPS: [f32; STEPS] = {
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
        table[j] = (1.0 / sum) as f32;
        j += 1;
    }
    table
};

const STEP: f64 = std::f64::consts::LN_2 / STEPS as f64;
// ln 2 / STEPS in two parts: the high one has 12 significant bits, so k times it is exact for
// any k below 2¹² (x ≤ 87 gives k ≤ 4017).
const STEP_HI: f32 = f32::from_bits((STEP as f32).to_bits() & 0xffff_f000);
const STEP_LO: f32 = (STEP - STEP_HI as f64) as f32;
const PER_STEP: f32 = (1.0 / STEP) as f32;
/// Adding 1.5·2²³ rounds to an integer, which is then the low bits of the sum.
const SHIFT: f32 = 12_582_912.0;
/// Past this, e^(−x) < 2e-38 (about the least normal f32) and is taken as 0.
const LAST: f32 = 87.0;

/// `e^(−x)` for `x ≥ 0`, to a relative error below 4e-7 (a few f32 ulp; NaN gives NaN; past
/// 87, where the value is below 2e-38, 0).
///
/// x = (q·STEPS + j)·ln2/STEPS + r with |r| ≤ ln2/(2·STEPS), so e^(−x) is 2^(−q) (an
/// exponent), the table's step j and a degree-3 polynomial of r (its first omitted term is
/// r⁴/24 < 6e-10). This is libm's method, inlined.
#[inline]
pub fn decay(x: f32) -> f32 {
    let past = x > LAST;
    let x = if past { LAST } else { x };
    let shifted = x * PER_STEP + SHIFT;
    let k = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let kf = shifted - SHIFT;
    let r = (x - kf * STEP_HI) - kf * STEP_LO;
    let p = (1.0 - r) + (r * r) * (0.5 - r * (1.0 / 6.0));
    // 2^(−q) for q = k / STEPS ≤ 125: a normal number.
    let octave = f32::from_bits((127 - ((k / STEPS as u32) & 0x7f)) << 23);
    let value = octave * DECAY_STEPS[k as usize % STEPS] * p;
    if past {
        0.0
    } else {
        value
    }
}

/// [`decay`] of four lanes, bit for bit (the same operations in the same order).
#[inline]
pub fn decay4(x: f32x4) -> f32x4 {
    let past = x.cmp_gt(f32x4::splat(LAST));
    let x = past.blend(f32x4::splat(LAST), x);
    let shifted = x * PER_STEP + SHIFT;
    let k = cast::<f32x4, u32x4>(shifted) - u32x4::splat(SHIFT.to_bits());
    let kf = shifted - SHIFT;
    let r = (x - kf * STEP_HI) - kf * STEP_LO;
    let p = (1.0 - r) + (r * r) * (0.5 - r * (1.0 / 6.0));
    let octave = (u32x4::splat(127) - ((k >> STEPS.trailing_zeros()) & u32x4::splat(0x7f))) << 23;
    let k = k.to_array();
    let step = f32x4::new(k.map(|k| DECAY_STEPS[k as usize % STEPS]));
    let value = cast::<u32x4, f32x4>(octave) * step * p;
    past.blend(f32x4::ZERO, value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_is_exp_to_a_few_ulp() {
        for (j, &step) in DECAY_STEPS.iter().enumerate() {
            let exact = (-(j as f64) / STEPS as f64).exp2();
            assert!(
                (f64::from(step) - exact).abs() <= f64::from(f32::EPSILON) * exact,
                "{j}: {step} {exact}"
            );
        }
        let mut worst = 0f64;
        for i in 0..395_000 {
            // Dense over the range a frame meets, and across every table step and octave.
            let x = i as f32 * 2.2e-4 + (i % 7) as f32 * 1e-9;
            let exact = (-f64::from(x)).exp();
            worst = worst.max((f64::from(decay(x)) - exact).abs() / exact);
        }
        assert!(worst < 4e-7, "{worst:e}");
        assert_eq!(decay(0.0), 1.0);
        assert!(decay(f32::NAN).is_nan());
        assert_eq!(decay(f32::INFINITY), 0.0);
        assert_eq!(decay(87.5), 0.0);
        let last = f64::from(decay(87.0));
        assert!((last - (-87f64).exp()).abs() < 4e-7 * last, "{last:e}");
    }

    #[test]
    fn four_lanes_decay_as_one() {
        let special = [0.0, -0.0, 1e-30, 1e-3, 0.5, 1.0, 86.9, 87.0, 87.5, 1e10];
        let more = [f32::INFINITY, f32::NAN, -1.0, 0.3e-2, 37.1, 200.0];
        let xs: Vec<f32> = special
            .iter()
            .chain(&more)
            .copied()
            .chain((0..5000).map(|i| i as f32 * 0.0137))
            .collect();
        for four in xs.windows(4) {
            let lanes = decay4(f32x4::new(four.try_into().unwrap())).to_array();
            for (got, &x) in lanes.iter().zip(four) {
                assert_eq!(got.to_bits(), decay(x).to_bits(), "{x}");
            }
        }
    }
}
