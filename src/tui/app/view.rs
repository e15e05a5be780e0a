//! What the keys do to the view: steering the orbit or a classic view, the mode, the
//! selection, visibility and densities, the graphics, fitting and going back home.

use std::sync::Arc;
use std::time::Instant;

use super::{App, DENSITY_RANGE, ZOOM_RANGE};
use crate::render::Mode;
use crate::scene::{ClassicView, OrbitView, Scene};
use crate::tui::encode::Graphics;

impl App {
    /// Leaves a fixed camera or a classic view for the orbit that looks the same way (about
    /// its target, zoom 1 framing the data as the start's orbit does), so it can be steered.
    fn steer(&mut self) -> &mut OrbitView {
        if let Some((view, zoom)) = self.classic.take() {
            self.camera = Some(view.camera(800, 600, zoom));
        }
        if let Some(c) = self.camera.take() {
            self.view = OrbitView::of_camera(&c, self.view.focus.radius);
        }
        self.last_motion = Some(Instant::now());
        &mut self.view
    }

    pub fn rotate(&mut self, yaw_deg: f64, pitch_deg: f64) {
        let v = self.steer();
        v.yaw_deg = (v.yaw_deg + yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
        v.pitch_deg = (v.pitch_deg + pitch_deg).clamp(-89.0, 89.0);
    }

    /// Zooms the orbit, or a classic view in place (it stays straight on).
    pub fn zoom_by(&mut self, factor: f64) {
        if let Some((_, zoom)) = &mut self.classic {
            *zoom = (*zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
            self.last_motion = Some(Instant::now());
            return;
        }
        let v = self.steer();
        v.zoom = (v.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
    }

    /// `v`: the next classic view, after the last back to the orbit as it was.
    pub fn next_view(&mut self) {
        self.classic = match self.classic {
            None => Some((ClassicView::ALL[0], 1.0)),
            Some((view, zoom)) => view.next().map(|v| (v, zoom)),
        };
    }

    pub fn set_mode(&mut self, mode: Mode) {
        self.options.mode = mode;
    }

    pub fn select_next(&mut self) {
        let n = self.scene.solids.len();
        self.selected = match self.selected {
            None if n > 0 => Some(0),
            Some(i) if i + 1 < n => Some(i + 1),
            _ => None,
        };
        self.on_selection_changed();
    }

    pub fn select_previous(&mut self) {
        let n = self.scene.solids.len();
        self.selected = match self.selected {
            None if n > 0 => Some(n - 1),
            Some(i) if i > 0 => Some(i - 1),
            _ => None,
        };
        self.on_selection_changed();
    }

    /// The scene to change: always available between renders (renders hold a share only
    /// while they run, see `worker`).
    fn scene_mut(&mut self) -> Option<&mut Scene> {
        Arc::get_mut(&mut self.scene)
    }

    /// Shows or hides the selected solid; with all selected, shows all if any is hidden, else
    /// hides all.
    pub fn toggle_visible(&mut self) {
        let selected = self.selected;
        let Some(scene) = self.scene_mut() else {
            return;
        };
        let solids = &mut scene.solids;
        match selected {
            Some(i) => solids[i].visible = !solids[i].visible,
            None => {
                let show = solids.iter().any(|s| !s.visible);
                solids.iter_mut().for_each(|s| s.visible = show);
            }
        }
    }

    /// Scales the selected solid's density, or with all selected the overall density scale.
    pub fn scale_density(&mut self, factor: f64) {
        let d = match self.selected {
            Some(i) => match Arc::get_mut(&mut self.scene) {
                Some(scene) => &mut scene.solids[i].density,
                None => return,
            },
            None => &mut self.options.density_scale,
        };
        *d = (*d * factor).clamp(DENSITY_RANGE.0, DENSITY_RANGE.1);
    }

    pub fn toggle_orthographic(&mut self) {
        let v = self.steer();
        v.orthographic = !v.orthographic;
    }

    /// Steps to the next graphics the terminal offers.
    pub fn next_graphics(&mut self) {
        let i = self.available.iter().position(|&g| g == self.graphics);
        let next = i.map_or(0, |i| (i + 1) % self.available.len().max(1));
        if let Some(&g) = self.available.get(next) {
            self.set_graphics(g);
        }
    }

    fn set_graphics(&mut self, g: Graphics) {
        if g != self.graphics {
            self.canvas.hide_image();
            self.clear_screen = true;
            self.graphics = g;
        }
    }

    /// Frames the visible solids and the samples from where the view looks now, at zoom 1.
    pub fn fit(&mut self) {
        let focus = self.scene.focus();
        let v = self.steer();
        v.focus = focus;
        v.zoom = 1.0;
    }

    /// Back to the start: the view, every solid's visibility and density, the density scale.
    pub fn reset(&mut self) {
        let home = self.home.clone();
        (self.view, self.camera) = (home.view, home.camera);
        self.options.density_scale = home.density_scale;
        if let Some(scene) = self.scene_mut() {
            for (s, &(visible, density)) in scene.solids.iter_mut().zip(&home.solids) {
                s.visible = visible;
                s.density = density;
            }
        }
        self.classic = None;
        self.last_motion = None;
    }
}
