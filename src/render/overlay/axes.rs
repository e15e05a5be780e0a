//! What tells a reader where a view's points lie in the prism: the corners' formulas, an
//! arrow and formula at the image's edge for each corner out of view, and ticks with values
//! on three edges (Cr# along Al–Cr, Fe3# along Al–Fe³⁺, Fe2# up a vertical edge), at the
//! quarters. Made in the image's pixels from the camera alone; the PNG draws them in pixels
//! and the terminal in cells, each placing the labels so that none overlaps another
//! ([`super::place`]).

use glam::{DVec2, DVec3, DVec4};

use crate::composition::PRISM;
use crate::scene::Camera;

/// What an annotation is, in the order they are placed (the first win a contested spot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// A corner in view: its formula beside it.
    Corner,
    /// A corner out of view: an arrow towards it and its formula, at the image's edge.
    OffScreen,
    /// The middle tick of an edge, with the name of its ratio (`Cr# 0.5`).
    MajorTick,
    /// The other ticks (`0.25`, `0.75`).
    Tick,
}

/// One label, and for a tick its mark.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    pub kind: Kind,
    pub text: String,
    /// The point (pixels, y down) the label belongs beside.
    pub anchor: DVec2,
    /// Which way from the anchor the label goes (a unit vector in pixels).
    pub away: DVec2,
    /// A tick's mark: from the point on the edge to the anchor.
    pub mark: Option<[DVec2; 2]>,
}

/// The tick values along each edge.
pub const TICKS: [f64; 3] = [0.25, 0.5, 0.75];

/// The three ratios and the edges (index pairs into `PRISM.corners`, from the ratio's 0 to
/// its 1) that carry them.
const AXES: [(&str, &[(usize, usize)]); 3] = [
    ("Cr#", &[(0, 1), (3, 4)]),
    ("Fe3#", &[(0, 2), (3, 5)]),
    ("Fe2#", &[(0, 3), (1, 4), (2, 5)]),
];

/// Sizes of the annotations, pixels.
#[derive(Debug, Clone, Copy)]
pub struct Metrics {
    /// Length of a tick's mark.
    pub tick: f64,
    /// The least distance on screen between an edge's first and last tick: edges seen more
    /// end-on than this carry no ticks.
    pub min_spacing: f64,
}

/// A camera's projection to pixels, with points behind the eye told apart.
struct Screen<'a> {
    camera: &'a Camera,
    size: DVec2,
}

impl Screen<'_> {
    /// Pixel position of `p`, if it lies in front of the eye.
    fn at(&self, p: DVec3) -> Option<DVec2> {
        let (x, y, depth) = self.camera.project(p);
        let near = match self.camera.projection {
            crate::scene::Projection::Perspective => 1e-6,
            crate::scene::Projection::Orthographic => f64::NEG_INFINITY,
        };
        (depth > near && x.is_finite() && y.is_finite()).then(|| DVec2::new(x, y))
    }

    fn shows(&self, q: DVec2) -> bool {
        q.cmpge(DVec2::ZERO).all() && q.cmple(self.size).all()
    }

    /// The direction on screen (y down) from the image's centre towards `p`, in front of the
    /// eye or not.
    fn towards(&self, p: DVec3) -> Option<DVec2> {
        let centre = 0.5 * self.size;
        let d = match self.at(p) {
            Some(q) => q - centre,
            None => {
                let v = self.camera.view_matrix() * DVec4::from((p, 1.0));
                DVec2::new(v.x, -v.y)
            }
        };
        (d.length() > 1e-9).then(|| d.normalize())
    }

    /// Where the ray from the image's centre along `dir` leaves the image inset by `inset`.
    fn edge_point(&self, dir: DVec2, inset: f64) -> DVec2 {
        let centre = 0.5 * self.size;
        let half = (0.5 * self.size - DVec2::splat(inset)).max(DVec2::ZERO);
        let t = |h: f64, d: f64| {
            if d.abs() < 1e-12 {
                f64::INFINITY
            } else {
                h / d.abs()
            }
        };
        centre + dir * t(half.x, dir.x).min(t(half.y, dir.y))
    }
}

/// An arrow pointing along `dir` (y down), one of eight.
fn arrow(dir: DVec2) -> char {
    const ARROWS: [char; 8] = ['→', '↘', '↓', '↙', '←', '↖', '↑', '↗'];
    let sector = (dir.y.atan2(dir.x) / std::f64::consts::FRAC_PI_4).round();
    ARROWS[(sector as i64).rem_euclid(8) as usize]
}

/// The annotations of `camera`'s view, in the order to place them ([`Kind`]'s).
pub fn annotations(camera: &Camera, metrics: Metrics) -> Vec<Annotation> {
    let screen = Screen {
        camera,
        size: DVec2::new(camera.width as f64, camera.height as f64),
    };
    // Labels go away from the prism's centre on screen (or the image's, if it is behind).
    let centre = screen.at(PRISM.centre()).unwrap_or(0.5 * screen.size);
    let mut out = Vec::new();
    for corner in &PRISM.corners {
        match screen.at(corner.position).filter(|&q| screen.shows(q)) {
            Some(q) => {
                let away = (q - centre).try_normalize().unwrap_or(DVec2::NEG_Y);
                out.push(Annotation {
                    kind: Kind::Corner,
                    text: corner.formula.to_string(),
                    anchor: q,
                    away,
                    mark: None,
                });
            }
            None => {
                let Some(dir) = screen.towards(corner.position) else {
                    continue;
                };
                out.push(Annotation {
                    kind: Kind::OffScreen,
                    text: format!("{} {}", arrow(dir), corner.formula),
                    anchor: screen.edge_point(dir, 0.0),
                    away: -dir,
                    mark: None,
                });
            }
        }
    }
    for (name, edges) in AXES {
        out.extend(ticks(&screen, centre, name, edges, metrics));
    }
    out.sort_by_key(|a| a.kind);
    out
}

