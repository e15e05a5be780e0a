//! Cameras: the camera JSON of DESIGN.md §11, and the orbit view the command line and the
//! terminal app steer.
//!
//! Pixel (i, j) has its centre at (i + ½, j + ½), row 0 at the top; its ray passes through that
//! centre. Units are prism units and degrees.

use std::path::Path;

use glam::{DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

use crate::composition::PRISM;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Projection {
    Perspective,
    Orthographic,
}

/// A camera in the interchange format of §11.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    #[serde(default = "default_fov")]
    pub fov_y_deg: f64,
    pub width: u32,
    pub height: u32,
    #[serde(default = "default_projection")]
    pub projection: Projection,
    /// Height of the view in prism units (orthographic only).
    #[serde(default = "default_ortho_height")]
    pub ortho_height: f64,
}

fn default_fov() -> f64 {
    35.0
}
fn default_projection() -> Projection {
    Projection::Perspective
}
fn default_ortho_height() -> f64 {
    1.6
}

/// Why a camera cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    #[error("{path}:{line}:{column}: {message}")]
    Json {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {0}", path = .1)]
    Io(std::io::Error, String),
    #[error("camera: {0}")]
    Invalid(String),
}

impl Camera {
    /// Reads a camera JSON file; errors name the file, line and column.
    pub fn from_json_file(path: &Path) -> Result<Camera, CameraError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| CameraError::Io(e, shown.clone()))?;
        Camera::from_json_str(&shown, &text)
    }

    /// Reads a camera from JSON text; `shown` names it in messages as a file would be.
    pub fn from_json_str(shown: &str, text: &str) -> Result<Camera, CameraError> {
        let camera: Camera = serde_json::from_str(text).map_err(|e| CameraError::Json {
            path: shown.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        camera
            .validate()
            .map_err(|m| CameraError::Invalid(format!("{shown}: {m}")))?;
        Ok(camera)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a camera always serializes")
    }

    /// Checks what the projection needs: finite vectors, eye ≠ target, up not along the view,
    /// a field of view in (0, 180), a positive size.
    pub fn validate(&self) -> Result<(), String> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite {
            return Err("eye, target and up must be finite".into());
        }
        let forward = self.target - self.eye;
        if forward.length() < 1e-12 {
            return Err("eye and target coincide".into());
        }
        if forward.normalize().cross(self.up).length() < 1e-9 {
            return Err("up is parallel to the view direction".into());
        }
        if self.width == 0 || self.height == 0 || self.width > 16384 || self.height > 16384 {
            return Err(format!(
                "size {}x{} is outside 1x1 … 16384x16384",
                self.width, self.height
            ));
        }
        match self.projection {
            Projection::Perspective if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) => {
                Err(format!("fov_y_deg {} is outside (0, 180)", self.fov_y_deg))
            }
            Projection::Orthographic
                if !(self.ortho_height > 0.0 && self.ortho_height.is_finite()) =>
            {
                Err(format!(
                    "ortho_height {} must be positive",
                    self.ortho_height
                ))
            }
            _ => Ok(()),
        }
    }

    /// The same view at another pixel size (the field of view is kept).
    pub fn with_size(&self, width: u32, height: u32) -> Camera {
        Camera {
            width,
            height,
            ..self.clone()
        }
    }

    /// Orthonormal camera basis: (right, up, forward), forward pointing from eye to target.
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        (right, up, forward)
    }

    /// World → view (right-handed, looking down −z).
    pub fn view_matrix(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye, self.target, self.up)
    }

    pub fn aspect(&self) -> f64 {
        self.width as f64 / self.height as f64
    }

    /// Half-height of the image plane at view distance 1 (perspective) or in prism units
    /// (orthographic).
    pub fn half_height(&self) -> f64 {
        match self.projection {
            Projection::Perspective => (self.fov_y_deg.to_radians() * 0.5).tan(),
            Projection::Orthographic => self.ortho_height * 0.5,
        }
    }

    /// The ray through the centre of pixel (i, j): origin and unit direction. For perspective
    /// the origin is the eye; for orthographic, the point of the eye's plane under the pixel.
    pub fn pixel_ray(&self, i: f64, j: f64) -> (DVec3, DVec3) {
        let (right, up, forward) = self.basis();
        let h = self.half_height();
        let sx = ((i + 0.5) / self.width as f64 * 2.0 - 1.0) * h * self.aspect();
        let sy = (1.0 - (j + 0.5) / self.height as f64 * 2.0) * h;
        match self.projection {
            Projection::Perspective => (self.eye, (forward + right * sx + up * sy).normalize()),
            Projection::Orthographic => (self.eye + right * sx + up * sy, forward),
        }
    }

    /// Projects a world point to pixel coordinates (x right, y down) and its view depth
    /// (distance along the view axis; negative behind the eye).
    pub fn project(&self, p: DVec3) -> (f64, f64, f64) {
        let v = self.view_matrix() * DVec4::from((p, 1.0));
        let depth = -v.z;
        let h = self.half_height();
        let (sx, sy) = match self.projection {
            Projection::Perspective => (v.x / (depth * h * self.aspect()), v.y / (depth * h)),
            Projection::Orthographic => (v.x / (h * self.aspect()), v.y / h),
        };
        let x = (sx + 1.0) * 0.5 * self.width as f64;
        let y = (1.0 - sy) * 0.5 * self.height as f64;
        (x, y, depth)
    }
}

