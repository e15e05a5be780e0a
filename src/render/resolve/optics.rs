//! The optics of homogeneous media (DESIGN.md §7) and the overlap modes.
//!
//! Along a stretch of length L inside the set O of solids (after the mode), the Blinn–Kajiya
//! integral of a distant light of unit intensity has the closed form
//! `C += T·e·(1 − exp(−σL))`, `T ·= exp(−σL)`, with σ = τ Σ_{s∈O} D_s and the colour
//! e = Σ D_s c_s / Σ D_s (phase function, cos θ and constants folded into c). `1 − exp(−x)` is
//! computed by [`attenuation`], without the cancellation of `1 − exp(−x)` for tiny σL.
//! Everything is linear light, in f32: the frame is 8-bit sRGB (f32's 2⁻²⁴ is far below its
//! steps), and four lanes of f32 make twice the light per instruction that two of f64 do.
//! The media are mixed in f64 and rounded once.

use super::color::linear;
use super::decay::{decay, decay4};
use crate::render::mode::Mode;
use crate::scene::Scene;
use crate::style::{Group, HIGHLIGHT_COLOR};
use wide::{f32x4, CmpLt};

/// The optical depth τ·D·L̄ of every solid's mean chord L̄ (Cauchy's 4V/S, see
/// [`crate::solid::chord`]) at density factor 1: each solid's extinction is this over its own
/// mean chord (a sample solid of several pieces: each piece over its own, see
/// [`Media::of_sources`]), so a small or thin solid shows as clearly as a large one. A typical ray through
/// a solid alone lets through e^(−1.5) ≈ 22 % of the light behind it: the solid reads
/// clearly against the background and stays translucent where two overlap or one lies behind
/// another. Chosen by looking at the demo, the Norilsk example and a small real scene.
pub const MEAN_CHORD_DEPTH: f64 = 1.5;

/// The mean chord (prism units) assumed for a solid whose coarsest mesh encloses nothing.
const FALLBACK_MEAN_CHORD: f64 = 0.1;

/// The medium shown where pattern and samples overlap in the intersection mode: its
/// extinction is this many times the sum of the overlapping solids' own.
pub const HIGHLIGHT_GAIN: f64 = 2.0;
/// The factor on the extinction of what a mode shows as context: the other group in the
/// pattern-first and samples-first modes (outside the overlap; inside it, the other group has
/// no medium), and every solid outside the overlap in the intersection mode.
pub const CONTEXT: f64 = 0.35;

/// A solid's medium: extinction per prism unit ([`MEAN_CHORD_DEPTH`] / L̄ · density · scale)
/// and linear colour.
#[derive(Debug, Clone, Copy)]
struct Medium {
    sigma: f64,
    color: [f64; 3],
    group: Group,
    /// The scene solid it is (or is a piece of).
    solid: u32,
}

/// What a medium is made for: a scene solid, or one piece of it with the piece's own mean
/// chord (prism units, of what is drawn; `None`: the solid's,
/// [`crate::scene::SceneSolid::mean_chord`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MediumSource {
    pub solid: u32,
    pub mean_chord: Option<f64>,
}

/// The media of a scene's solids under a mode.
#[derive(Debug, Clone)]
pub struct Media {
    solids: Vec<Medium>,
    mode: Mode,
    /// Whether the scene has both a pattern and a samples group; if not, the intersection
    /// mode highlights where any two solids overlap.
    both_groups: bool,
    /// The highlight's linear colour.
    highlight: [f64; 3],
    /// [`Media::medium`] made ahead, by [`MediumKey`], as (σ, e) lanes (all 0 where nothing
    /// absorbs): nothing at all, each solid alone (the common case) and, for scenes of at
    /// most [`PAIRED_SOLIDS`] solids, every pair s < t (where a pattern and a sample solid
    /// overlap, the next commonest).
    made: Vec<[f32; 4]>,
}

