//! What is drawn besides the solids. The prism's edges are drawn *in* the scene: stamped into
//! a sparse layer with their distance along each pixel's ray, so the compositor lays them over
//! the media behind and under the media in front (DESIGN.md §7). Markers, labels and ticks
//! and the [`legend`] are drawn *over* the finished image ([`canvas`]), so the media never
//! tint them: a marker keeps its legend's colour exactly, and its depth shows in its size
//! ([`marks`]). Labels are placed so that none overlaps another ([`place`], [`axes`]).

pub mod axes;
pub mod canvas;
pub mod labels;
pub mod legend;
pub mod marks;
pub mod place;
pub mod text;

use glam::{DVec2, DVec3, DVec4};

use super::raster::clip::ClipSpace;
use super::resolve::color::linear;
use crate::composition::PRISM;
use crate::style::Rgb;

/// One pixel of the overlay: premultiplied linear colour, coverage, and where along the ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlaySample {
    /// Distance along the pixel's ray (prism units).
    pub distance: f32,
    pub color: [f32; 3],
    pub alpha: f32,
}

impl OverlaySample {
    /// This sample over `under` (this one is nearer).
    fn over(self, under: OverlaySample) -> OverlaySample {
        let k = 1.0 - self.alpha;
        OverlaySample {
            distance: self.distance,
            color: [0, 1, 2].map(|i| self.color[i] + k * under.color[i]),
            alpha: self.alpha + k * under.alpha,
        }
    }
}

/// The overlay of a view.
///
/// # Guarantees
/// `samples` is sorted by pixel index (row-major), one entry per touched pixel.
#[derive(Debug, Clone, Default)]
pub struct Overlay {
    pub samples: Vec<(u32, OverlaySample)>,
}

impl Overlay {
    /// The samples of pixels `first..end` (row-major indices).
    pub fn range(&self, first: u32, end: u32) -> &[(u32, OverlaySample)] {
        let a = self.samples.partition_point(|s| s.0 < first);
        let b = self.samples.partition_point(|s| s.0 < end);
        &self.samples[a..b]
    }
}

/// Colours of the overlay and the labels.
pub mod style {
    use crate::style::Rgb;
    pub const EDGE: Rgb = Rgb([0x33, 0x41, 0x55]);
    pub const LABEL: Rgb = Rgb([0x11, 0x18, 0x27]);
    pub const HALO: Rgb = Rgb([0xff, 0xff, 0xff]);
    /// Markers of samples not made into a solid of the scene.
    pub const UNCLASSIFIED: Rgb = Rgb([0x47, 0x55, 0x69]);
    /// Markers in the thickness mode, where no solid shows its colour.
    pub const NEUTRAL: Rgb = Rgb([0xff, 0xff, 0xff]);
}

/// Sizes scaled to the image: the reference is a 600-pixel-high image.
#[derive(Debug, Clone, Copy)]
pub struct Sizes {
    pub edge_width: f64,
    pub icon_radius: f64,
    pub label_px: f64,
}

impl Sizes {
    pub fn for_height(height: u32) -> Sizes {
        let s = height as f64 / 600.0;
        Sizes {
            edge_width: (1.6 * s).clamp(1.0, 6.0),
            icon_radius: (3.6 * s).clamp(1.5, 14.0),
            label_px: (15.0 * s).clamp(9.0, 40.0),
        }
    }
}

/// Stamps overlay elements for one camera.
pub struct Painter<'a> {
    clip: &'a ClipSpace,
    width: u32,
    height: u32,
    /// Every stamp (pixel, sample) in stamping order; [`Painter::finish`] merges each pixel's.
    stamps: Vec<(u32, OverlaySample)>,
}

impl<'a> Painter<'a> {
    pub fn new(clip: &'a ClipSpace, width: u32, height: u32) -> Self {
        Painter {
            clip,
            width,
            height,
            stamps: Vec::new(),
        }
    }

    /// The overlay: each pixel's stamps merged in stamping order, each new one over or under
    /// what is there by distance (a stable sort keeps the order within a pixel).
    pub fn finish(mut self) -> Overlay {
        self.stamps.sort_by_key(|s| s.0);
        let mut samples: Vec<(u32, OverlaySample)> = Vec::with_capacity(self.stamps.len());
        for (key, s) in self.stamps {
            match samples.last_mut() {
                Some((k, old)) if *k == key => {
                    *old = if old.distance < s.distance {
                        old.over(s)
                    } else {
                        s.over(*old)
                    };
                }
                _ => samples.push((key, s)),
            }
        }
        Overlay { samples }
    }

