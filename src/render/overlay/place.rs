//! Placing labels so that none overlaps another: each label is a box near its anchor, on the
//! side its direction says; a box that would touch one placed already, or leave the area, is
//! moved further out along that direction or slid across it, and left out if no place is
//! free. One placer serves the PNG (pixels) and the terminal (cells, one row high).

use glam::DVec2;

/// An axis-aligned box, `min` the top-left corner (y down), in the units of its placer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: DVec2,
    pub max: DVec2,
}

impl Bounds {
    pub fn new(min: DVec2, max: DVec2) -> Bounds {
        Bounds { min, max }
    }

    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// Whether the two overlap once each is grown by `margin` on every side.
    fn touches(&self, o: &Bounds, margin: DVec2) -> bool {
        self.min.x < o.max.x + margin.x
            && o.min.x < self.max.x + margin.x
            && self.min.y < o.max.y + margin.y
            && o.min.y < self.max.y + margin.y
    }

    fn within(&self, area: &Bounds) -> bool {
        self.min.cmpge(area.min).all() && self.max.cmple(area.max).all()
    }
}

/// Where a label wants to go: `size` (its box) placed `gap` beyond `anchor` along the unit
/// direction `away`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wish {
    pub anchor: DVec2,
    pub away: DVec2,
    pub gap: f64,
    pub size: DVec2,
}

/// Boxes placed so far inside an area.
#[derive(Debug, Clone)]
pub struct Placer {
    area: Bounds,
    /// The least space kept between two boxes, along x and y.
    margin: DVec2,
    /// Whether boxes go on whole units (a terminal's cells).
    snap: bool,
    taken: Vec<Bounds>,
}

/// How many steps out along a label's direction, and across it each way, a placer tries.
const STEPS: i32 = 3;

impl Placer {
    pub fn new(area: Bounds, margin: DVec2) -> Placer {
        Placer {
            area,
            margin,
            snap: false,
            taken: Vec::new(),
        }
    }

    /// A placer whose boxes start on whole units (cells): for an area and box sizes of whole
    /// units, every box it places covers whole cells.
    pub fn on_grid(area: Bounds, margin: DVec2) -> Placer {
        Placer {
            snap: true,
            ..Placer::new(area, margin)
        }
    }

    /// Keeps `b` free of labels (a legend, a status line).
    pub fn block(&mut self, b: Bounds) {
        self.taken.push(b);
    }

    /// Whether `b` is free: inside the area and clear of every box taken.
    pub fn is_free(&self, b: &Bounds) -> bool {
        b.within(&self.area) && !self.taken.iter().any(|t| t.touches(b, self.margin))
    }

    /// The box for `wish`, now taken, or `None` when no place near its anchor is free.
    ///
    /// The candidates, in order: the box whose edge lies `gap` beyond the anchor along
    /// `away`; then, for k = 1 … 3, that box pushed out by k of its own extents along `away`,
    /// and slid by k extents across it either way. A candidate that leaves the area is first
    /// moved back inside it (a label for a point near or past the image's edge goes along the
    /// edge).
    pub fn place(&mut self, wish: &Wish) -> Option<Bounds> {
        let Wish {
            anchor,
            away,
            gap,
            size,
        } = *wish;
        if !(anchor.is_finite() && away.is_finite()) {
            return None;
        }
        let across = DVec2::new(-away.y, away.x);
        let extent = |d: DVec2| d.x.abs() * size.x + d.y.abs() * size.y;
        let reach = 0.5 * extent(away);
        let first = anchor + away * (gap + reach);
        let (out, side) = (extent(away), extent(across));
        let mut candidates = vec![first];
        for k in 1..=STEPS {
            let k = f64::from(k);
            candidates.push(first + away * (k * out));
            candidates.push(first + across * (k * side));
            candidates.push(first - across * (k * side));
        }
        let found = candidates
            .into_iter()
            .map(|c| {
                let min = c - 0.5 * size;
                let min = if self.snap { min.round() } else { min };
                self.inside(Bounds::new(min, min + size))
            })
            .find(|b| self.is_free(b))?;
        self.taken.push(found);
        Some(found)
    }

    /// `b` moved the least distance that puts it inside the area (as far as it fits).
    fn inside(&self, b: Bounds) -> Bounds {
        let shift = |lo: f64, hi: f64, a: f64, z: f64| {
            if lo < a {
                a - lo
            } else if hi > z {
                (z - hi).max(a - lo)
            } else {
                0.0
            }
        };
        let d = DVec2::new(
            shift(b.min.x, b.max.x, self.area.min.x, self.area.max.x),
            shift(b.min.y, b.max.y, self.area.min.y, self.area.max.y),
        );
        Bounds::new(b.min + d, b.max + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area() -> Placer {
        Placer::new(
            Bounds::new(DVec2::ZERO, DVec2::new(100.0, 50.0)),
            DVec2::new(1.0, 0.0),
        )
    }

    fn wish(anchor: DVec2, away: DVec2) -> Wish {
        Wish {
            anchor,
            away,
            gap: 1.0,
            size: DVec2::new(10.0, 1.0),
        }
    }

    #[test]
    fn a_free_label_goes_beyond_its_anchor() {
        let mut p = area();
        let b = p.place(&wish(DVec2::new(50.0, 20.0), DVec2::X)).unwrap();
        assert_eq!(b.min, DVec2::new(51.0, 19.5));
    }

    #[test]
    fn two_labels_at_one_point_never_overlap() {
        // The two ends of an edge seen end-on project to one point: the second label moves.
        let mut p = area();
        let at = DVec2::new(50.0, 20.0);
        let a = p.place(&wish(at, DVec2::X)).unwrap();
        let b = p.place(&wish(at, DVec2::X)).unwrap();
        assert!(!a.touches(&b, DVec2::new(1.0, 0.0)), "{a:?} {b:?}");
        for _ in 0..20 {
            if let Some(c) = p.place(&wish(at, DVec2::X)) {
                assert!(!c.touches(&a, DVec2::ZERO) && !c.touches(&b, DVec2::ZERO));
            }
        }
    }

    #[test]
    fn labels_stay_inside_and_off_blocked_boxes() {
        let mut p = area();
        p.block(Bounds::new(DVec2::new(0.0, 49.0), DVec2::new(100.0, 50.0)));
        // Past the right edge and on the blocked bottom row: moved inside, above the block.
        let b = p.place(&wish(DVec2::new(120.0, 49.5), DVec2::X)).unwrap();
        assert!(b.max.x <= 100.0 && b.max.y <= 49.0, "{b:?}");
        assert!(p
            .place(&wish(DVec2::new(f64::NAN, 0.0), DVec2::X))
            .is_none());
    }
}
