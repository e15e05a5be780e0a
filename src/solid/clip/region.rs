//! Convex regions as intersections of half-spaces, and the spinel prism as one of them.

use glam::{DMat3, DVec3};

use crate::composition::prism::{AL, CR, FE3};
use crate::solid::Aabb;

/// The closed half-space {p : normal·p ≤ offset}.
///
/// # Guarantees
/// `normal` is a finite unit vector and `offset` finite (see [`HalfSpace::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// Outward unit normal of the bounding plane.
    pub normal: DVec3,
    /// Signed distance of the bounding plane from the origin along `normal`, prism units.
    pub offset: f64,
}

impl HalfSpace {
    /// The half-space {p : n·p ≤ d}, with n normalised (and d scaled with it); `None` when n
    /// has no direction or either is not finite.
    pub fn new(normal: DVec3, offset: f64) -> Option<HalfSpace> {
        let length = normal.length();
        (length > 0.0 && length.is_finite() && offset.is_finite()).then(|| HalfSpace {
            normal: normal / length,
            offset: offset / length,
        })
    }

    /// Signed distance of `p` from the bounding plane: negative inside, positive outside.
    #[inline]
    pub fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// How far the region solids are clipped to ([`ConvexPolyhedron::clip_region`]) reaches
/// past each face of the prism, prism units: about 16 float32 steps at unit scale.
pub const CLIP_MARGIN: f64 = 1e-6;

/// A convex region: the intersection of closed half-spaces (faces included).
///
/// # Guarantees
/// At least one half-space; each as [`HalfSpace`] guarantees.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolyhedron {
    faces: Vec<HalfSpace>,
}

impl ConvexPolyhedron {
    /// The intersection of `faces`; `None` when there are none.
    pub fn new(faces: Vec<HalfSpace>) -> Option<ConvexPolyhedron> {
        (!faces.is_empty()).then_some(ConvexPolyhedron { faces })
    }

    /// The spinel prism (DESIGN.md §2): the base triangle Al (0, 0), Cr (1, 0),
    /// Fe³⁺ (½, √3⁄2) times 0 ≤ z ≤ 1. Faces in the order Al–Cr (Fe³⁺ = 0), Cr–Fe³⁺ (Al = 0),
    /// Fe³⁺–Al (Cr = 0), z = 0 (Mg end), z = 1 (Fe²⁺ end).
    pub fn prism() -> ConvexPolyhedron {
        // The outward normal of the counter-clockwise base edge a → b.
        let edge = |a: glam::DVec2, b: glam::DVec2| {
            let n = DVec3::new(b.y - a.y, a.x - b.x, 0.0);
            let n = n / n.length();
            HalfSpace {
                normal: n,
                offset: n.x * a.x + n.y * a.y,
            }
        };
        // The Al–Cr edge gives the exact plane y = 0: a composition with Fe³⁺ = 0 lies on it.
        ConvexPolyhedron {
            faces: vec![
                edge(AL, CR),
                edge(CR, FE3),
                edge(FE3, AL),
                HalfSpace {
                    normal: DVec3::NEG_Z,
                    offset: 0.0,
                },
                HalfSpace {
                    normal: DVec3::Z,
                    offset: 1.0,
                },
            ],
        }
    }

    /// The region every solid is clipped to: the prism grown by [`CLIP_MARGIN`] on every face.
    ///
    /// A composition exactly on a face (Fe³⁺ = 0 after clamping is common in real data) then
    /// lies strictly inside the clipped solid, not on its cut, so any inside test agrees that
    /// it is inside — a float32 ray-parity test such as Embree's included — while the volume
    /// the margin adds (at most the solid's area on the faces × 1e-6) stays below every
    /// volume's stated error.
    pub fn clip_region() -> ConvexPolyhedron {
        Self::prism().grown(CLIP_MARGIN)
    }