/// Scenes of at most this many solids have the media of every pair made ahead.
const PAIRED_SOLIDS: usize = 16;

/// Where [`Media`] keeps a medium it made ahead: 0 for nothing, 1 + s for solid s alone,
/// 1 + n + s·n + t for solids s < t of a scene of n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MediumKey(u32);

impl Media {
    /// The media of `scene`'s solids under `mode`, every density multiplied by
    /// `density_scale` (a non-positive or non-finite scale counts as 1). Hidden solids get no
    /// medium (their mean chords are not measured).
    pub fn new(scene: &Scene, mode: Mode, density_scale: f64) -> Media {
        let sources: Vec<MediumSource> = (0..scene.solids.len() as u32)
            .map(|solid| MediumSource {
                solid,
                mean_chord: None,
            })
            .collect();
        Media::of_sources(scene, &sources, mode, density_scale)
    }

    /// The media of `sources` (medium k is `sources[k]`'s, each a solid of `scene` or a piece
    /// of one), as [`Media::new`] makes them: a source's extinction comes from its own mean
    /// chord where it has one, from its solid's otherwise.
    pub fn of_sources(
        scene: &Scene,
        sources: &[MediumSource],
        mode: Mode,
        density_scale: f64,
    ) -> Media {
        let scale = if density_scale.is_finite() && density_scale > 0.0 {
            density_scale
        } else {
            1.0
        };
        let clipped = scene.clip.is_some();
        let solids: Vec<Medium> = sources
            .iter()
            .map(|source| {
                let s = &scene.solids[source.solid as usize];
                Medium {
                    sigma: if s.visible {
                        let chord = source
                            .mean_chord
                            .or_else(|| s.mean_chord(clipped))
                            .unwrap_or(FALLBACK_MEAN_CHORD);
                        MEAN_CHORD_DEPTH / chord * s.density.max(0.0) * scale
                    } else {
                        0.0
                    },
                    color: linear(s.color),
                    group: s.group,
                    solid: source.solid,
                }
            })
            .collect();
        let visible = |g: Group| scene.solids.iter().any(|s| s.visible && s.group == g);
        let mut media = Media {
            solids,
            mode,
            both_groups: visible(Group::Pattern) && visible(Group::Samples),
            highlight: linear(HIGHLIGHT_COLOR),
            made: Vec::new(),
        };
        let n = media.solids.len() as u32;
        let lanes = |m: Option<(f32, [f32; 3])>| m.map_or([0.0; 4], |(s, e)| [s, e[0], e[1], e[2]]);
        let mut made = vec![lanes(None)];
        made.extend((0..n).map(|s| lanes(media.mix(&[s]))));
        if media.paired() {
            made.extend((0..n * n).map(|k| {
                let (s, t) = (k / n, k % n);
                lanes((s < t).then(|| media.mix(&[s, t])).flatten())
            }));
        }
        media.made = made;
        media
    }

    /// Whether the solids `inside` overlap in the sense of the modes: pattern and samples
    /// together (or, in a scene with one group, any two solids).
    pub fn overlap(&self, inside: &[u32]) -> bool {
        if !self.both_groups {
            // Two solids, not two pieces of one.
            let solid = |s: u32| self.solids[s as usize].solid;
            return inside.iter().any(|&s| solid(s) != solid(inside[0]));
        }
        let has = |g: Group| inside.iter().any(|&s| self.solids[s as usize].group == g);
        has(Group::Pattern) && has(Group::Samples)
    }

    /// Extinction σ (per prism unit) and colour e of a stretch inside `inside`, after the mode;
    /// `None` where nothing absorbs (no density).
    #[inline]
    pub fn medium(&self, inside: &[u32]) -> Option<(f32, [f32; 3])> {
        match self.key(inside) {
            Some(key) => self.made(key),
            None => self.mix(inside),
        }
    }

