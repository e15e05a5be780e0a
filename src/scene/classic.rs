//! The classic views of the spinel prism: orthographic, straight onto the base or onto one of
//! its three side faces, so the picture reads as the diagrams of the literature.
//!
//! - the base from straight above: the trivalent Cr–Al–Fe³⁺ triangle of Stevens (1944), Al at
//!   the lower left, Cr at the lower right, Fe³⁺ at the top (every Fe2# seen at once);
//! - each side face from outside, Fe2# upwards (0, the Mg end, at the bottom): the Al–Cr face
//!   (Fe³⁺ = 0) reads Cr# across against Fe2#, the Cr–Fe³⁺ face (Al = 0) and the Fe³⁺–Al face
//!   (Cr = 0) go on round the prism.

use glam::{DVec2, DVec3};

use super::camera::{Camera, Projection};
use crate::composition::prism::{AL, CR, FE3};

/// Room around the prism's base or face in a classic view, as a factor on its extent: 1.3
/// leaves 11.5 % of the picture on either side, enough for the corner labels (an end member's
/// formula, 7 cells) down to a picture 60 cells wide.
const MARGIN: f64 = 1.3;
/// How far from what it looks at the eye is put (prism units; orthographic: any distance
/// outside the prism gives the same picture).
const EYE_DISTANCE: f64 = 3.0;

/// One of the classic views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClassicView {
    /// The base from straight above (Stevens's triangle).
    Base,
    /// The side face Al–Cr (Fe³⁺ = 0).
    FaceAlCr,
    /// The side face Cr–Fe³⁺ (Al = 0).
    FaceCrFe3,
    /// The side face Fe³⁺–Al (Cr = 0).
    FaceFe3Al,
}

impl ClassicView {
    /// In the order `v` steps through them.
    pub const ALL: [ClassicView; 4] = [
        ClassicView::Base,
        ClassicView::FaceAlCr,
        ClassicView::FaceCrFe3,
        ClassicView::FaceFe3Al,
    ];

    /// The next view, `None` after the last (back to the free orbit).
    pub fn next(self) -> Option<ClassicView> {
        let k = Self::ALL.iter().position(|&v| v == self)?;
        Self::ALL.get(k + 1).copied()
    }

    /// How the status line names it.
    pub fn name(self) -> &'static str {
        match self {
            ClassicView::Base => "base Cr–Al–Fe³⁺",
            ClassicView::FaceAlCr => "face Al–Cr: Cr# × Fe2#",
            ClassicView::FaceCrFe3 => "face Cr–Fe³⁺",
            ClassicView::FaceFe3Al => "face Fe³⁺–Al",
        }
    }

    /// The orthographic camera of this view at a pixel size: the base or face fills the
    /// picture but for [`MARGIN`] at zoom 1, larger by `zoom`.
    pub fn camera(self, width: u32, height: u32, zoom: f64) -> Camera {
        let aspect = width.max(1) as f64 / height.max(1) as f64;
        let zoom = if zoom.is_finite() && zoom > 0.0 {
            zoom
        } else {
            1.0
        };
        let (target, forward, up, extent) = match self {
            ClassicView::Base => {
                let centre = (AL.min(CR).min(FE3) + AL.max(CR).max(FE3)) * 0.5;
                let size = AL.max(CR).max(FE3) - AL.min(CR).min(FE3);
                (
                    DVec3::new(centre.x, centre.y, 0.5),
                    DVec3::NEG_Z,
                    DVec3::Y,
                    size,
                )
            }
            ClassicView::FaceAlCr => face(AL, CR),
            ClassicView::FaceCrFe3 => face(CR, FE3),
            ClassicView::FaceFe3Al => face(FE3, AL),
        };
        // Fit both sides: the height, or the width over the aspect.
        let ortho_height = MARGIN * extent.y.max(extent.x / aspect) / zoom;
        Camera {
            eye: target - forward * EYE_DISTANCE,
            target,
            up,
            fov_y_deg: super::OrbitView::FOV_Y_DEG,
            width,
            height,
            projection: Projection::Orthographic,
            ortho_height,
        }
    }
}

