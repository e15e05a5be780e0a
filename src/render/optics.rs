//! The optics of homogeneous media (DESIGN.md §7) and the overlap modes.
//!
//! Along a stretch of length L inside the set O of solids (after the mode), the Blinn–Kajiya
//! integral of a distant light of unit intensity has the closed form
//! `C += T·e·(1 − exp(−σL))`, `T ·= exp(−σL)`, with σ = τ Σ_{s∈O} D_s and the colour
//! e = Σ D_s c_s / Σ D_s (phase function, cos θ and constants folded into c). `1 − exp(−x)` is
//! computed by [`opacity`], as exact as `−expm1(−x)` for tiny σL. Everything is linear light.

use super::color::linear;
use crate::scene::{Group, Mode, Rgb, Scene};

/// Extinction per prism unit of a solid of density 1: a 0.1-thick solid lets through
/// e^(−0.6) ≈ 55 % of the light behind it and a 0.4-thick one 9 %, so the 0.1–0.5 thick
/// solids of a scene are clearly translucent and their thickness reads as opacity.
pub const TAU: f64 = 6.0;

/// The medium shown where pattern and samples overlap in the intersection mode.
pub const HIGHLIGHT_COLOR: Rgb = Rgb([0xc0, 0x26, 0xd3]);
/// Its density (relative, like [`crate::scene::SceneSolid::density`]).
pub const HIGHLIGHT_DENSITY: f64 = 4.0;
/// The factor on every other density in the intersection mode.
pub const DIMMED: f64 = 0.35;

/// A solid's medium: extinction per prism unit (τ · density · scale) and linear colour.
#[derive(Debug, Clone, Copy)]
struct Medium {
    sigma: f64,
    color: [f64; 3],
    group: Group,
}

/// The media of a scene's solids under a mode.
#[derive(Debug, Clone)]
pub struct Media {
    solids: Vec<Medium>,
    mode: Mode,
    /// Whether the scene has both a pattern and a samples group; if not, the intersection
    /// mode highlights where any two solids overlap.
    both_groups: bool,
    highlight: Medium,
    /// [`Media::medium`] of each solid alone, the common case.
    alone: Vec<Option<(f64, [f64; 3])>>,
    /// [`Media::medium`] of solids s < t together at `s · solids + t`, the next commonest
    /// (where a pattern and a sample solid overlap); empty past [`PAIRED_SOLIDS`] solids.
    pairs: Vec<Option<(f64, [f64; 3])>>,
}

/// Scenes of at most this many solids have the media of every pair made ahead.
const PAIRED_SOLIDS: usize = 16;

impl Media {
    pub fn new(scene: &Scene, mode: Mode, density_scale: f64) -> Media {
        let scale = if density_scale.is_finite() && density_scale > 0.0 {
            density_scale
        } else {
            1.0
        };
        let solids: Vec<Medium> = scene
            .solids
            .iter()
            .map(|s| Medium {
                sigma: TAU * s.density.max(0.0) * scale,
                color: linear(s.color),
                group: s.group,
            })
            .collect();
        let visible = |g: Group| scene.solids.iter().any(|s| s.visible && s.group == g);
        let mut media = Media {
            solids,
            mode,
            both_groups: visible(Group::Pattern) && visible(Group::Samples),
            highlight: Medium {
                sigma: TAU * HIGHLIGHT_DENSITY * scale,
                color: linear(HIGHLIGHT_COLOR),
                group: Group::Pattern,
            },
            alone: Vec::new(),
            pairs: Vec::new(),
        };
        let n = media.solids.len() as u32;
        media.alone = (0..n).map(|s| media.mix(&[s])).collect();
        if n as usize <= PAIRED_SOLIDS {
            media.pairs = (0..n * n)
                .map(|k| {
                    let (s, t) = (k / n, k % n);
                    (s < t).then(|| media.mix(&[s, t])).flatten()
                })
                .collect();
        }
        media
    }

    /// Whether the solids `inside` overlap in the sense of the modes: pattern and samples
    /// together (or, in a scene with one group, any two solids).
    pub fn overlap(&self, inside: &[u32]) -> bool {
        if !self.both_groups {
            return inside.len() >= 2;
        }
        let has = |g: Group| inside.iter().any(|&s| self.solids[s as usize].group == g);
        has(Group::Pattern) && has(Group::Samples)
    }

