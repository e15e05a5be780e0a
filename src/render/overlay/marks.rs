//! Sample markers, drawn over the finished image so that no medium tints them: each has its
//! set's colour (its legend entry's, exactly) and shape, is filled when the sample lies inside
//! a pattern and hollow when outside, and is drawn smaller the less light reaches the eye from
//! its depth (the transmittance of the media in front, which the compositor measures at the
//! marker's centre pixel). Nearer markers are drawn over farther ones.

use glam::DVec2;

use super::canvas::{Canvas, MarkerStyle};
use super::style;
use crate::render::raster::clip::ClipSpace;
use crate::scene::{SampleMark, Scene};
use crate::style::{Marker, Rgb};

/// A marker in view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Its centre (pixels, y down).
    pub centre: DVec2,
    /// The pixel (row-major index) under its centre.
    pub pixel: u32,
    /// Its distance along that pixel's ray (prism units), as the compositor measures.
    pub distance: f32,
    /// Its look in front of everything.
    pub style: MarkerStyle,
}

/// The smallest a marker gets (behind an opaque medium), as a fraction of its size.
pub const SMALLEST: f64 = 0.5;

/// The look of a sample's marker: the colour and shape of the set it belongs to (`solid`, an
/// index into the scene's solids), filled unless it lies outside the patterns; in the
/// thickness mode (`neutral`) no solid shows its colour, and neither does a marker.
pub fn look(scene: &Scene, mark: &SampleMark, radius: f64, neutral: bool) -> MarkerStyle {
    let set = mark.solid.and_then(|k| scene.solids.get(k));
    let (color, shape): (Rgb, Marker) = match set {
        Some(s) => (s.color, s.marker),
        None => (style::UNCLASSIFIED, Marker::default()),
    };
    MarkerStyle {
        shape,
        radius,
        color: if neutral { style::NEUTRAL } else { color },
        filled: mark.inside_pattern != Some(false),
    }
}

/// The markers of `scene`'s samples whose centres fall in the `width`×`height` image, sorted
/// by pixel (the order the compositor measures them in).
pub fn marks(
    scene: &Scene,
    clip: &ClipSpace,
    width: u32,
    height: u32,
    radius: f64,
    neutral: bool,
) -> Vec<Mark> {
    let mut out: Vec<Mark> = scene
        .samples
        .iter()
        .filter_map(|m| {
            let h = clip.to_clip(m.position);
            if !(h.is_finite() && h.z > clip.near()) {
                return None;
            }
            let c = DVec2::new(h.x / h.w, h.y / h.w);
            let inside = c.x >= 0.0 && c.y >= 0.0 && c.x < width as f64 && c.y < height as f64;
            if !inside {
                return None;
            }
            let (x, y) = (c.x as u32, c.y as u32);
            Some(Mark {
                centre: c,
                pixel: y * width + x,
                distance: (h.z * clip.ray_factor(x, y)) as f32,
                style: look(scene, m, radius, neutral),
            })
        })
        .collect();
    out.sort_by_key(|m| m.pixel);
    out
}

/// Draws `marks`, farthest first, each scaled by the light that reaches the eye from its
/// depth: `depths[k]` is the optical depth of the media in front of `marks[k]`.
pub fn draw(canvas: &mut Canvas<'_>, marks: &[Mark], depths: &[f32]) {
    let mut order: Vec<usize> = (0..marks.len()).collect();
    order.sort_by(|&a, &b| marks[b].distance.total_cmp(&marks[a].distance));
    for k in order {
        let m = &marks[k];
        let t = depths
            .get(k)
            .map(|&d| f64::from((-d).exp()))
            .filter(|t| t.is_finite())
            .unwrap_or(1.0);
        let style = MarkerStyle {
            radius: m.style.radius * (SMALLEST + (1.0 - SMALLEST) * t),
            ..m.style
        };
        canvas.marker(m.centre, &style);
    }
}