    /// The key of the medium of `inside` (increasing solids) if it was made ahead: no solid,
    /// one, or two of a scene of at most 16.
    #[inline]
    pub fn key(&self, inside: &[u32]) -> Option<MediumKey> {
        let n = self.solids.len() as u32;
        match *inside {
            [] => Some(MediumKey(0)),
            [s] => Some(self.alone(s)),
            [s, t] if self.paired() && s < t && t < n => Some(MediumKey(1 + n + s * n + t)),
            _ => None,
        }
    }

    /// The extinction (per prism unit) of a stretch inside `inside` as the physical mode mixes
    /// it, whatever the mode: the media add.
    pub fn extinction(&self, inside: &[u32]) -> f32 {
        let sigma: f64 = inside
            .iter()
            .filter_map(|&s| self.solids.get(s as usize))
            .map(|m| m.sigma)
            .sum();
        sigma as f32
    }

    /// Whether the media of every pair of solids were made ahead.
    fn paired(&self) -> bool {
        self.solids.len() <= PAIRED_SOLIDS
    }

    /// The key of solid `s` alone (past the scene's solids, of nothing: nothing absorbs there,
    /// as in a solid of no density).
    #[inline]
    pub fn alone(&self, s: u32) -> MediumKey {
        MediumKey(if (s as usize) < self.solids.len() {
            1 + s
        } else {
            0
        })
    }

    /// The medium made ahead under `key` (see [`Media::medium`]).
    #[inline]
    pub fn made(&self, key: MediumKey) -> Option<(f32, [f32; 3])> {
        let [sigma, e @ ..] = self.lanes(key);
        (sigma > 0.0).then_some((sigma, e))
    }

    /// [`Media::made`] as the lanes σ, e₀, e₁, e₂, all 0 where nothing absorbs: a stretch
    /// of no extinction leaves the light as it is.
    #[inline]
    pub fn lanes(&self, key: MediumKey) -> [f32; 4] {
        self.made.get(key.0 as usize).copied().unwrap_or([0.0; 4])
    }

    /// The medium of `inside`, mixed in f64 and rounded once.
    fn mix(&self, inside: &[u32]) -> Option<(f32, [f32; 3])> {
        let overlap = self.overlap(inside);
        // The factor on each group's extinction: (pattern, samples).
        let (pattern, samples) = match self.mode {
            Mode::Physical | Mode::Thickness => (1.0, 1.0),
            Mode::PatternFirst | Mode::SamplesFirst if !self.both_groups => (1.0, 1.0),
            Mode::PatternFirst if overlap => (1.0, 0.0),
            Mode::PatternFirst => (1.0, CONTEXT),
            Mode::SamplesFirst if overlap => (0.0, 1.0),
            Mode::SamplesFirst => (CONTEXT, 1.0),
            Mode::Intersection if overlap => {
                let sigma: f64 = inside.iter().map(|&s| self.solids[s as usize].sigma).sum();
                let sigma = (HIGHLIGHT_GAIN * sigma) as f32;
                return (sigma > 0.0).then(|| (sigma, self.highlight.map(|c| c as f32)));
            }
            Mode::Intersection => (CONTEXT, CONTEXT),
        };
        let (mut sigma, mut color) = (0.0, [0.0; 3]);
        for &s in inside {
            let m = &self.solids[s as usize];
            let sigma_s = m.sigma
                * match m.group {
                    Group::Pattern => pattern,
                    Group::Samples => samples,
                };
            sigma += sigma_s;
            for (c, &mc) in color.iter_mut().zip(&m.color) {
                *c += sigma_s * mc;
            }
        }
        let sigma32 = sigma as f32;
        (sigma32 > 0.0).then(|| (sigma32, color.map(|c| (c / sigma) as f32)))
    }
}

/// 1/k! for k = 2 to 4: the terms of `(1 − e^(−x))/x` after the first.
const SERIES: [f32; 3] = [1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0];

/// Below this optical depth the opacity comes from its Taylor polynomial.
const SMALL: f32 = 1.0 / 32.0;