/// A sphere a view frames: its centre and radius (prism units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Focus {
    pub centre: DVec3,
    pub radius: f64,
}

impl Focus {
    /// The sphere about the prism's centre that holds its six corners.
    pub fn prism() -> Focus {
        let centre = PRISM.centre();
        let radius = PRISM
            .corners
            .iter()
            .map(|k| (k.position - centre).length())
            .fold(0.0, f64::max);
        Focus { centre, radius }
    }

    /// A sphere holding every finite point of `points`: centred on their bounding box, as
    /// large as the farthest point needs (at most √3/2 of the box's diagonal, so at most
    /// about 15 % larger than the smallest sphere). `None` without a finite point; a single
    /// point (or a cloud far smaller than [`Focus::MIN_RADIUS`]) gets that radius.
    pub fn of_points(points: &[DVec3]) -> Option<Focus> {
        let finite = || points.iter().filter(|p| p.is_finite());
        let (lo, hi) = finite().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let centre = (lo + hi) * 0.5;
        let radius = finite().map(|p| (*p - centre).length()).fold(0.0, f64::max);
        Some(Focus {
            centre,
            radius: radius.max(Self::MIN_RADIUS),
        })
    }

    /// The smallest radius a view frames (prism units): a hundredth of the prism's height.
    pub const MIN_RADIUS: f64 = 0.01;
}

/// An orbit around a [`Focus`]: the view the command line (`--yaw --pitch --zoom --ortho`) and
/// the terminal app steer. Yaw turns about the prism's z axis (0: looking along +y at the
/// Al–Cr face), pitch raises the eye (degrees, clamped to ±89), and zoom 1 fits the focus
/// sphere (with 8 % to spare) in the smaller of the view's two fields; zooming keeps the
/// focus's centre in the middle of the view. The default orbit frames the whole prism; the
/// command line and the terminal frame the data ([`crate::scene::Scene::focus`]).
///
/// Zooms outside [`OrbitView::ZOOM_LIMITS`] give no useful view (the prism a dot, or the eye
/// so far that the camera's basis loses its precision); the command line refuses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitView {
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    pub zoom: f64,
    pub orthographic: bool,
    /// What the view looks at and frames at zoom 1.
    pub focus: Focus,
}

impl OrbitView {
    /// The zooms a view may ask for.
    pub const ZOOM_LIMITS: (f64, f64) = (1e-3, 1e3);
}

impl Default for OrbitView {
    fn default() -> Self {
        OrbitView {
            yaw_deg: 30.0,
            pitch_deg: 20.0,
            zoom: 1.0,
            orthographic: false,
            focus: Focus::prism(),
        }
    }
}

/// The room a framed sphere leaves at zoom 1: its radius is enlarged by this much.
const FRAME_MARGIN: f64 = 1.08;

/// The eye's distance from a focus of `radius` for a perspective view of `width`×`height` at
/// `zoom` (≤ 0 or non-finite counts as 1), and the height (prism units) of an orthographic
/// view of it.
fn framing(radius: f64, width: u32, height: u32, zoom: f64) -> (f64, f64) {
    let zoom = if zoom.is_finite() && zoom > 0.0 {
        zoom
    } else {
        1.0
    };
    // Fit the sphere in the smaller of the two fields of view.
    let aspect = (width.max(1) as f64 / height.max(1) as f64).min(1.0);
    let r = radius * FRAME_MARGIN;
    let half = (OrbitView::FOV_Y_DEG.to_radians() * 0.5).tan() * aspect;
    (r / half.atan().sin() / zoom, 2.0 * r / zoom / aspect)
}

impl OrbitView {
    pub const FOV_Y_DEG: f64 = 35.0;