/// The face over the base edge from `left` to `right` (counter-clockwise round the base),
/// looked at from outside: its centre, the view direction, up (+z), and its extent (edge
/// length × the prism's height of 1).
fn face(left: DVec2, right: DVec2) -> (DVec3, DVec3, DVec3, DVec2) {
    let along = right - left;
    let mid = (left + right) * 0.5;
    // The base runs counter-clockwise, so its outward normal is the edge turned clockwise;
    // the eye is outside, looking in.
    let outward = DVec2::new(along.y, -along.x).normalize();
    (
        DVec3::new(mid.x, mid.y, 0.5),
        DVec3::new(-outward.x, -outward.y, 0.0),
        DVec3::Z,
        DVec2::new(along.length(), 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::composition::PRISM;

    /// Pixel x and y of a prism point.
    fn at(c: &Camera, p: DVec3) -> (f64, f64) {
        let (x, y, depth) = c.project(p);
        assert!(depth > 0.0);
        (x, y)
    }

    #[test]
    fn the_base_view_is_the_triangle_with_fe3_on_top() {
        let c = ClassicView::Base.camera(300, 200, 1.0);
        assert!(c.validate().is_ok());
        let al = at(&c, DVec3::new(AL.x, AL.y, 0.0));
        let cr = at(&c, DVec3::new(CR.x, CR.y, 0.0));
        let fe3 = at(&c, DVec3::new(FE3.x, FE3.y, 1.0));
        assert!((al.1 - cr.1).abs() < 1e-9 && al.0 < cr.0);
        assert!(fe3.1 < al.1, "Fe³⁺ at the top");
        // Straight down: the two ends of a vertical edge fall on one pixel.
        let top = at(&c, DVec3::new(CR.x, CR.y, 1.0));
        assert!((top.0 - cr.0).abs() < 1e-9 && (top.1 - cr.1).abs() < 1e-9);
        // The triangle fills the height but for the margin.
        let span = (al.1 - fe3.1) / 200.0;
        assert!((span - 1.0 / MARGIN).abs() < 1e-9, "{span}");
    }

    #[test]
    fn each_face_is_seen_straight_on_from_outside() {
        for (view, left, right) in [
            (ClassicView::FaceAlCr, AL, CR),
            (ClassicView::FaceCrFe3, CR, FE3),
            (ClassicView::FaceFe3Al, FE3, AL),
        ] {
            // A tall picture: the width decides.
            let c = view.camera(100, 300, 1.0);
            assert!(c.validate().is_ok());
            let p = |b: DVec2, z: f64| at(&c, DVec3::new(b.x, b.y, z));
            let (l0, l1, r0) = (p(left, 0.0), p(left, 1.0), p(right, 0.0));
            assert!(l0.0 < r0.0, "{view:?}: left on the left");
            assert!((l0.0 - l1.0).abs() < 1e-9, "{view:?}: straight on");
            assert!(l1.1 < l0.1, "{view:?}: Fe2# upwards");
            assert!(((r0.0 - l0.0) / 100.0 - 1.0 / MARGIN).abs() < 1e-9);
            // The third corner is behind the face, on the far side from the eye.
            let (_, _, near) = c.project(DVec3::new(left.x, left.y, 0.5));
            let third = PRISM.corners.iter().map(|k| c.project(k.position).2);
            assert!(third.fold(f64::MIN, f64::max) > near);
        }
    }

    #[test]
    fn views_cycle_back_to_the_orbit() {
        let mut v = Some(ClassicView::Base);
        let mut seen = 0;
        while let Some(view) = v {
            seen += 1;
            v = view.next();
        }
        assert_eq!(seen, ClassicView::ALL.len());
    }

    #[test]
    fn zoom_narrows_the_view() {
        let a = ClassicView::FaceAlCr.camera(200, 100, 1.0);
        let b = ClassicView::FaceAlCr.camera(200, 100, 2.0);
        assert!((a.ortho_height / b.ortho_height - 2.0).abs() < 1e-12);
    }
}
