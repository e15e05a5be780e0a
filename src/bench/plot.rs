//! A log–log chart of render time against error, written as PNG (the figure of README's
//! "Speed and accuracy"; `prismview bench --plot FILE.png`).

use std::io::Write;

use crate::io::png::encode_rgba;
use crate::render::overlay::text;

/// One measured point. Points of a series are joined in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    pub series: String,
    /// Error (relative), the horizontal axis; non-positive values are left out (log axis).
    pub x: f64,
    /// Time (ms), the vertical axis; non-positive values are left out.
    pub y: f64,
    /// Written beside the point (the tessellation level or voxel resolution).
    pub label: Option<String>,
}

const SIZE: (usize, usize) = (960, 640);
/// Plot area inside the image: left, top, right, bottom margins (pixels).
const MARGIN: (f64, f64, f64, f64) = (90.0, 40.0, 250.0, 70.0);
const PALETTE: [[u8; 3]; 6] = [
    [0x25, 0x63, 0xeb],
    [0xdc, 0x26, 0x26],
    [0x05, 0x96, 0x69],
    [0xd9, 0x77, 0x06],
    [0x7c, 0x3a, 0xed],
    [0x47, 0x55, 0x69],
];

/// Draws the chart of `points` (at least one positive pair) as PNG into `out`.
pub fn encode_speed_error_plot(out: impl Write, points: &[PlotPoint]) -> anyhow::Result<()> {
    let shown: Vec<&PlotPoint> = points.iter().filter(|p| p.x > 0.0 && p.y > 0.0).collect();
    anyhow::ensure!(
        !shown.is_empty(),
        "no points with positive error and time to plot"
    );
    let decades = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        (
            lo.log10().floor(),
            hi.log10().ceil().max(lo.log10().floor() + 1.0),
        )
    };
    let xs = decades(&mut shown.iter().map(|p| p.x));
    let ys = decades(&mut shown.iter().map(|p| p.y));
    let mut c = Canvas::new();
    let (l, t, r, b) = MARGIN;
    let (w, h) = (SIZE.0 as f64 - l - r, SIZE.1 as f64 - t - b);
    let at = |x: f64, y: f64| {
        (
            l + (x.log10() - xs.0) / (xs.1 - xs.0) * w,
            t + h - (y.log10() - ys.0) / (ys.1 - ys.0) * h,
        )
    };
    // Grid and ticks, one per decade.
    let grey = [0xd4, 0xd4, 0xd4];
    for k in xs.0 as i32..=xs.1 as i32 {
        let (x, _) = at(10f64.powi(k), 1.0);
        c.line((x, t), (x, t + h), grey);
        c.text(&format!("1e{k}"), 14.0, x - 14.0, t + h + 20.0, [0, 0, 0]);
    }
    for k in ys.0 as i32..=ys.1 as i32 {
        let (_, y) = at(1.0, 10f64.powi(k));
        c.line((l, y), (l + w, y), grey);
        c.text(
            &format!("{} ms", 10f64.powi(k)),
            14.0,
            10.0,
            y + 5.0,
            [0, 0, 0],
        );
    }
    let black = [0x20, 0x20, 0x20];
    c.line((l, t + h), (l + w, t + h), black);
    c.line((l, t), (l, t + h), black);
    c.text(
        "p99 thickness error / prism height (480×270, outside silhouettes)",
        15.0,
        l,
        SIZE.1 as f64 - 18.0,
        black,
    );
    c.text("render time at 1920×1080", 15.0, l, t - 14.0, black);

    let mut series: Vec<&str> = Vec::new();
    for p in &shown {
        if !series.contains(&p.series.as_str()) {
            series.push(&p.series);
        }
    }
    for (k, name) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let mut last = None;
        for p in shown.iter().filter(|p| p.series == *name) {
            let q = at(p.x, p.y);
            if let Some(prev) = last {
                c.line(prev, q, color);
            }
            c.dot(q, color);
            if let Some(label) = &p.label {
                c.text(label, 12.0, q.0 + 6.0, q.1 - 6.0, color);
            }
            last = Some(q);
        }
        let y = t + 10.0 + 24.0 * k as f64;
        c.dot((l + w + 24.0, y), color);
        c.text(name, 15.0, l + w + 36.0, y + 5.0, color);
    }
    encode_rgba(out, SIZE.0 as u32, SIZE.1 as u32, &c.rgba)
}

/// An opaque white RGBA image of [`SIZE`].
struct Canvas {
    rgba: Vec<u8>,
}

impl Canvas {
    fn new() -> Self {
        Canvas {
            rgba: vec![255; SIZE.0 * SIZE.1 * 4],
        }
    }

    fn blend(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x as usize >= SIZE.0 || y as usize >= SIZE.1 {
            return;
        }
        let i = (y as usize * SIZE.0 + x as usize) * 4;
        for (d, s) in self.rgba[i..i + 3].iter_mut().zip(color) {
            *d = (*d as f32 + (s as f32 - *d as f32) * alpha).round() as u8;
        }
    }

    /// A one-pixel line, stepped along its longer axis.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), color: [u8; 3]) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let f = s as f64 / steps as f64;
            let (x, y) = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            self.blend(x.round() as i64, y.round() as i64, color, 1.0);
        }
    }

    /// A filled disc of radius 4 pixels.
    fn dot(&mut self, c: (f64, f64), color: [u8; 3]) {
        for dy in -4..=4 {
            for dx in -4..=4 {
                if dx * dx + dy * dy <= 16 {
                    self.blend(c.0.round() as i64 + dx, c.1.round() as i64 + dy, color, 1.0);
                }
            }
        }
    }

    fn text(&mut self, s: &str, px: f64, x: f64, y: f64, color: [u8; 3]) {
        text::draw(s, px, x, y, |cx, cy, cov| self.blend(cx, cy, color, cov));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::png::decode_rgba;

    #[test]
    fn a_plot_is_drawn_and_empty_input_is_an_error() {
        let points: Vec<PlotPoint> = (0..4)
            .map(|k| PlotPoint {
                series: "demo raster".into(),
                x: 1e-2 / 4f64.powi(k),
                y: 20.0 * 2f64.powi(k),
                label: Some(k.to_string()),
            })
            .collect();
        let mut png = Vec::new();
        encode_speed_error_plot(&mut png, &points).unwrap();
        let (w, h, rgba) = decode_rgba(&png);
        assert_eq!((w, h), (SIZE.0 as u32, SIZE.1 as u32));
        // The series colour appears (its dots and lines were drawn).
        let drawn = rgba.chunks(4).filter(|p| p[..3] == PALETTE[0]).count();
        assert!(drawn > 100);
        let none = [PlotPoint {
            series: "x".into(),
            x: 0.0,
            y: 1.0,
            label: None,
        }];
        assert!(encode_speed_error_plot(Vec::new(), &none).is_err());
    }
}