    /// Extinction σ (per prism unit) and colour e of a stretch inside `inside`, after the mode;
    /// `None` where nothing absorbs (no density).
    #[inline]
    pub fn medium(&self, inside: &[u32]) -> Option<(f64, [f64; 3])> {
        match inside {
            [s] => self.alone.get(*s as usize).copied().flatten(),
            [s, t] if !self.pairs.is_empty() => {
                let k = *s as usize * self.solids.len() + *t as usize;
                self.pairs.get(k).copied().flatten()
            }
            _ => self.mix(inside),
        }
    }

    fn mix(&self, inside: &[u32]) -> Option<(f64, [f64; 3])> {
        let overlap = self.overlap(inside);
        let (keep, factor): (Option<Group>, f64) = match self.mode {
            Mode::Physical | Mode::Thickness => (None, 1.0),
            Mode::PatternFirst if overlap && self.both_groups => (Some(Group::Pattern), 1.0),
            Mode::SamplesFirst if overlap && self.both_groups => (Some(Group::Samples), 1.0),
            Mode::PatternFirst | Mode::SamplesFirst => (None, 1.0),
            Mode::Intersection if overlap => {
                return Some((self.highlight.sigma, self.highlight.color));
            }
            Mode::Intersection => (None, DIMMED),
        };
        let (mut sigma, mut color) = (0.0, [0.0; 3]);
        for &s in inside {
            let m = &self.solids[s as usize];
            if keep.is_some_and(|g| g != m.group) {
                continue;
            }
            sigma += m.sigma;
            for (c, &mc) in color.iter_mut().zip(&m.color) {
                *c += m.sigma * mc;
            }
        }
        (sigma > 0.0).then(|| (sigma * factor, color.map(|c| c / sigma)))
    }
}

/// `1 − e^(−x)` for `x > 0` to a relative error below 2e-13.
///
/// `−expm1(−x)` is as exact, but libm's expm1 is several times slower than exp, and a frame
/// calls this once for every stretch of every ray. Below 1e-3 a Taylor polynomial (its first
/// omitted term is x⁴/120 < 1e-14 relative) keeps every digit that `1 − exp` would cancel; above
/// it the cancellation costs at most 1e3 ulp of 1, under 2e-13 relative.
#[inline]
pub fn opacity(x: f64) -> f64 {
    if x < 1e-3 {
        x * (1.0 - x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0)))
    } else {
        1.0 - (-x).exp()
    }
}

/// Light gathered front to back along one ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulator {
    /// Colour gathered so far (linear).
    pub color: [f64; 3],
    /// Transmittance of everything in front.
    pub transmittance: f64,
}

impl Default for Accumulator {
    fn default() -> Self {
        Accumulator {
            color: [0.0; 3],
            transmittance: 1.0,
        }
    }
}

impl Accumulator {
    /// A stretch of `length` in a medium of extinction `sigma` and colour `e`.
    #[inline]
    pub fn medium(&mut self, sigma: f64, e: [f64; 3], length: f64) {
        let x = sigma * length;
        // Nothing to absorb (also a NaN, which must not poison the pixel silently).
        if x.is_nan() || x <= 0.0 {
            return;
        }
        let opacity = opacity(x);
        for (c, &e) in self.color.iter_mut().zip(&e) {
            *c += self.transmittance * e * opacity;
        }
        // e^(−x) = 1 − opacity: one transcendental a stretch.
        self.transmittance *= 1.0 - opacity;
    }

    /// A thin layer of premultiplied colour `c` and coverage `alpha` (an overlay stroke).
    #[inline]
    pub fn layer(&mut self, c: [f64; 3], alpha: f64) {
        self.reflect(c);
        self.transmittance *= 1.0 - alpha.clamp(0.0, 1.0);
    }

    /// Light reflected at a surface (a highlight), seen through what is in front.
    #[inline]
    pub fn reflect(&mut self, c: [f64; 3]) {
        for (s, &c) in self.color.iter_mut().zip(&c) {
            *s += self.transmittance * c;
        }
    }