/// Opacity `1 − e^(−x)` and transmittance `e^(−x)` of an optical depth `x > 0`, to relative
/// errors below 2e-5 and 4e-7 (NaN gives NaN); an 8-bit channel's step is 4e-3.
///
/// Below 1/32 a Taylor polynomial (its first omitted term is x⁵/120 < 1e-8 relative) keeps
/// every digit that `1 − e^(−x)` would cancel, as `−expm1(−x)` does; above it the
/// cancellation costs at most 32 times [`decay`]'s error. The transmittance is `decay`'s own,
/// not `1 − opacity`, which would lose its digits when it is small.
#[inline]
pub fn attenuation(x: f32) -> (f32, f32) {
    const C: [f32; 3] = SERIES;
    if x < SMALL {
        let opacity = x * (1.0 - x * (C[0] - x * (C[1] - x * C[2])));
        (opacity, 1.0 - opacity)
    } else {
        let transmittance = decay(x);
        (1.0 - transmittance, transmittance)
    }
}

/// [`attenuation`] of four lanes, bit for bit.
#[inline]
pub fn attenuation4(x: f32x4) -> (f32x4, f32x4) {
    const C: [f32; 3] = SERIES;
    let one = f32x4::ONE;
    let series = x * (one - x * (C[0] - x * (C[1] - x * C[2])));
    let transmittance = decay4(x);
    let small = x.cmp_lt(f32x4::splat(SMALL));
    (
        small.blend(series, one - transmittance),
        small.blend(one - series, transmittance),
    )
}

