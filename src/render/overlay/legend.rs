//! The legend: a 2-D panel over the finished sRGB image that lists what the picture shows and
//! nothing else: the mode, each visible solid with its colour (not in the thickness mode,
//! where no solid shows its own), the overlap's colour in the intersection mode, each sample
//! set's markers as they are drawn, and in the thickness mode the colour map and its scale.

use glam::DVec2;

use super::canvas::{Canvas, MarkerStyle};
use super::marks;
use super::place::Bounds;
use super::style;
use super::text;
use crate::render::frame::RenderOptions;
use crate::render::mode::Mode;
use crate::render::resolve::color::linear_to_srgb;
use crate::render::resolve::color::viridis;
use crate::scene::Scene;
use crate::style::{Rgb, HIGHLIGHT_COLOR};

/// One row of the legend.
#[derive(Debug, Clone, PartialEq)]
enum Entry {
    Title(String),
    Swatch(Rgb, String),
    Marker(MarkerStyle, String),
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

/// The legend's lines, top to bottom (see [`draw`]); markers at `radius` pixels.
fn entries(scene: &Scene, opts: &RenderOptions, thickness_scale: f64, radius: f64) -> Vec<Entry> {
    let (mode, specular) = (opts.mode, opts.specular);
    let mut entries = vec![Entry::Title(format!(
        "mode: {}{}",
        mode.name(),
        if specular { " · specular" } else { "" }
    ))];
    let neutral = mode == Mode::Thickness;
    if !neutral {
        for s in scene.solids.iter().filter(|s| s.visible) {
            entries.push(Entry::Swatch(s.color, clean(&s.name)));
        }
    }
    if mode == Mode::Intersection {
        entries.push(Entry::Swatch(HIGHLIGHT_COLOR, "overlap".into()));
    }
    if opts.icons {
        // Each set's markers, inside first, in the order of the sets' solids.
        let mut sets: Vec<Option<usize>> = scene.samples.iter().map(|m| m.solid).collect();
        sets.sort_unstable();
        sets.dedup();
        for set in sets {
            let name = set.map_or("samples".into(), |k| clean(&scene.solids[k].name));
            for (inside, what) in [
                (Some(true), " inside pattern"),
                (Some(false), " outside pattern"),
                (None, ""),
            ] {
                let mark = scene
                    .samples
                    .iter()
                    .find(|m| m.solid == set && m.inside_pattern == inside);
                if let Some(m) = mark {
                    let look = marks::look(scene, m, radius, neutral);
                    entries.push(Entry::Marker(look, format!("{name}{what}")));
                }
            }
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

/// Draws the legend of `scene` under `mode` along the image border where it hides least, and
/// returns where: `busy(x0, y0, x1, y1)` says how much of the picture a rectangle would cover
/// (see `placement`). `thickness_scale` is the top of the colormap's range in the thickness
/// mode. The entries follow `opts`: its mode, the specular toggle, and the sample markers
/// only when they are drawn.
pub fn draw(
    canvas: &mut Canvas<'_>,
    scene: &Scene,
    opts: &RenderOptions,
    thickness_scale: f64,
    busy: impl Fn(f64, f64, f64, f64) -> f64,
) -> Bounds {
    let px = (canvas.height as f64 / 42.0).clamp(10.0, 30.0);
    let entries = entries(scene, opts, thickness_scale, 0.36 * px);
    let line = 1.45 * px;
    let pad = 0.6 * px;
    let swatch = 0.9 * px;
    let bar_width = 11.0 * px;
    let width = entries
        .iter()
        .map(|e| match e {
            Entry::Title(t) => text::measure(t, px).width,
            Entry::Swatch(_, t) | Entry::Marker(_, t) => {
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
            Entry::Marker(look, t) => {
                canvas.marker(DVec2::new(x + 0.5 * swatch, y + 0.55 * px), look);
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
    Bounds::new(DVec2::new(x0, y0), DVec2::new(x1, y1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SampleMark;

    /// A pattern, a sample set built into solid 1, and two of its samples, one inside and one
    /// outside the pattern.
    fn scene() -> Scene {
        use crate::scene::SceneSolid;
        use crate::solid::{shapes::icosphere, MeshSolid, SolidKind};
        use std::sync::Arc;
        let solid = |name: &str, kind| {
            let mesh = icosphere(1, glam::DVec3::splat(0.4), 0.1);
            SceneSolid::new(name, kind, Arc::new(MeshSolid::new(mesh).unwrap()))
        };
        let mut samples = solid("new", SolidKind::Samples);
        samples.marker = crate::style::Marker::Diamond;
        let mark = |inside| SampleMark {
            position: glam::DVec3::splat(0.3),
            label: "s".into(),
            solid: Some(1),
            inside_pattern: inside,
        };
        Scene {
            solids: vec![solid("trend", SolidKind::Pattern), samples],
            samples: vec![mark(Some(true)), mark(Some(false))],
            ..Scene::default()
        }
    }

    #[test]
    fn the_legend_lists_what_is_drawn() {
        let scene = scene();
        let set_color = scene.solids[1].color;
        let on = RenderOptions::default();
        let e = entries(&scene, &on, 1.0, 4.0);
        let markers: Vec<(MarkerStyle, String)> = e
            .iter()
            .filter_map(|e| match e {
                Entry::Marker(m, what) => Some((*m, what.clone())),
                _ => None,
            })
            .collect();
        let what: Vec<&str> = markers.iter().map(|m| m.1.as_str()).collect();
        assert_eq!(what, ["new inside pattern", "new outside pattern"]);
        // The set's colour and shape, filled inside and hollow outside.
        assert!(markers.iter().all(|m| m.0.color == set_color));
        assert!(markers
            .iter()
            .all(|m| m.0.shape == crate::style::Marker::Diamond));
        assert!(markers[0].0.filled && !markers[1].0.filled);
        assert_eq!(
            e.iter().filter(|e| matches!(e, Entry::Swatch(..))).count(),
            2
        );
        // No markers drawn, none listed.
        let off = RenderOptions {
            icons: false,
            ..on.clone()
        };
        assert!(!entries(&scene, &off, 1.0, 4.0)
            .iter()
            .any(|e| matches!(e, Entry::Marker(..))));
        // The thickness mode: no solid's colour, neutral markers, the scale.
        let thick = RenderOptions {
            mode: Mode::Thickness,
            ..on
        };
        let e = entries(&scene, &thick, 1.0, 4.0);
        assert!(!e.iter().any(|e| matches!(e, Entry::Swatch(..))));
        assert!(e.iter().any(|e| matches!(e, Entry::ScaleBar { .. })));
        assert!(e
            .iter()
            .all(|e| !matches!(e, Entry::Marker(m, _) if m.color != style::NEUTRAL)));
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
    }
}