    /// Adds straight (not premultiplied) colour `rgb` with coverage `alpha` at pixel (x, y),
    /// `depth` along the view axis.
    fn stamp(&mut self, x: i64, y: i64, depth: f64, rgb: [f64; 3], alpha: f64) {
        if x < 0
            || y < 0
            || x >= self.width as i64
            || y >= self.height as i64
            || alpha.is_nan()
            || alpha <= 0.0
        {
            return;
        }
        let (x, y) = (x as u32, y as u32);
        let a = alpha.min(1.0);
        let s = OverlaySample {
            distance: (depth * self.clip.ray_factor(x, y)) as f32,
            color: rgb.map(|c| (c * a) as f32),
            alpha: a as f32,
        };
        self.stamps.push((y * self.width + x, s));
    }

    /// An anti-aliased segment between world points, `width` pixels wide, its depth
    /// interpolated perspective-correctly; clipped at the near plane.
    pub fn line(&mut self, a: DVec3, b: DVec3, width: f64, color: Rgb, alpha: f64) {
        let (mut ha, mut hb) = (self.clip.to_clip(a), self.clip.to_clip(b));
        let near = self.clip.near();
        if ha.z < near && hb.z < near {
            return;
        }
        let cut = |p: DVec4, q: DVec4| p + (q - p) * ((near - p.z) / (q.z - p.z));
        if ha.z < near {
            ha = cut(ha, hb);
        } else if hb.z < near {
            hb = cut(hb, ha);
        }
        let (pa, pb) = (
            ha.truncate().truncate() / ha.w,
            hb.truncate().truncate() / hb.w,
        );
        if !(pa.is_finite() && pb.is_finite()) {
            return;
        }
        // Interpolants affine on the screen: 1/W, and D/W (the depth is their ratio).
        let (ia, ib) = (1.0 / ha.w, 1.0 / hb.w);
        let (da, db) = (ha.z / ha.w, hb.z / hb.w);
        let half = 0.5 * width;
        let lo = pa.min(pb) - DVec2::splat(half + 1.0);
        let hi = pa.max(pb) + DVec2::splat(half + 1.0);
        let lo = lo.max(DVec2::ZERO);
        let hi = hi.min(DVec2::new(self.width as f64, self.height as f64));
        let d = pb - pa;
        let len2 = d.length_squared();
        let rgb = linear(color);
        // A centre within `half + 0.5` of the segment is within `reach` of a segment point
        // both across and along the row: only those columns of each row are visited.
        let reach = half + 1.0;
        for y in lo.y.floor() as i64..hi.y.ceil() as i64 {
            let cy = y as f64 + 0.5;
            let (t0, t1) = if d.y != 0.0 {
                let (ta, tb) = ((cy - reach - pa.y) / d.y, (cy + reach - pa.y) / d.y);
                (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
            } else if (cy - pa.y).abs() <= reach {
                (0.0, 1.0)
            } else {
                continue;
            };
            if t0 > t1 {
                continue;
            }
            let (xa, xb) = (pa.x + d.x * t0, pa.x + d.x * t1);
            let x_lo = (xa.min(xb) - reach).floor().max(lo.x.floor());
            let x_hi = (xa.max(xb) + reach).ceil().min(hi.x.ceil());
            for x in x_lo as i64..x_hi as i64 {
                let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let (t, dist) = canvas::closest_on_segment(c, pa, d, len2);
                let cover = (half + 0.5 - dist).clamp(0.0, 1.0);
                if cover > 0.0 {
                    let depth = (da + (db - da) * t) / (ia + (ib - ia) * t);
                    self.stamp(x, y, depth, rgb, alpha * cover);
                }
            }
        }
    }

    /// The prism's nine edges.
    pub fn prism(&mut self, sizes: Sizes) {
        for &(a, b) in &PRISM.edges {
            let (a, b) = (PRISM.corners[a].position, PRISM.corners[b].position);
            self.line(a, b, sizes.edge_width, style::EDGE, 0.9);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::OrbitView;

    #[test]
    fn edges_land_in_the_image_at_their_depth() {
        let cam = OrbitView::default().camera(320, 240);
        let clip = ClipSpace::new(&cam);
        let mut p = Painter::new(&clip, 320, 240);
        p.prism(Sizes::for_height(240));
        let o = p.finish();
        assert!(o.samples.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(o.samples.len() > 600, "{}", o.samples.len());
        // Every stamp lies between the nearest and farthest corner.
        let d: Vec<f64> = PRISM
            .corners
            .iter()
            .map(|c| (c.position - cam.eye).length())
            .collect();
        let (lo, hi) = (
            d.iter().cloned().fold(9e9, f64::min),
            d.iter().cloned().fold(0.0, f64::max),
        );
        for (_, s) in &o.samples {
            assert!(s.alpha > 0.0 && s.alpha <= 1.0);
            assert!(f64::from(s.distance) > lo * 0.95 && f64::from(s.distance) < hi * 1.05);
        }
    }
}