/// Light gathered front to back along one ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulator {
    /// Colour gathered so far (linear).
    pub color: [f32; 3],
    /// Transmittance of everything in front.
    pub transmittance: f32,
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
    pub fn medium(&mut self, sigma: f32, e: [f32; 3], length: f32) {
        let x = sigma * length;
        // Nothing to absorb (also a NaN, which must not poison the pixel silently).
        if x.is_nan() || x <= 0.0 {
            return;
        }
        let (opacity, transmittance) = attenuation(x);
        for (c, &e) in self.color.iter_mut().zip(&e) {
            *c += self.transmittance * e * opacity;
        }
        self.transmittance *= transmittance;
    }

    /// A thin layer of premultiplied colour `c` and coverage `alpha` (an overlay stroke).
    #[inline]
    pub fn layer(&mut self, c: [f32; 3], alpha: f32) {
        self.reflect(c);
        self.transmittance *= 1.0 - alpha.clamp(0.0, 1.0);
    }

    /// Light reflected at a surface (a highlight), seen through what is in front.
    #[inline]
    pub fn reflect(&mut self, c: [f32; 3]) {
        for (s, &c) in self.color.iter_mut().zip(&c) {
            *s += self.transmittance * c;
        }
    }

    /// The final colour over `background`.
    pub fn over(self, background: [f32; 3]) -> [f32; 3] {
        [0, 1, 2].map(|k| self.color[k] + self.transmittance * background[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn media_of_pairs_made_ahead_are_the_mixed_ones() {
        use crate::scene::SceneSolid;
        use crate::solid::SolidKind;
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
        for mode in Mode::ALL {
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
    fn densities_follow_the_chord_of_what_is_drawn() {
        use crate::scene::SceneSolid;
        use crate::solid::SolidKind;
        use crate::solid::{shapes::icosphere, MeshSolid};
        use glam::DVec3;
        use std::sync::Arc;
        // A ball halved by the face y = 0: clipped, its chord is a half ball's 8r/9; drawn
        // whole (`--no-clip`), a ball's 4r/3.
        let r = 0.1;
        let mesh = icosphere(4, DVec3::new(0.5, 0.0, 0.5), r);
        let solid = SceneSolid::new(
            "s",
            SolidKind::Pattern,
            Arc::new(MeshSolid::new(mesh).unwrap()),
        );
        let mut scene = Scene {
            solids: vec![solid],
            ..Scene::default()
        };
        let sigma = |scene: &Scene| Media::new(scene, Mode::Physical, 1.0).solids[0].sigma;
        let clipped = sigma(&scene);
        assert!((clipped * 8.0 * r / 9.0 / MEAN_CHORD_DEPTH - 1.0).abs() < 0.05);
        scene.clip = None;
        let whole = sigma(&scene);
        assert!((whole * 4.0 * r / 3.0 / MEAN_CHORD_DEPTH - 1.0).abs() < 0.05);
        // A piece's own chord, where a source has one, wins over its solid's.
        let piece = MediumSource {
            solid: 0,
            mean_chord: Some(0.01),
        };
        let media = Media::of_sources(&scene, &[piece], Mode::Physical, 1.0);
        assert!((media.solids[0].sigma * 0.01 / MEAN_CHORD_DEPTH - 1.0).abs() < 1e-12);
    }

    #[test]
    fn attenuation_agrees_with_expm1_and_exp() {
        let mut x: f32 = 1e-37;
        while x < 1e4 {
            for k in [0.9, 0.99, 1.0, 1.01, 1.1] {
                let x = x * k;
                let (opacity, transmittance) = attenuation(x);
                let exact = -(-f64::from(x)).exp_m1();
                let rel = (f64::from(opacity) - exact).abs() / exact;
                assert!(rel < 2e-5, "x {x:e}: {opacity} vs {exact} ({rel:e})");
                if x < 87.0 {
                    let exact = (-f64::from(x)).exp();
                    let rel = (f64::from(transmittance) - exact).abs() / exact;
                    assert!(rel < 4e-7, "x {x:e}: {transmittance} vs {exact} ({rel:e})");
                }
            }
            x *= 1.7;
        }
        assert_eq!(attenuation(f32::INFINITY), (1.0, 0.0));
        assert!(attenuation(f32::NAN).0.is_nan() && attenuation(f32::NAN).1.is_nan());
    }

    #[test]
    fn four_lanes_attenuate_as_one() {
        let special = [
            0.0,
            -0.0,
            -1.0,
            f32::NAN,
            f32::INFINITY,
            1e-37,
            SMALL * 0.999,
            SMALL,
            100.0,
        ];
        let xs: Vec<f32> = special
            .into_iter()
            .chain((0..3000).map(|i| i as f32 * 1e-5 * (i % 97) as f32))
            .collect();
        for four in xs.windows(4) {
            let (opacity, transmittance) = attenuation4(f32x4::new(four.try_into().unwrap()));
            for (k, &x) in four.iter().enumerate() {
                let (o, t) = attenuation(x);
                assert_eq!(opacity.to_array()[k].to_bits(), o.to_bits(), "{x}");
                assert_eq!(transmittance.to_array()[k].to_bits(), t.to_bits(), "{x}");
            }
        }
    }

    #[test]
    fn tiny_optical_depth_is_exact() {
        let mut a = Accumulator::default();
        a.medium(1e-3, [1.0, 0.5, 0.0], 1e-12);
        // 1 − e^(−1e-15) computed as 1 − exp would lose every digit; the series keeps them.
        assert!((a.color[0] / 1e-15 - 1.0).abs() < 1e-6, "{:?}", a.color);
        assert!((a.color[1] / 0.5e-15 - 1.0).abs() < 1e-6);
        assert!(a.transmittance <= 1.0 && a.transmittance > 1.0 - 1e-7);
    }

    #[test]
    fn huge_optical_depth_is_opaque_and_finite() {
        let mut a = Accumulator::default();
        a.medium(1e30, [0.2, 0.4, 0.6], 1e10);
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
            assert!((one.color[k] - two.color[k]).abs() < 1e-6);
        }
        assert!((one.transmittance - two.transmittance).abs() < 1e-6);
    }
}