/// The ticks of one ratio on the one of its `edges` that shows them best: most ticks in
/// view, then farthest from the image's centre (least in front of the data).
fn ticks(
    screen: &Screen<'_>,
    centre: DVec2,
    name: &str,
    edges: &[(usize, usize)],
    metrics: Metrics,
) -> Vec<Annotation> {
    let point = |(a, b): (usize, usize), t: f64| {
        let (a, b) = (PRISM.corners[a].position, PRISM.corners[b].position);
        a + (b - a) * t
    };
    let middle = 0.5 * screen.size;
    let best = edges
        .iter()
        .filter_map(|&edge| {
            let at: Vec<Option<DVec2>> = TICKS.iter().map(|&t| screen.at(point(edge, t))).collect();
            let (first, last) = (at[0]?, at[2]?);
            if first.distance(last) < metrics.min_spacing {
                return None;
            }
            let shown = at.iter().flatten().filter(|q| screen.shows(**q)).count();
            let spread = at[1].map_or(0.0, |q| q.distance(middle));
            (shown > 0).then_some((shown, spread, edge, at))
        })
        .max_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let Some((_, _, _, at)) = best else {
        return Vec::new();
    };
    let (Some(first), Some(last)) = (at[0], at[2]) else {
        return Vec::new();
    };
    let along = (last - first).normalize();
    let mut normal = DVec2::new(-along.y, along.x);
    let mid = at[1].unwrap_or(0.5 * (first + last));
    if (mid - centre).dot(normal) < 0.0 {
        normal = -normal;
    }
    TICKS
        .iter()
        .zip(&at)
        .filter_map(|(&t, q)| {
            let q = (*q).filter(|q| screen.shows(*q))?;
            let end = q + normal * metrics.tick;
            let major = t == 0.5;
            Some(Annotation {
                kind: if major { Kind::MajorTick } else { Kind::Tick },
                text: if major {
                    format!("{name} {t}")
                } else {
                    t.to_string()
                },
                anchor: end,
                away: normal,
                mark: Some([q, end]),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::OrbitView;

    const METRICS: Metrics = Metrics {
        tick: 6.0,
        min_spacing: 30.0,
    };

    #[test]
    fn the_whole_prism_in_view_has_its_six_corners_and_nine_ticks() {
        let camera = OrbitView::default().camera(800, 600);
        let a = annotations(&camera, METRICS);
        let count = |k: Kind| a.iter().filter(|x| x.kind == k).count();
        assert_eq!(count(Kind::Corner), 6);
        assert_eq!(count(Kind::OffScreen), 0);
        assert_eq!(count(Kind::MajorTick), 3);
        assert_eq!(count(Kind::Tick), 6);
        for name in ["Cr# 0.5", "Fe3# 0.5", "Fe2# 0.5", "0.25", "0.75"] {
            assert!(a.iter().any(|x| x.text == name), "{name}");
        }
        // Placement order: corners first.
        assert!(a.windows(2).all(|w| w[0].kind <= w[1].kind));
    }

    #[test]
    fn corners_out_of_view_point_the_way_from_the_edge() {
        // Zoomed in far on the prism's centre: every corner is out of view.
        let camera = OrbitView {
            zoom: 20.0,
            ..OrbitView::default()
        }
        .camera(400, 300);
        let a = annotations(&camera, METRICS);
        let off: Vec<&Annotation> = a.iter().filter(|x| x.kind == Kind::OffScreen).collect();
        assert_eq!(off.len(), 6);
        for x in off {
            let on_edge = x.anchor.x.abs() < 1e-6
                || (x.anchor.x - 400.0).abs() < 1e-6
                || x.anchor.y.abs() < 1e-6
                || (x.anchor.y - 300.0).abs() < 1e-6;
            assert!(on_edge, "{x:?}");
            // The label goes inwards, the arrow outwards.
            let inward = DVec2::new(200.0, 150.0) - x.anchor;
            assert!(x.away.dot(inward) > 0.0, "{x:?}");
        }
    }

    #[test]
    fn looking_down_an_edge_gives_it_no_ticks() {
        // From straight above, orthographic, the vertical edges are points: no Fe2# ticks.
        let camera = OrbitView {
            pitch_deg: 89.0,
            orthographic: true,
            ..OrbitView::default()
        }
        .camera(800, 600);
        let a = annotations(&camera, METRICS);
        assert!(!a.iter().any(|x| x.text.starts_with("Fe2#")));
        assert!(a.iter().any(|x| x.text.starts_with("Cr#")));
    }

    #[test]
    fn arrows_point_eight_ways() {
        assert_eq!(arrow(DVec2::X), '→');
        assert_eq!(arrow(DVec2::new(0.0, 1.0)), '↓');
        assert_eq!(arrow(DVec2::new(-1.0, -1.0)), '↖');
        assert_eq!(arrow(DVec2::new(1.0, -0.9)), '↗');
    }
}
