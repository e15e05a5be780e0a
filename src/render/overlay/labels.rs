//! The view's labels in pixels: the corners' formulas (and arrows to those out of view) and
//! the edges' ticks with their values ([`super::axes`]), placed so that none overlaps another
//! or a box kept free (the legend), and drawn dark on a light halo over the finished image.

use glam::DVec2;

use super::axes::{annotations, Kind, Metrics};
use super::canvas::Canvas;
use super::place::{Bounds, Placer, Wish};
use super::{style, text, Sizes};
use crate::scene::Camera;

/// Draws the labels of `camera`'s view on `canvas` (the image of that camera), clear of
/// `blocked`. Ticks' values are drawn at four fifths of the corners' size; a tick whose value
/// finds no free place is not drawn either.
pub fn draw(canvas: &mut Canvas<'_>, camera: &Camera, sizes: Sizes, blocked: &[Bounds]) {
    let px = sizes.label_px;
    let tick_px = 0.8 * px;
    let metrics = Metrics {
        tick: 0.45 * px,
        min_spacing: 4.0 * px,
    };
    let inset = DVec2::splat(2.0);
    let size = DVec2::new(canvas.width as f64, canvas.height as f64);
    let mut placer = Placer::new(Bounds::new(inset, size - inset), DVec2::splat(0.3 * px));
    for b in blocked {
        placer.block(*b);
    }
    for a in annotations(camera, metrics) {
        let px = match a.kind {
            Kind::Corner | Kind::OffScreen => px,
            Kind::MajorTick | Kind::Tick => tick_px,
        };
        let e = text::measure(&a.text, px);
        let height = e.ascent + e.descent;
        let wish = Wish {
            anchor: a.anchor,
            away: a.away,
            gap: if a.kind == Kind::OffScreen {
                0.0
            } else {
                0.3 * px
            },
            size: DVec2::new(e.width, height),
        };
        let Some(b) = placer.place(&wish) else {
            continue;
        };
        if let Some([from, to]) = a.mark {
            canvas.segment(from, to, sizes.edge_width, style::EDGE.0);
        }
        canvas.haloed_text(
            &a.text,
            px,
            b.min.x,
            b.min.y + e.ascent,
            style::LABEL,
            style::HALO,
        );
    }
}