    /// Every face moved `distance` prism units outward (inward when negative).
    pub fn grown(&self, distance: f64) -> ConvexPolyhedron {
        let faces = self.faces.iter().map(|h| HalfSpace {
            normal: h.normal,
            offset: h.offset + distance,
        });
        ConvexPolyhedron {
            faces: faces.collect(),
        }
    }

    pub fn faces(&self) -> &[HalfSpace] {
        &self.faces
    }

    /// Whether `p` lies inside, allowing `tolerance` prism units outside each face.
    pub fn contains(&self, p: DVec3, tolerance: f64) -> bool {
        self.faces.iter().all(|h| h.distance(p) <= tolerance)
    }

    /// Whether the whole of box `b` lies inside (faces included): every corner does. An empty
    /// box does.
    pub fn holds_box(&self, b: Aabb) -> bool {
        b.is_empty()
            || (0..8).all(|k| {
                let pick = |bit: usize, lo: f64, hi: f64| if k >> bit & 1 == 1 { hi } else { lo };
                let corner = DVec3::new(
                    pick(0, b.min.x, b.max.x),
                    pick(1, b.min.y, b.max.y),
                    pick(2, b.min.z, b.max.z),
                );
                self.contains(corner, 0.0)
            })
    }

    /// The parameters [t₀, t₁] ⊂ [lo, hi] of the points `origin + t·direction` inside the
    /// region (faces included), or `None` when there are none. A direction parallel to a face
    /// keeps all or nothing of the line, by the side `origin` lies on.
    pub fn line_interval(
        &self,
        origin: DVec3,
        direction: DVec3,
        lo: f64,
        hi: f64,
    ) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (lo, hi);
        for h in &self.faces {
            let (num, den) = (-h.distance(origin), h.normal.dot(direction));
            if den > 0.0 {
                t1 = t1.min(num / den);
            } else if den < 0.0 {
                t0 = t0.max(num / den);
            } else if num < 0.0 {
                return None;
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }

    /// The region's corners: every point where three faces meet that lies inside the rest
    /// (to 1e-9 prism units). Empty for an empty or unbounded region without corners.
    pub fn corners(&self) -> Vec<DVec3> {
        let f = &self.faces;
        let mut corners: Vec<DVec3> = Vec::new();
        for i in 0..f.len() {
            for j in i + 1..f.len() {
                for k in j + 1..f.len() {
                    let m = DMat3::from_cols(f[i].normal, f[j].normal, f[k].normal).transpose();
                    if m.determinant().abs() < 1e-12 {
                        continue;
                    }
                    let p = m.inverse() * DVec3::new(f[i].offset, f[j].offset, f[k].offset);
                    if p.is_finite()
                        && self.contains(p, 1e-9)
                        && !corners.iter().any(|c| c.distance(p) < 1e-9)
                    {
                        corners.push(p);
                    }
                }
            }
        }
        corners
    }

    /// Bounds of the region's corners (empty when it has none).
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.corners())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::composition::prism::PRISM;

    #[test]
    fn the_prism_region_is_the_prism() {
        let region = ConvexPolyhedron::prism();
        let mut corners = region.corners();
        assert_eq!(corners.len(), 6);
        for c in PRISM.corners {
            let k = corners
                .iter()
                .position(|p| p.distance(c.position) < 1e-15)
                .unwrap_or_else(|| panic!("{} missing", c.name));
            corners.swap_remove(k);
        }
        // A composition with Fe³⁺ = 0 lies exactly on a face, and counts as inside.
        assert!(region.contains(DVec3::new(0.37, 0.0, 0.5), 0.0));
        for k in 0..200 {
            let p = DVec3::new(
                (k as f64 * 0.618_034).fract() * 1.4 - 0.2,
                (k as f64 * 0.414_214).fract() * 1.2 - 0.2,
                (k as f64 * 0.732_051).fract() * 1.4 - 0.2,
            );
            assert_eq!(region.contains(p, 1e-12), PRISM.contains(p, 1e-12), "{p}");
        }
        let b = region.bounds();
        assert!((b.max - DVec3::new(1.0, 0.75f64.sqrt(), 1.0)).length() < 1e-15);
        assert!(b.min.length() < 1e-15);
    }

