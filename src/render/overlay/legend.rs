//! The legend: a 2-D panel over the finished sRGB image naming the mode, each visible solid
//! with its colour, the icon colours, and in the thickness mode a scale bar of the colormap.

use super::text;
use super::{icon_color, style};
use crate::render::frame::RenderOptions;
use crate::render::mode::Mode;
use crate::render::resolve::color::linear_to_srgb;
use crate::render::resolve::color::viridis;
use crate::render::resolve::optics::HIGHLIGHT_COLOR;
use crate::scene::Scene;
use crate::style::Rgb;

/// A view of an sRGB RGBA image for 2-D drawing (blending in sRGB, as text usually is).
pub struct Canvas<'a> {
    pub rgba: &'a mut [u8],
    pub width: u32,
    pub height: u32,
}

impl Canvas<'_> {
    fn blend(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = 4 * (y as usize * self.width as usize + x as usize);
        for (d, &c) in self.rgba[i..i + 3].iter_mut().zip(&c) {
            *d = blend_channel(*d, c, a);
        }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: [u8; 3], alpha: f64) {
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

    fn disc(&mut self, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
        for y in (cy - r - 1.0).floor() as i64..=(cy + r + 1.0).ceil() as i64 {
            for x in (cx - r - 1.0).floor() as i64..=(cx + r + 1.0).ceil() as i64 {
                let d = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                self.blend(x, y, c, r + 0.5 - d);
            }
        }
    }

    fn text(&mut self, s: &str, px: f64, x: f64, baseline: f64, c: [u8; 3]) {
        text::draw(s, px, x, baseline, |x, y, cov| {
            self.blend(x, y, c, cov as f64)
        });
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

/// One row of the legend.
enum Entry {
    Title(String),
    Swatch(Rgb, String),
    Icon(Rgb, String),
    ScaleBar { scale: f64 },
}

/// Shortest "nice" number (1, 2, 2.5 or 5 × 10ᵏ) at or above `x` (> 0), the top of the
/// thickness scale.
pub fn nice_ceiling(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 || !x.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

/// Text fit for a label: control characters removed.
fn clean(s: &str) -> String {
    s.chars().filter(|c| !c.is_control()).collect()
}

fn format_tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Where along the border a panel goes: the top-left corner (x, y) with the least `busy(x, y)`
/// among the four corners (top-left, top-right, bottom-left, bottom-right, in that order of
/// preference) and, when every corner hides something, points between them along the four
/// edges (a corner label half covered is worse than a panel off the corner). `far_x` and
/// `far_y` are the largest x and y that keep the panel `pad` inside the image.
fn placement(pad: f64, far_x: f64, far_y: f64, busy: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    const BETWEEN: [f64; 3] = [0.25, 0.5, 0.75];
    let corners = [(pad, pad), (far_x, pad), (pad, far_y), (far_x, far_y)];
    let along = |a: f64, b: f64, f: f64| a + (b - a) * f;
    let edges = BETWEEN.iter().flat_map(|&f| {
        [
            (along(pad, far_x, f), pad),
            (along(pad, far_x, f), far_y),
            (pad, along(pad, far_y, f)),
            (far_x, along(pad, far_y, f)),
        ]
    });
    let mut best = (f64::INFINITY, corners[0]);
    for at in corners.into_iter().chain(edges) {
        if best.0 == 0.0 {
            break;
        }
        let b = busy(at.0, at.1);
        if b < best.0 {
            best = (b, at);
        }
    }
    best.1
}

/// The legend's lines, top to bottom (see [`draw`]).
fn entries(scene: &Scene, opts: &RenderOptions, thickness_scale: f64) -> Vec<Entry> {
    let (mode, specular) = (opts.mode, opts.specular);
    let mut entries = vec![Entry::Title(format!(
        "mode: {}{}",
        mode.name(),
        if specular { " · specular" } else { "" }
    ))];
    for s in scene.solids.iter().filter(|s| s.visible) {
        entries.push(Entry::Swatch(s.color, clean(&s.name)));
    }
    if mode == Mode::Intersection {
        entries.push(Entry::Swatch(HIGHLIGHT_COLOR, "overlap".into()));
    }
    for (inside, what) in [
        (Some(true), "sample inside pattern"),
        (Some(false), "sample outside pattern"),
        (None, "sample"),
    ] {
        if opts.icons && scene.samples.iter().any(|s| s.inside_pattern == inside) {
            entries.push(Entry::Icon(icon_color(inside), what.into()));
        }
    }
    if mode == Mode::Thickness {
        entries.push(Entry::Title("thickness (prism units)".into()));
        entries.push(Entry::ScaleBar {
            scale: thickness_scale,
        });
    }
    entries
}

/// Draws the legend of `scene` under `mode` along the image border where it hides least:
/// `busy(x0, y0, x1, y1)` says how much of the picture a rectangle would cover (see
/// `placement`).
/// `thickness_scale` is the top of the colormap's range in the thickness mode. The entries
/// follow `opts`: its mode, the specular toggle, and the sample icons only when they are drawn.
pub fn draw(
    canvas: &mut Canvas<'_>,
    scene: &Scene,
    opts: &RenderOptions,
    thickness_scale: f64,
    busy: impl Fn(f64, f64, f64, f64) -> f64,
) {
    let px = (canvas.height as f64 / 42.0).clamp(10.0, 30.0);
    let entries = entries(scene, opts, thickness_scale);
    let line = 1.45 * px;
    let pad = 0.6 * px;
    let swatch = 0.9 * px;
    let bar_width = 11.0 * px;
    let width = entries
        .iter()
        .map(|e| match e {
            Entry::Title(t) => text::measure(t, px).width,
            Entry::Swatch(_, t) | Entry::Icon(_, t) => {
                swatch + 0.5 * px + text::measure(t, px).width
            }
            Entry::ScaleBar { .. } => bar_width + px,
        })
        .fold(0.0, f64::max);
    let rows: f64 = entries
        .iter()
        .map(|e| {
            if matches!(e, Entry::ScaleBar { .. }) {
                2.0
            } else {
                1.0
            }
        })
        .sum();
    let (pw, ph) = (width + 2.0 * pad, rows * line + 2.0 * pad - 0.3 * px);
    let (far_x, far_y) = (
        canvas.width as f64 - pad - pw,
        canvas.height as f64 - pad - ph,
    );
    let (x0, y0) = placement(pad, far_x, far_y, |x, y| busy(x, y, x + pw, y + ph));
    let (x1, y1) = (x0 + pw, y0 + ph);
    canvas.rect(x0, y0, x1, y1, style::HALO.0, 0.82);
    let ink = style::LABEL.0;
    let mut y = y0 + pad;
    let ascent = text::measure("M", px).ascent;
    for e in &entries {
        let base = y + 0.85 * ascent;
        let x = x0 + pad;
        match e {
            Entry::Title(t) => canvas.text(t, px, x, base, ink),
            Entry::Swatch(c, t) => {
                canvas.rect(x, y + 0.1 * px, x + swatch, y + 0.1 * px + swatch, c.0, 1.0);
                canvas.text(t, px, x + swatch + 0.5 * px, base, ink);
            }
            Entry::Icon(c, t) => {
                let r = 0.32 * px;
                canvas.disc(
                    x + 0.5 * swatch,
                    y + 0.55 * px,
                    r + 0.15 * px,
                    style::HALO.0,
                );
                canvas.disc(x + 0.5 * swatch, y + 0.55 * px, r, c.0);
                canvas.text(t, px, x + swatch + 0.5 * px, base, ink);
            }
            Entry::ScaleBar { scale } => {
                let (bx, by, bh) = (x + 0.3 * px, y + 0.1 * px, 0.7 * px);
                let n = bar_width.round().max(1.0) as i64;
                for i in 0..n {
                    let c = viridis(i as f64 / (n - 1).max(1) as f64).map(linear_to_srgb);
                    canvas.rect(bx + i as f64, by, bx + i as f64 + 1.0, by + bh, c, 1.0);
                }
                let tick_px = 0.8 * px;
                for k in 0..=4 {
                    let t = k as f64 / 4.0;
                    let tx = bx + t * (n - 1) as f64;
                    canvas.rect(tx, by + bh, tx + 1.0, by + bh + 0.25 * px, ink, 1.0);
                    if k % 2 == 0 {
                        let label = format_tick(t * scale);
                        let w = text::measure(&label, tick_px).width;
                        canvas.text(&label, tick_px, tx - 0.5 * w, by + bh + 1.15 * px, ink);
                    }
                }
                y += line;
            }
        }
        y += line;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SampleMark;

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
    fn sample_entries_only_when_their_icons_are_drawn() {
        let mark = |inside| SampleMark {
            position: glam::DVec3::splat(0.3),
            label: "s".into(),
            solid: None,
            inside_pattern: inside,
        };
        let scene = Scene {
            solids: Vec::new(),
            samples: vec![mark(Some(true)), mark(Some(false))],
        };
        let icons = |opts: &RenderOptions| -> Vec<String> {
            entries(&scene, opts, 1.0)
                .into_iter()
                .filter_map(|e| match e {
                    Entry::Icon(_, what) => Some(what),
                    _ => None,
                })
                .collect()
        };
        let on = RenderOptions::default();
        assert_eq!(
            icons(&on),
            ["sample inside pattern", "sample outside pattern"]
        );
        let off = RenderOptions { icons: false, ..on };
        assert!(icons(&off).is_empty());
    }

    #[test]
    fn a_free_corner_wins_in_order_of_preference() {
        // Everything free: the top-left corner.
        assert_eq!(placement(5.0, 100.0, 80.0, |_, _| 0.0), (5.0, 5.0));
        // Only the bottom-right corner is free (ties go to the first).
        let busy = |x: f64, y: f64| if x == 100.0 && y == 80.0 { 0.0 } else { 1.0 };
        assert_eq!(placement(5.0, 100.0, 80.0, busy), (100.0, 80.0));
    }

    #[test]
    fn a_panel_leaves_the_corners_when_each_hides_something() {
        // Labels at every corner; the right edge halfway down is free.
        let busy = |x: f64, y: f64| {
            let corner = (x == 5.0 || x == 100.0) && (y == 5.0 || y == 80.0);
            if corner {
                3.0
            } else if x == 100.0 && (y - 42.5).abs() < 1e-9 {
                0.0
            } else {
                1.0
            }
        };
        assert_eq!(placement(5.0, 100.0, 80.0, busy), (100.0, 42.5));
    }

    #[test]
    fn nice_ceilings() {
        assert_eq!(nice_ceiling(0.37), 0.5);
        assert_eq!(nice_ceiling(1.9), 2.0);
        assert_eq!(nice_ceiling(2.0), 2.0);
        assert_eq!(nice_ceiling(2.2), 2.5);
        assert_eq!(nice_ceiling(7.0), 10.0);
        assert_eq!(nice_ceiling(0.0), 1.0);
        assert_eq!(format_tick(0.25), "0.25");
        assert_eq!(format_tick(2.0), "2");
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
