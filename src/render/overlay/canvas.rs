//! 2-D drawing over the finished sRGB image: what is drawn on top of the scene rather than in
//! it (markers, labels and ticks, the legend). Blending is in sRGB, as text usually is; a
//! colour drawn at full coverage lands as exactly that colour, whatever lay under it.

use glam::DVec2;

use super::text;
use crate::style::{Marker, Rgb};

/// A view of an sRGB RGBA image for 2-D drawing.
pub struct Canvas<'a> {
    pub rgba: &'a mut [u8],
    pub width: u32,
    pub height: u32,
}

/// How a marker is drawn: its shape, centre and size (pixels), its colour, and whether it is
/// filled (a sample inside a pattern) or hollow (outside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerStyle {
    pub shape: Marker,
    /// The radius of the circle of the same area, pixels.
    pub radius: f64,
    pub color: Rgb,
    pub filled: bool,
}

/// The dark edge every marker has, so it reads over its own solid's colour as over the
/// background.
pub const MARKER_EDGE: Rgb = Rgb([0x11, 0x18, 0x27]);

impl MarkerStyle {
    /// Width of the dark edge, pixels.
    fn edge(&self) -> f64 {
        (0.22 * self.radius).clamp(0.7, 2.5)
    }

    /// Width of a hollow marker's coloured ring, pixels: a third of the shape's apothem, so
    /// every shape keeps a hole.
    fn ring(&self) -> f64 {
        (0.34 * apothem(self.shape) * self.radius).max(1.0)
    }

    /// How far the marker reaches from its centre, pixels.
    pub fn reach(&self) -> f64 {
        1.45 * self.radius + self.edge() + 1.0
    }
}

/// The apothem (centre to edge) of `shape` with the area of the unit circle: 1 for the
/// circle, √π/2 for the square and the diamond (a square at 45°), √(π/(3√3)) for the
/// equilateral triangles (centred on their centroids).
fn apothem(shape: Marker) -> f64 {
    match shape {
        Marker::Circle => 1.0,
        Marker::Square | Marker::Diamond => 0.886_226_925_452_758,
        Marker::TriangleUp | Marker::TriangleDown => 0.777_580_669_981_658,
    }
}

/// Signed distance (pixels, negative inside) from `p` (relative to the centre, y down) to
/// `shape` of the area of a circle of radius `r`. Polygons use the largest of their edges'
/// plane distances: exact inside and along the edges, a little short near the corners
/// outside (their anti-aliasing is slightly rounder).
fn shape_distance(shape: Marker, p: DVec2, r: f64) -> f64 {
    let a = apothem(shape) * r;
    let (x, y) = (p.x, p.y);
    match shape {
        Marker::Circle => p.length() - a,
        Marker::Square => x.abs().max(y.abs()) - a,
        Marker::Diamond => (x.abs() + y.abs()) * std::f64::consts::FRAC_1_SQRT_2 - a,
        Marker::TriangleUp | Marker::TriangleDown => {
            // Apex up: edge normals (0, 1) and (±√3/2, −1/2) in y-down coordinates.
            let y = if shape == Marker::TriangleDown { -y } else { y };
            let s = 0.866_025_403_784_438_6;
            y.max(s * x - 0.5 * y).max(-s * x - 0.5 * y) - a
        }
    }
}

/// Coverage of the band of signed distances [lo, hi] at a pixel whose centre has distance d.
#[inline]
fn band(d: f64, lo: f64, hi: f64) -> f64 {
    ((hi + 0.5 - d).clamp(0.0, 1.0) - (lo + 0.5 - d).clamp(0.0, 1.0)).max(0.0)
}