    #[test]
    fn the_clip_region_holds_the_faces_strictly() {
        let region = ConvexPolyhedron::clip_region();
        // On the Fe³⁺-free face, on the Al–Cr edge at z = 1: strictly inside, with margin.
        for p in [DVec3::new(0.37, 0.0, 0.5), DVec3::new(1.0, 0.0, 1.0)] {
            assert!(region.contains(p, -0.9 * CLIP_MARGIN), "{p}");
        }
        assert!(!region.contains(DVec3::new(0.37, -1.1 * CLIP_MARGIN, 0.5), 0.0));
        let b = region.bounds();
        assert!(
            (b.min.z + CLIP_MARGIN).abs() < 1e-15 && (b.max.z - 1.0 - CLIP_MARGIN).abs() < 1e-15
        );
    }

    #[test]
    fn lines_enter_and_leave_through_the_faces() {
        let region = ConvexPolyhedron::prism();
        let inf = f64::INFINITY;
        // Up through the base's centroid.
        let (t0, t1) = region
            .line_interval(DVec3::new(0.5, 0.3, -0.5), DVec3::Z, -inf, inf)
            .unwrap();
        assert!((t0 - 0.5).abs() < 1e-15 && (t1 - 1.5).abs() < 1e-15);
        // Across the Cr–Fe³⁺ face: the exit lies on it.
        let (a, d) = (DVec3::new(0.3, 0.2, 0.5), DVec3::X);
        let (_, t1) = region.line_interval(a, d, 0.0, inf).unwrap();
        assert!(region.faces()[1].distance(a + d * t1).abs() < 1e-15);
        // Parallel to a face: inside it (on the face counts) or outside it.
        let (t0, t1) = region
            .line_interval(DVec3::new(0.2, 0.0, 0.5), DVec3::X, -inf, inf)
            .unwrap();
        assert!((t0 + 0.2).abs() < 1e-15 && (t1 - 0.8).abs() < 1e-15);
        assert!(region
            .line_interval(DVec3::new(0.2, -1e-9, 0.5), DVec3::X, -inf, inf)
            .is_none());
        // Missing it, and a window that ends before it.
        assert!(region
            .line_interval(DVec3::new(2.0, 2.0, 0.5), DVec3::Z, -inf, inf)
            .is_none());
        assert!(region
            .line_interval(DVec3::new(0.5, 0.3, -0.5), DVec3::Z, 0.0, 0.25)
            .is_none());
    }

    #[test]
    fn boxes_are_held_when_every_corner_is() {
        let region = ConvexPolyhedron::prism();
        let b = |min: [f64; 3], max: [f64; 3]| Aabb {
            min: DVec3::from_array(min),
            max: DVec3::from_array(max),
        };
        assert!(region.holds_box(b([0.4, 0.0, 0.0], [0.6, 0.3, 1.0])));
        assert!(!region.holds_box(b([0.4, -1e-9, 0.2], [0.6, 0.3, 0.8])));
        // Its base inside, a corner past the Cr–Fe³⁺ face.
        assert!(!region.holds_box(b([0.5, 0.1, 0.2], [0.9, 0.5, 0.8])));
        assert!(region.holds_box(Aabb::EMPTY));
    }

    #[test]
    fn half_spaces_are_normalised_or_refused() {
        let h = HalfSpace::new(DVec3::new(0.0, 0.0, 2.0), 4.0).unwrap();
        assert_eq!((h.normal, h.offset), (DVec3::Z, 2.0));
        assert!(HalfSpace::new(DVec3::ZERO, 1.0).is_none());
        assert!(HalfSpace::new(DVec3::X, f64::NAN).is_none());
        assert!(ConvexPolyhedron::new(vec![]).is_none());
    }
}
