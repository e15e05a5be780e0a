//! The overlay drawn *in* the scene: prism edges, corner labels and sample icons, each stamped
//! into a sparse layer with its distance along the pixel's ray, so the compositor lays it over
//! the media behind it and under the media in front (DESIGN.md §7). The [`legend`] is drawn
//! over the finished image instead; both write their labels with [`text`].

pub mod legend;
pub mod text;

use glam::{DVec2, DVec3, DVec4};

use super::raster::clip::ClipSpace;
use super::resolve::color::linear;
use crate::composition::PRISM;
use crate::scene::SampleMark;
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

/// Colours and sizes of the overlay.
pub mod style {
    use crate::style::Rgb;
    pub const EDGE: Rgb = Rgb([0x33, 0x41, 0x55]);
    pub const LABEL: Rgb = Rgb([0x11, 0x18, 0x27]);
    pub const HALO: Rgb = Rgb([0xff, 0xff, 0xff]);
    pub const INSIDE: Rgb = Rgb([0x15, 0x80, 0x3d]);
    pub const OUTSIDE: Rgb = Rgb([0xdc, 0x26, 0x26]);
    pub const UNCLASSIFIED: Rgb = Rgb([0x47, 0x55, 0x69]);
}

/// The colour of a sample icon: inside a pattern, outside, or not classified.
pub fn icon_color(inside: Option<bool>) -> Rgb {
    match inside {
        Some(true) => style::INSIDE,
        Some(false) => style::OUTSIDE,
        None => style::UNCLASSIFIED,
    }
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
            icon_radius: (3.2 * s).clamp(1.2, 12.0),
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

    /// Screen position (pixels) and view depth of a world point, if in front of the near plane.
    fn project(&self, p: DVec3) -> Option<(DVec2, f64)> {
        let h = self.clip.to_clip(p);
        (h.z > self.clip.near() && h.is_finite()).then(|| (DVec2::new(h.x / h.w, h.y / h.w), h.z))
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
                let t = if len2 > 0.0 {
                    ((c - pa).dot(d) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let dist = (pa + d * t - c).length();
                let cover = (half + 0.5 - dist).clamp(0.0, 1.0);
                if cover > 0.0 {
                    let depth = (da + (db - da) * t) / (ia + (ib - ia) * t);
                    self.stamp(x, y, depth, rgb, alpha * cover);
                }
            }
        }
    }

    /// A filled disc of `radius` pixels with a light rim, at a world point.
    pub fn disc(&mut self, p: DVec3, radius: f64, fill: Rgb) {
        let Some((c, depth)) = self.project(p) else {
            return;
        };
        let rim = (0.45 * radius).max(1.0);
        let outer = radius + rim;
        let (fill, halo) = (linear(fill), linear(style::HALO));
        for y in (c.y - outer - 1.0).floor() as i64..=(c.y + outer + 1.0).ceil() as i64 {
            for x in (c.x - outer - 1.0).floor() as i64..=(c.x + outer + 1.0).ceil() as i64 {
                let d = (DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - c).length();
                let inner = (radius + 0.5 - d).clamp(0.0, 1.0);
                let all = (outer + 0.5 - d).clamp(0.0, 1.0) * 0.9;
                if all > 0.0 {
                    // Fill over rim, premultiplied, then turned back to straight colour.
                    let alpha = inner + (1.0 - inner) * all;
                    let rgb =
                        [0, 1, 2].map(|k| (fill[k] * inner + halo[k] * (alpha - inner)) / alpha);
                    self.stamp(x, y, depth, rgb, alpha);
                }
            }
        }
    }

    /// Text at a world point, pushed `gap` pixels from it along the screen direction `away`
    /// (a unit vector), dark on a light halo.
    pub fn label(&mut self, anchor: DVec3, text: &str, px: f64, away: DVec2, gap: f64) {
        let Some((p, depth)) = self.project(anchor) else {
            return;
        };
        let e = text::measure(text, px);
        let h = e.ascent + e.descent;
        let reach = away.x.abs() * e.width * 0.5 + away.y.abs() * h * 0.5;
        let centre = p + away * (gap + reach);
        let (x0, base) = (centre.x - e.width * 0.5, centre.y - h * 0.5 + e.ascent);
        // Rasterize into a small grid first, so the halo is the dilated glyph coverage.
        let r = (px / 9.0).max(1.0).ceil() as i64;
        let (gx, gy) = (
            x0.floor() as i64 - r - 1,
            (base - e.ascent).floor() as i64 - r - 1,
        );
        let (gw, gh) = (
            e.width.ceil() as i64 + 2 * r + 4,
            h.ceil() as i64 + 2 * r + 4,
        );
        let mut ink = vec![0f32; (gw * gh) as usize];
        text::draw(text, px, x0, base, |x, y, c| {
            let (i, j) = (x - gx, y - gy);
            if (0..gw).contains(&i) && (0..gh).contains(&j) {
                let v = &mut ink[(j * gw + i) as usize];
                *v = (*v + c).min(1.0);
            }
        });
        let (fg, halo) = (linear(style::LABEL), linear(style::HALO));
        for j in 0..gh {
            for i in 0..gw {
                let mut glow = 0f32;
                for dj in -r..=r {
                    for di in -r..=r {
                        let (a, b) = (i + di, j + dj);
                        if (0..gw).contains(&a)
                            && (0..gh).contains(&b)
                            && di * di + dj * dj <= r * r + 1
                        {
                            glow = glow.max(ink[(b * gw + a) as usize]);
                        }
                    }
                }
                let c = ink[(j * gw + i) as usize] as f64;
                let g = glow as f64 * 0.85;
                let alpha = c + (1.0 - c) * g;
                if alpha > 0.0 {
                    let rgb = [0, 1, 2].map(|k| (fg[k] * c + halo[k] * (alpha - c)) / alpha);
                    self.stamp(gx + i, gy + j, depth, rgb, alpha);
                }
            }
        }
    }

    /// The prism's nine edges and, if `labels`, its six corner formulas.
    pub fn prism(&mut self, sizes: Sizes, labels: bool) {
        for &(a, b) in &PRISM.edges {
            let (a, b) = (PRISM.corners[a].position, PRISM.corners[b].position);
            self.line(a, b, sizes.edge_width, style::EDGE, 0.9);
        }
        if !labels {
            return;
        }
        let centre = self.project(PRISM.centre()).map(|c| c.0);
        for corner in &PRISM.corners {
            let Some((p, _)) = self.project(corner.position) else {
                continue;
            };
            let away = centre
                .map(|c| p - c)
                .filter(|d| d.length() > 1e-9)
                .map_or(DVec2::new(0.0, -1.0), |d| d.normalize());
            self.label(
                corner.position,
                corner.formula,
                sizes.label_px,
                away,
                0.5 * sizes.label_px,
            );
        }
    }

    /// An icon per sample, coloured by whether it lies inside a pattern.
    pub fn samples(&mut self, samples: &[SampleMark], sizes: Sizes) {
        for s in samples {
            self.disc(s.position, sizes.icon_radius, icon_color(s.inside_pattern));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::OrbitView;

    #[test]
    fn edges_and_labels_land_in_the_image_at_their_depth() {
        let cam = OrbitView::default().camera(320, 240);
        let clip = ClipSpace::new(&cam);
        let mut p = Painter::new(&clip, 320, 240);
        p.prism(Sizes::for_height(240), true);
        let o = p.finish();
        assert!(o.samples.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(o.samples.len() > 1000, "{}", o.samples.len());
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
