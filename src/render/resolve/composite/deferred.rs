//! Pixels whose light follows from their stretches' media alone, kept by the compositor as
//! records and made once their band is swept (`RaySink::end_band`).
//!
//! In a loop of their own, one pixel's light overlaps the next one's, which the sweep's work
//! and branches between them would not let it do; and four pixels at a time share each vector
//! operation. The light is bit for bit what the compositor's `Accumulator` gives the same
//! stretches.

use wide::{f32x4, CmpGt};

use super::Look;
use crate::render::resolve::optics::{attenuation4, Accumulator, MediumKey};

/// A pixel whose light is left for its band's end: its stretches front to back, each the
/// medium made ahead and its length (none if ≤ 0 or NaN).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Deferred<const N: usize> {
    /// The pixel in the band.
    pixel: u32,
    stretches: [(MediumKey, f32); N],
}

impl<const N: usize> Deferred<N> {
    pub fn new(pixel: u32, stretches: [(MediumKey, f32); N]) -> Self {
        Deferred { pixel, stretches }
    }
}

/// Writes the light of the `deferred` pixels into their band's RGBA `out`: for each, what
/// [`Accumulator::medium`] of its stretches in turn and then [`Accumulator::over`] the
/// background give.
pub(crate) fn composite_deferred<const N: usize>(
    look: &Look<'_>,
    deferred: &[Deferred<N>],
    out: &mut [u8],
) {
    let mut fours = deferred.chunks_exact(4);
    for four in &mut fours {
        let four: &[Deferred<N>; 4] = four.try_into().expect("chunks of four");
        for (d, rgba) in four.iter().zip(light_of_four(look, four)) {
            let p = 4 * d.pixel as usize;
            out[p..p + 4].copy_from_slice(&rgba);
        }
    }
    for d in fours.remainder() {
        let p = 4 * d.pixel as usize;
        out[p..p + 4].copy_from_slice(&light_of_one(look, d));
    }
}

/// The sRGB of one deferred pixel, as the compositor's accumulator makes it.
fn light_of_one<const N: usize>(look: &Look<'_>, d: &Deferred<N>) -> [u8; 4] {
    let mut acc = Accumulator::default();
    for &(key, length) in &d.stretches {
        if let Some((sigma, e)) = look.media.made(key) {
            acc.medium(sigma, e, length);
        }
    }
    look.encode_light(acc.over(look.background))
}

/// The sRGB of four deferred pixels, a lane each: [`light_of_one`]'s operations in the same
/// order, with selects for its early returns.
fn light_of_four<const N: usize>(look: &Look<'_>, d: &[Deferred<N>; 4]) -> [[u8; 4]; 4] {
    let mut color = [f32x4::ZERO; 3];
    let mut transmittance = f32x4::ONE;
    for k in 0..N {
        // Each pixel's medium as a vector (σ, e₀, e₁, e₂), transposed into a vector of σ and
        // one of each channel. Where nothing absorbs σ is 0, so x is 0: the lane keeps its light.
        let media = d.map(|d| f32x4::new(look.media.lanes(d.stretches[k].0)));
        let [sigma, e0, e1, e2] = f32x4::transpose(media);
        let x = sigma * f32x4::new(d.map(|d| d.stretches[k].1));
        // `Accumulator::medium` returns early where x ≤ 0 or NaN.
        let absorbs = x.cmp_gt(f32x4::ZERO);
        let (opacity, t) = attenuation4(x);
        for (c, e) in color.iter_mut().zip([e0, e1, e2]) {
            *c = absorbs.blend(*c + transmittance * e * opacity, *c);
        }
        transmittance = absorbs.blend(transmittance * t, transmittance);
    }
    let (e, bg) = (look.encoder, look.background);
    let r = e.encode4(color[0] + transmittance * bg[0]);
    let g = e.encode4(color[1] + transmittance * bg[1]);
    let b = e.encode4(color[2] + transmittance * bg[2]);
    [0, 1, 2, 3].map(|k| [r[k], g[k], b[k], 255])
}