impl Canvas<'_> {
    pub fn blend(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        if a <= 0.0 {
            return;
        }
        let i = 4 * (y as usize * self.width as usize + x as usize);
        for (d, &c) in self.rgba[i..i + 3].iter_mut().zip(&c) {
            *d = blend_channel(*d, c, a);
        }
    }

    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: [u8; 3], alpha: f64) {
        let clamp = |v: f64, n: u32| (v.round() as i64).clamp(0, i64::from(n)) as usize;
        let (x0, x1) = (clamp(x0, self.width), clamp(x1, self.width));
        let (y0, y1) = (clamp(y0, self.height), clamp(y1, self.height));
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        // One colour at one alpha: each channel's blend is a function of the old value alone.
        // Its table (3 × 256 blends) pays from a few hundred pixels (the panel covers tens of
        // thousands; the scale bar's columns are a few dozen each).
        if (x1 - x0) * (y1 - y0) < 256 {
            for y in y0..y1 {
                for x in x0..x1 {
                    self.blend(x as i64, y as i64, c, alpha);
                }
            }
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let table: [[u8; 256]; 3] =
            std::array::from_fn(|k| std::array::from_fn(|d| blend_channel(d as u8, c[k], a)));
        let w = self.width as usize;
        for y in y0..y1 {
            for px in self.rgba[4 * (y * w + x0)..4 * (y * w + x1)].chunks_exact_mut(4) {
                for (d, t) in px.iter_mut().zip(&table) {
                    *d = t[*d as usize];
                }
            }
        }
    }

    /// A marker centred at `c` (pixels): the dark edge, then the colour over it, so that the
    /// marker's colour is exactly `style.color` wherever it covers a pixel whole.
    pub fn marker(&mut self, c: DVec2, style: &MarkerStyle) {
        let (e, w) = (style.edge(), style.ring());
        let reach = style.reach();
        let (x0, x1) = ((c.x - reach).floor() as i64, (c.x + reach).ceil() as i64);
        let (y0, y1) = ((c.y - reach).floor() as i64, (c.y + reach).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - c;
                let d = shape_distance(style.shape, p, style.radius);
                let (edge, fill) = if style.filled {
                    (
                        band(d, f64::NEG_INFINITY, e),
                        band(d, f64::NEG_INFINITY, 0.0),
                    )
                } else {
                    (band(d, -w - e, e), band(d, -w, 0.0))
                };
                self.blend(x, y, MARKER_EDGE.0, edge);
                self.blend(x, y, style.color.0, fill);
            }
        }
    }

    /// An anti-aliased 2-D segment `width` pixels wide.
    pub fn segment(&mut self, a: DVec2, b: DVec2, width: f64, c: [u8; 3]) {
        let half = 0.5 * width;
        let lo = a.min(b) - DVec2::splat(half + 1.0);
        let hi = a.max(b) + DVec2::splat(half + 1.0);
        let d = b - a;
        let len2 = d.length_squared();
        for y in lo.y.floor() as i64..=hi.y.ceil() as i64 {
            for x in lo.x.floor() as i64..=hi.x.ceil() as i64 {
                let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let (_, dist) = closest_on_segment(p, a, d, len2);
                self.blend(x, y, c, (half + 0.5 - dist).clamp(0.0, 1.0));
            }
        }
    }

    pub fn text(&mut self, s: &str, px: f64, x: f64, baseline: f64, c: [u8; 3]) {
        text::draw(s, px, x, baseline, |x, y, cov| {
            self.blend(x, y, c, cov as f64)
        });
    }

    /// Text in `ink` on a halo of `halo`: the glyphs' coverage dilated by about a ninth of the
    /// size, so the text reads over the picture whatever lies behind it.
    pub fn haloed_text(&mut self, s: &str, px: f64, x: f64, baseline: f64, ink: Rgb, halo: Rgb) {
        let e = text::measure(s, px);
        let r = (px / 9.0).max(1.0).ceil() as i64;
        let (gx, gy) = (
            x.floor() as i64 - r - 1,
            (baseline - e.ascent).floor() as i64 - r - 1,
        );
        let (gw, gh) = (
            e.width.ceil() as i64 + 2 * r + 4,
            (e.ascent + e.descent).ceil() as i64 + 2 * r + 4,
        );
        let mut ink_grid = vec![0f32; (gw * gh) as usize];
        text::draw(s, px, x, baseline, |x, y, c| {
            let (i, j) = (x - gx, y - gy);
            if (0..gw).contains(&i) && (0..gh).contains(&j) {
                let v = &mut ink_grid[(j * gw + i) as usize];
                *v = (*v + c).min(1.0);
            }
        });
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
                            glow = glow.max(ink_grid[(b * gw + a) as usize]);
                        }
                    }
                }
                self.blend(gx + i, gy + j, halo.0, f64::from(glow) * 0.85);
                self.blend(
                    gx + i,
                    gy + j,
                    ink.0,
                    f64::from(ink_grid[(j * gw + i) as usize]),
                );
            }
        }
    }
}

/// Channel value `d` blended towards `c` by `a` (in [0, 1]).
#[inline]
fn blend_channel(d: u8, c: u8, a: f64) -> u8 {
    round_channel(f64::from(d) + (f64::from(c) - f64::from(d)) * a)
}

