//! The selected sample's ring, drawn into the view's picture (not into saved PNGs) so every
//! graphics shows it: a white ring edged in black, around the marker, over everything.

use crate::render::overlay::Sizes;
use crate::render::Frame;

const WHITE: [u8; 4] = [255, 255, 255, 255];
const BLACK: [u8; 4] = [0, 0, 0, 255];

/// The ring's radius in pixels for a picture `height` pixels tall: twice the marker's, and
/// at least 3 so a half-block picture shows it.
pub fn ring_radius(height: u32) -> f64 {
    (2.0 * Sizes::for_height(height).icon_radius).max(3.0)
}

/// Draws a ring of `radius` pixels about `centre` (pixel coordinates, x right, y down) into
/// `frame`: white along the radius, black a pixel inside and outside it. Parts outside the
/// picture are left out.
pub fn ring(frame: &mut Frame, centre: (f64, f64), radius: f64) {
    let (w, h) = (frame.width as i64, frame.height as i64);
    let reach = radius + 2.0;
    let (x0, x1) = (
        (centre.0 - reach).floor() as i64,
        (centre.0 + reach).ceil() as i64,
    );
    let (y0, y1) = (
        (centre.1 - reach).floor() as i64,
        (centre.1 + reach).ceil() as i64,
    );
    for y in y0.max(0)..y1.min(h) {
        for x in x0.max(0)..x1.min(w) {
            let d =
                ((x as f64 + 0.5 - centre.0).powi(2) + (y as f64 + 0.5 - centre.1).powi(2)).sqrt();
            let off = (d - radius).abs();
            let color = if off <= 0.6 {
                WHITE
            } else if off <= 1.6 {
                BLACK
            } else {
                continue;
            };
            let k = 4 * (y * w + x) as usize;
            frame.rgba[k..k + 4].copy_from_slice(&color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderStats;

    #[test]
    fn the_ring_is_white_on_its_radius_and_leaves_the_centre() {
        let (w, h) = (40u32, 30u32);
        let mut frame = Frame {
            width: w,
            height: h,
            rgba: vec![100; (4 * w * h) as usize].into(),
            solids: 0,
            thickness: vec![0.0; (w * h) as usize].into(),
            color_top: None,
            stats: RenderStats::default(),
        };
        ring(&mut frame, (20.0, 15.0), 6.0);
        assert_eq!(frame.pixel(19, 14), [100; 4], "the marker stays visible");
        assert_eq!(frame.pixel(25, 14), WHITE);
        assert_eq!(frame.pixel(14, 14), WHITE);
        assert_eq!(frame.pixel(19, 20), WHITE);
        assert_eq!(frame.pixel(27, 14), BLACK);
        assert_eq!(frame.pixel(0, 0), [100; 4]);
        // Off the picture's edge: no panic, the part inside drawn.
        ring(&mut frame, (0.0, 0.0), 4.0);
        assert_eq!(frame.pixel(3, 0), WHITE);
    }
}
