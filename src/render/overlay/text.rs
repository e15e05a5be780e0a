//! Text from the embedded DejaVu Sans (data/fonts, Bitstream Vera licence), drawn with
//! ab_glyph: corner labels in the view and the legend. DejaVu has the subscript digits of
//! formulas such as FeCr₂O₄.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};

static FONT_BYTES: &[u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");

/// The embedded font, parsed once; `None` only if the embedded file were corrupt.
fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// Extent of a line of text at a pixel size: advance width, ascent above and descent below the
/// baseline (pixels, both positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextExtent {
    pub width: f64,
    pub ascent: f64,
    pub descent: f64,
}

/// Measures `text` at `px` pixels (the font's em height).
pub fn measure(text: &str, px: f64) -> TextExtent {
    let Some(f) = font() else {
        return TextExtent {
            width: 0.0,
            ascent: 0.0,
            descent: 0.0,
        };
    };
    let sf = f.as_scaled(PxScale::from(px as f32));
    let mut width = 0.0;
    let mut last: Option<GlyphId> = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = last {
            width += sf.kern(p, id);
        }
        width += sf.h_advance(id);
        last = Some(id);
    }
    TextExtent {
        width: width as f64,
        ascent: sf.ascent() as f64,
        descent: -sf.descent() as f64,
    }
}

/// Draws `text` at `px` pixels with its baseline starting at (x, y) (pixels, y down), calling
/// `plot(column, row, coverage)` for every touched pixel (coverage in (0, 1]; a pixel may be
/// reported once per glyph that touches it).
pub fn draw(text: &str, px: f64, x: f64, y: f64, mut plot: impl FnMut(i64, i64, f32)) {
    let Some(f) = font() else {
        return;
    };
    let scale = PxScale::from(px as f32);
    let sf = f.as_scaled(scale);
    let mut pen = x as f32;
    let mut last: Option<GlyphId> = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = last {
            pen += sf.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(pen, y as f32));
        if let Some(outline) = f.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                if cov > 0.0 {
                    plot(
                        b.min.x as i64 + gx as i64,
                        b.min.y as i64 + gy as i64,
                        cov.min(1.0),
                    );
                }
            });
        }
        pen += sf.h_advance(id);
        last = Some(id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formulas_have_their_subscripts() {
        let f = font().expect("embedded font parses");
        for c in "MgAl₂O₄ FeCr₂O₄ Fe₃O₄".chars() {
            assert_ne!(f.glyph_id(c).0, 0, "no glyph for {c:?}");
        }
        let e = measure("FeCr₂O₄", 20.0);
        assert!(
            e.width > 40.0 && e.width < 120.0 && e.ascent > 10.0,
            "{e:?}"
        );
        let mut ink = 0.0;
        draw("FeCr₂O₄", 20.0, 2.0, 20.0, |x, y, c| {
            assert!((0..130).contains(&x) && (0..30).contains(&y), "{x} {y}");
            ink += c;
        });
        assert!(ink > 50.0);
    }
}