    /// The final colour over `background`.
    pub fn over(self, background: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| self.color[k] + self.transmittance * background[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn media_of_pairs_made_ahead_are_the_mixed_ones() {
        use crate::scene::{SceneSolid, SolidKind};
        use crate::solid::{shapes::icosphere, MeshSolid};
        use glam::DVec3;
        use std::sync::Arc;
        let solid = |kind, k: u32| {
            let mesh = icosphere(1, DVec3::splat(0.3 + 0.1 * f64::from(k)), 0.1);
            let mut s = SceneSolid::new("s", kind, Arc::new(MeshSolid::new(mesh).unwrap()));
            s.density = 0.5 + f64::from(k);
            s
        };
        let scene = Scene {
            solids: vec![
                solid(SolidKind::Pattern, 0),
                solid(SolidKind::Samples, 1),
                solid(SolidKind::Samples, 2),
            ],
            ..Scene::default()
        };
        for mode in [
            Mode::Physical,
            Mode::PatternFirst,
            Mode::SamplesFirst,
            Mode::Intersection,
            Mode::Thickness,
        ] {
            let media = Media::new(&scene, mode, 1.3);
            for (s, t) in [(0, 1), (0, 2), (1, 2)] {
                assert_eq!(
                    media.medium(&[s, t]),
                    media.mix(&[s, t]),
                    "{mode:?} {s} {t}"
                );
                assert!(media.medium(&[s, t]).is_some());
            }
        }
    }

    #[test]
    fn opacity_agrees_with_expm1() {
        let mut x: f64 = 1e-300;
        while x < 800.0 {
            for k in [0.9, 0.99, 1.0, 1.01, 1.1] {
                let x = x * k;
                let exact = -(-x).exp_m1();
                let rel = (opacity(x) - exact).abs() / exact;
                assert!(rel < 2e-13, "x {x:e}: {} vs {exact} ({rel:e})", opacity(x));
            }
            x *= 1.7;
        }
        assert_eq!(opacity(f64::INFINITY), 1.0);
    }

    #[test]
    fn tiny_optical_depth_is_exact() {
        let mut a = Accumulator::default();
        a.medium(1e-3, [1.0, 0.5, 0.0], 1e-12);
        // 1 − e^(−1e-15) computed as 1 − exp would lose every digit; expm1 keeps them.
        assert!((a.color[0] / 1e-15 - 1.0).abs() < 1e-12, "{:?}", a.color);
        assert!((a.color[1] / 0.5e-15 - 1.0).abs() < 1e-12);
        assert!(a.transmittance < 1.0 && a.transmittance > 1.0 - 2e-15);
    }

    #[test]
    fn huge_optical_depth_is_opaque_and_finite() {
        let mut a = Accumulator::default();
        a.medium(1e300, [0.2, 0.4, 0.6], 1e10);
        assert_eq!(a.transmittance, 0.0);
        assert_eq!(a.color, [0.2, 0.4, 0.6]);
        a.medium(4.0, [1.0; 3], 1.0);
        assert_eq!(a.over([1.0; 3]), [0.2, 0.4, 0.6]);
    }

    #[test]
    fn zero_thickness_changes_nothing() {
        let mut a = Accumulator::default();
        a.medium(4.0, [1.0; 3], 0.0);
        a.medium(0.0, [1.0; 3], 3.0);
        assert_eq!(a, Accumulator::default());
        assert_eq!(a.over([0.3; 3]), [0.3; 3]);
    }

    #[test]
    fn two_stretches_equal_one() {
        // Homogeneous media compose: L = a + b in one stretch or two gives the same light.
        let (mut one, mut two) = (Accumulator::default(), Accumulator::default());
        one.medium(3.0, [0.9, 0.1, 0.2], 0.7);
        two.medium(3.0, [0.9, 0.1, 0.2], 0.3);
        two.medium(3.0, [0.9, 0.1, 0.2], 0.4);
        for k in 0..3 {
            assert!((one.color[k] - two.color[k]).abs() < 1e-15);
        }
        assert!((one.transmittance - two.transmittance).abs() < 1e-15);
    }
}
