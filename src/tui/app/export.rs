//! Saving what is seen, each under a new name in the working directory (never over a file):
//! `s` the PNG of the view at `--png-size` (queued while another renders), `c` the
//! classification CSV of the loaded samples (the bytes `classify --out` writes for the same
//! scene, from the same code), `C` the camera JSON that `prismview render --camera` reads,
//! at `--png-size`, so it renders the picture `s` saves.

use super::{App, Job};
use crate::analysis::classified::{inputs_from_tables, ClassifiedCsv};
use crate::render::RenderOptions;
use crate::tui::refine::Purpose;
use crate::tui::sanitize::sanitize;
use crate::tui::{snapshot, worker};

impl App {
    /// Asks for a PNG of the current view at `--png-size`; it is rendered after the next draw,
    /// which says so, once the (finer) levels it needs are built in the background. A press
    /// while one is waiting queues another.
    pub fn save_png(&mut self) {
        let (w, h) = self.png_size;
        let camera = self.camera_at(w.max(1), h.max(1));
        let options = RenderOptions {
            legend: true,
            ..self.options.clone()
        };
        self.jobs.push_back(Job::SavePng { camera, options });
        self.message = Some(match self.jobs.len() {
            1 => format!("rendering a {w}×{h} PNG…"),
            n => format!("rendering a {w}×{h} PNG… ({} more queued)", n - 1),
        });
    }

    /// Renders the oldest PNG asked for with the legend, if its levels are built, and writes it
    /// under a new name; the status line says where (or why not). Until the levels are built
    /// the job waits (the refiner's report brings another draw). `false` when `interrupt` gave
    /// up.
    pub(super) fn write_png(&mut self, interrupt: &mut dyn FnMut() -> bool) -> bool {
        let Some(Job::SavePng { camera, options }) = self.jobs.front() else {
            return true;
        };
        // A PNG shows the whole scene: it waits for the sample solids too.
        if self.building_sample_solids() {
            return true;
        }
        let choice = self
            .refiner
            .choose(&self.scene, camera, options.lod.fixed(), Purpose::Png);
        if !choice.is_exact() {
            return true;
        }
        let Some(Job::SavePng {
            camera,
            mut options,
        }) = self.jobs.pop_front()
        else {
            return true;
        };
        if self.jobs.is_empty() {
            self.refiner.drop_wants(Purpose::Png);
        }
        options.lod = choice.policy();
        let (w, h) = (camera.width, camera.height);
        let Some(frame) = worker::render(self.render, &self.scene, camera, options, interrupt)
        else {
            return false;
        };
        let saved = match snapshot::save_png(&self.png_dir, &frame) {
            Ok(path) => format!("saved {} ({w}×{h})", path.display()),
            Err(e) => format!("not saved: {}", sanitize(&format!("{e:#}"), 200)),
        };
        self.message = Some(match self.jobs.len() {
            0 => saved,
            n => format!(
                "{saved}; {n} more PNG{} queued",
                if n == 1 { "" } else { "s" }
            ),
        });
        self.dirty = true;
        true
    }

    /// `c`: the classification CSV, now or as soon as the background has classified.
    pub(super) fn save_csv(&mut self) {
        if self.tables.is_empty() {
            self.message = Some("no sample file loaded: nothing to classify".into());
        } else if self.pattern_count() == 0 {
            self.message = Some("no pattern to classify against (open one with O)".into());
        } else if self.verdicts.is_some() {
            self.write_csv();
        } else {
            self.csv_waiting = true;
            self.message = Some("classifying… the CSV follows".into());
        }
    }

    /// Writes the classification CSV of the loaded sample files under a new name.
    pub(super) fn write_csv(&mut self) {
        let Some(v) = &self.verdicts else {
            return;
        };
        let inputs = inputs_from_tables(&self.tables);
        // The marks begin with the tables' rows, in order (`LoadedScene`'s guarantee).
        let mut by_sample = v.by_sample.iter();
        let verdicts: Vec<Vec<_>> = inputs
            .iter()
            .map(|input| by_sample.by_ref().take(input.rows.len()).cloned().collect())
            .collect();
        let csv = ClassifiedCsv::new(v.patterns.iter().map(|p| p.name.as_str()), &inputs);
        let bytes = csv.to_bytes(&inputs, &verdicts);
        let rows: usize = inputs.iter().map(|i| i.rows.len()).sum();
        self.message = Some(match snapshot::save_bytes(&self.png_dir, "csv", &bytes) {
            Ok(path) => format!("saved {} ({rows} rows)", path.display()),
            Err(e) => format!("not saved: {}", sanitize(&format!("{e:#}"), 200)),
        });
        self.dirty = true;
    }

    /// `C`: the camera of the view at `--png-size` as JSON.
    pub(super) fn save_camera(&mut self) {
        let (w, h) = self.png_size;
        let camera = self.camera_at(w.max(1), h.max(1));
        let json = camera.to_json() + "\n";
        self.message = Some(
            match snapshot::save_bytes(&self.png_dir, "json", json.as_bytes()) {
                Ok(path) => format!(
                    "saved {} (render --camera {} --mode {})",
                    path.display(),
                    path.file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                    self.options.mode.name()
                ),
                Err(e) => format!("not saved: {}", sanitize(&format!("{e:#}"), 200)),
            },
        );
    }
}