/// `v.round() as u8` for a channel value (NaN gives 0), without the library call the
/// baseline x86-64 needs for `round`: the panel blends every pixel it covers.
#[inline]
fn round_channel(v: f64) -> u8 {
    let t = v as u8;
    t.saturating_add(u8::from(v - t as f64 >= 0.5))
}

/// The point of the segment from `a` to `a + d` (`len2` = |d|², 0 for a point) closest to `p`:
/// its parameter t in [0, 1] and its distance from `p`.
#[inline]
pub fn closest_on_segment(p: DVec2, a: DVec2, d: DVec2, len2: f64) -> (f64, f64) {
    let t = if len2 > 0.0 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, (a + d * t - p).length())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rectangle_blends_each_pixel_as_blend_does() {
        let (w, h) = (40u32, 30u32);
        let image: Vec<u8> = (0..4 * w * h).map(|i| (i * 37 % 256) as u8).collect();
        // A large rectangle (tabled), a small one (blended pixel by pixel), one past the edges.
        for (x0, y0, x1, y1) in [
            (3.4, 2.0, 37.6, 29.0),
            (5.0, 5.0, 9.0, 8.0),
            (-4.0, 20.0, 50.0, 40.0),
        ] {
            let (c, alpha) = ([200, 17, 90], 0.82);
            let (mut by_rect, mut by_pixel) = (image.clone(), image.clone());
            let canvas = |rgba| Canvas {
                rgba,
                width: w,
                height: h,
            };
            canvas(&mut by_rect).rect(x0, y0, x1, y1, c, alpha);
            let mut each = canvas(&mut by_pixel);
            for y in y0.round() as i64..y1.round() as i64 {
                for x in x0.round() as i64..x1.round() as i64 {
                    each.blend(x, y, c, alpha);
                }
            }
            assert_eq!(by_rect, by_pixel, "{x0} {y0} {x1} {y1}");
            assert_ne!(by_rect, image);
        }
    }

    #[test]
    fn markers_have_their_colour_exactly_and_hollow_ones_show_what_is_under_them() {
        let (w, h) = (40u32, 40u32);
        let under = [30u8, 90, 200, 255];
        let color = Rgb([0xe6, 0x9f, 0x00]);
        for shape in Marker::ALL {
            for filled in [true, false] {
                let mut rgba: Vec<u8> = under.repeat((w * h) as usize);
                let mut canvas = Canvas {
                    rgba: &mut rgba,
                    width: w,
                    height: h,
                };
                let style = MarkerStyle {
                    shape,
                    radius: 8.0,
                    color,
                    filled,
                };
                canvas.marker(DVec2::new(20.0, 20.0), &style);
                let px = |x: usize, y: usize| &rgba[4 * (y * w as usize + x)..][..3];
                let exact = (0..(w * h) as usize)
                    .filter(|&i| rgba[4 * i..4 * i + 3] == color.0)
                    .count();
                assert!(
                    exact > 20,
                    "{shape:?} {filled}: {exact} pixels of its colour"
                );
                // The centre: the colour when filled, what lay under it when hollow.
                let centre = if filled { &color.0[..] } else { &under[..3] };
                assert_eq!(px(20, 20), centre, "{shape:?} {filled}");
                // Nothing beyond its reach.
                assert_eq!(px(1, 1), &under[..3]);
            }
        }
    }

    #[test]
    fn shapes_have_the_area_of_their_circle() {
        for shape in Marker::ALL {
            let r = 10.0;
            let n = 400;
            let inside = (0..n * n)
                .filter(|k| {
                    let p = DVec2::new((k % n) as f64, (k / n) as f64) * (40.0 / n as f64)
                        - DVec2::splat(20.0);
                    shape_distance(shape, p, r) < 0.0
                })
                .count() as f64
                * (40.0 / n as f64).powi(2);
            let circle = std::f64::consts::PI * r * r;
            assert!((inside / circle - 1.0).abs() < 0.02, "{shape:?}: {inside}");
        }
    }

    #[test]
    fn rounding_channels() {
        for v in [
            0.0,
            0.49,
            0.5,
            1.5,
            2.4999,
            127.5,
            254.5,
            254.6,
            255.0,
            f64::NAN,
        ] {
            assert_eq!(round_channel(v), v.round() as u8, "{v}");
        }
    }
}