    /// The camera for this orbit at a pixel size.
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        let target = self.focus.centre;
        let yaw = self.yaw_deg.to_radians();
        let pitch = self.pitch_deg.clamp(-89.0, 89.0).to_radians();
        let (distance, ortho_height) = framing(self.focus.radius, width, height, self.zoom);
        let dir = DVec3::new(
            yaw.sin() * pitch.cos(),
            -yaw.cos() * pitch.cos(),
            pitch.sin(),
        );
        Camera {
            eye: target + dir * distance,
            target,
            up: DVec3::Z,
            fov_y_deg: Self::FOV_Y_DEG,
            width,
            height,
            projection: if self.orthographic {
                Projection::Orthographic
            } else {
                Projection::Perspective
            },
            ortho_height,
        }
    }

    /// The orbit that looks as `camera` does: from its direction, at its target, framing
    /// `radius` (prism units) at zoom 1, and zoomed to its distance (perspective) or height
    /// (orthographic). Its field of view and up vector are not kept (an orbit has its own).
    pub fn of_camera(camera: &Camera, radius: f64) -> OrbitView {
        let offset = camera.eye - camera.target;
        let d = offset.normalize_or_zero();
        let (distance, ortho_height) = framing(radius, camera.width, camera.height, 1.0);
        let zoom = match camera.projection {
            Projection::Perspective => distance / offset.length(),
            Projection::Orthographic => ortho_height / camera.ortho_height,
        };
        OrbitView {
            yaw_deg: d.x.atan2(-d.y).to_degrees(),
            pitch_deg: d.z.clamp(-1.0, 1.0).asin().to_degrees(),
            zoom: if zoom.is_finite() && zoom > 0.0 {
                zoom
            } else {
                1.0
            },
            orthographic: camera.projection == Projection::Orthographic,
            focus: Focus {
                centre: camera.target,
                radius,
            },
        }
    }
}

impl Camera {
    /// This camera aimed at `focus` and moved along its line of sight so that the sphere fits
    /// its smaller field of view as an orbit at zoom 1 fits it (`--fit`): the direction,
    /// up vector, field of view, projection and size are kept.
    pub fn fitted(&self, focus: Focus) -> Camera {
        let forward = (self.target - self.eye).normalize_or_zero();
        let aspect = self.aspect().min(1.0);
        let r = focus.radius * FRAME_MARGIN;
        let half = (self.fov_y_deg.to_radians() * 0.5).tan() * aspect;
        let distance = r / half.atan().sin();
        Camera {
            eye: focus.centre - forward * distance,
            target: focus.centre,
            ortho_height: 2.0 * r / aspect,
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_errors() {
        let c = OrbitView::default().camera(640, 480);
        let back: Camera = serde_json::from_str(&c.to_json()).unwrap();
        assert_eq!(c, back);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.json");
        std::fs::write(&p, "{\"eye\": [0, 0, 1],\n \"target\": [0, 0, oops]}").unwrap();
        let e = Camera::from_json_file(&p).unwrap_err().to_string();
        assert!(e.contains("c.json:2:"), "{e}");
    }

    #[test]
    fn the_pixel_ray_passes_through_the_projection() {
        for ortho in [false, true] {
            let c = OrbitView {
                orthographic: ortho,
                ..Default::default()
            }
            .camera(31, 17);
            let (o, d) = c.pixel_ray(4.0, 11.0);
            let (x, y, _) = c.project(o + d * 2.5);
            assert!((x - 4.5).abs() < 1e-9 && (y - 11.5).abs() < 1e-9, "{x} {y}");
        }
    }

    #[test]
    fn an_orbit_of_a_camera_looks_as_it_does() {
        let focus = Focus {
            centre: DVec3::new(0.6, 0.3, 0.4),
            radius: 0.2,
        };
        for orthographic in [false, true] {
            let orbit = OrbitView {
                yaw_deg: -40.0,
                pitch_deg: 12.0,
                zoom: 1.7,
                orthographic,
                focus,
            };
            let c = orbit.camera(300, 200);
            let back = OrbitView::of_camera(&c, focus.radius);
            assert!((back.yaw_deg - orbit.yaw_deg).abs() < 1e-9);
            assert!((back.pitch_deg - orbit.pitch_deg).abs() < 1e-9);
            assert!((back.zoom - orbit.zoom).abs() < 1e-9, "{back:?}");
            assert!((back.focus.centre - focus.centre).length() < 1e-12);
            // Fitting the camera again gives zoom 1's view.
            let fitted = c.fitted(focus);
            let one = OrbitView { zoom: 1.0, ..orbit }.camera(300, 200);
            assert!((fitted.eye - one.eye).length() < 1e-9, "{fitted:?} {one:?}");
            assert!((fitted.ortho_height - one.ortho_height).abs() < 1e-9);
        }
    }

    #[test]
    fn a_focus_holds_its_points() {
        let points = [
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(0.5, 0.1, 0.9),
            DVec3::new(f64::NAN, 0.0, 0.0),
        ];
        let f = Focus::of_points(&points).unwrap();
        assert!(points[..2]
            .iter()
            .all(|p| (*p - f.centre).length() <= f.radius + 1e-12));
        assert!(Focus::of_points(&[DVec3::NAN]).is_none());
        let one = Focus::of_points(&points[..1]).unwrap();
        assert_eq!(one.radius, Focus::MIN_RADIUS);
    }

    #[test]
    fn the_whole_prism_is_in_view() {
        for yaw in [0.0, 45.0, 130.0] {
            let c = OrbitView {
                yaw_deg: yaw,
                ..Default::default()
            }
            .camera(200, 100);
            for k in PRISM.corners {
                let (x, y, d) = c.project(k.position);
                assert!(d > 0.0 && (0.0..200.0).contains(&x) && (0.0..100.0).contains(&y));
            }
        }
    }
}
