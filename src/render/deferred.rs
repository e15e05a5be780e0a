//! Pixels whose light follows from their stretches' media alone, kept by the compositor as
//! records and made once their band is swept (`RaySink::end_band`).
//!
//! In a loop of their own, one pixel's light overlaps the next one's, which the sweep's work
//! and branches between them would not let it do; and two pixels at a time share each vector
//! operation. The light is bit for bit what the compositor's `Accumulator` gives the same
//! stretches (two-sphere frame: 32.9 → 30.4 ms for the records, with the sRGB encoder's
//! rounding by addition; 30.2 → 28.9 ms for two at a time).

use wide::{f64x2, CmpGt};

use super::composite::Look;
use super::optics::{attenuation2, Accumulator, MediumKey};

/// A pixel whose light is left for its band's end: its stretches front to back, each the
/// medium made ahead and its length (none if ≤ 0 or NaN).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Deferred<const N: usize> {
    /// The pixel in the band.
    pixel: u32,
    stretches: [(MediumKey, f64); N],
}

impl<const N: usize> Deferred<N> {
    pub fn new(pixel: u32, stretches: [(MediumKey, f64); N]) -> Self {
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
    let mut pairs = deferred.chunks_exact(2);
    for pair in &mut pairs {
        for (d, rgba) in pair.iter().zip(light_of_two(look, &pair[0], &pair[1])) {
            let p = 4 * d.pixel as usize;
            out[p..p + 4].copy_from_slice(&rgba);
        }
    }
    for d in pairs.remainder() {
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

/// The sRGB of two deferred pixels, a lane each: [`light_of_one`]'s operations in the same
/// order, with selects for its early returns.
fn light_of_two<const N: usize>(look: &Look<'_>, a: &Deferred<N>, b: &Deferred<N>) -> [[u8; 4]; 2] {
    let mut color = [f64x2::ZERO; 3];
    let mut transmittance = f64x2::ONE;
    for k in 0..N {
        // No medium absorbs like one of no extinction: x = 0 leaves the light as it is.
        let medium = |d: &Deferred<N>| {
            let (key, length) = d.stretches[k];
            look.media
                .made(key)
                .map_or((0.0, [0.0; 3]), |(sigma, e)| (sigma * length, e))
        };
        let ((xa, ea), (xb, eb)) = (medium(a), medium(b));
        let x = f64x2::new([xa, xb]);
        // `Accumulator::medium` returns early where x ≤ 0 or NaN.
        let absorbs = x.cmp_gt(f64x2::ZERO);
        let (opacity, t) = attenuation2(x);
        for (ch, c) in color.iter_mut().enumerate() {
            let e = f64x2::new([ea[ch], eb[ch]]);
            *c = absorbs.blend(*c + transmittance * e * opacity, *c);
        }
        transmittance = absorbs.blend(transmittance * t, transmittance);
    }
    let (e, bg) = (&look.encoder, look.background);
    let r = e.encode2(color[0] + transmittance * bg[0]);
    let g = e.encode2(color[1] + transmittance * bg[1]);
    let b = e.encode2(color[2] + transmittance * bg[2]);
    [[r[0], g[0], b[0], 255], [r[1], g[1], b[1], 255]]
}
