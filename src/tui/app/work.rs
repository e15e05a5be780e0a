//! The app's work on samples, panels and files: the panels' keys, the table's order, filter
//! and selection, the classification and the files being opened in the background.

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crossterm::event::KeyEvent;
use rayon::prelude::*;

use super::layout::Panel;
use super::prompt::{Note, Outcome, Prompt};
use super::samples::SampleInfo;
use super::{App, BuildFailure, Opening};
use crate::composition::RowIssue;
use crate::scene::load::{load_file, FileKind};
use crate::scene::{LoadedScene, PendingSampleSolid};
use crate::tui::refine::Refiner;
use crate::tui::sanitize::sanitize;
use crate::tui::task::{Progress, Task};
use crate::tui::verdicts;

/// Longest error shown in the prompt.
const ERROR_CHARS: usize = 300;

impl App {
    // ---- panels ----

    pub(super) fn toggle_panel(&mut self, p: Panel) {
        self.panels.toggle(p);
    }

    /// Opens the table if it is closed (a sort or filter key shows what it did).
    fn show_table(&mut self) {
        self.panels.show(Panel::Table);
    }

    /// `<` `>`: the table's order steps along [`Sort::cycle`].
    pub(super) fn sort_by(&mut self, steps: isize) {
        self.show_table();
        self.sheet.sort = self.sheet.sort.stepped(steps, self.pattern_count());
    }

    /// `x`: only the samples outside every pattern, or all again.
    pub(super) fn toggle_outside_only(&mut self) {
        if self.pattern_count() == 0 {
            self.message = Some("no pattern: nothing is outside".into());
            return;
        }
        self.show_table();
        self.sheet.outside_only = !self.sheet.outside_only;
    }

    /// The patterns the table has columns for: the scene's pattern-group solids.
    pub(super) fn pattern_count(&self) -> usize {
        self.scene
            .solids
            .iter()
            .filter(|s| s.group == crate::style::Group::Pattern)
            .count()
    }

    /// The rows a page key moves: what the focused panel showed last.
    pub(super) fn page(&self) -> isize {
        let shown = match self.panels.focus() {
            Some(Panel::Skipped) => self.skipped_page.get(),
            _ => self.table_page.get(),
        };
        shown.max(1) as isize
    }

    /// ↑ ↓ PgUp PgDn Home End in the panel with the focus: the table's selection moves by
    /// `delta` rows (clamped to its ends); the skipped rows scroll.
    pub(super) fn move_in_panel(&mut self, delta: isize) {
        match self.panels.focus() {
            Some(Panel::Table) => {
                let rows = self.table_rows();
                if rows.is_empty() {
                    return;
                }
                let at = self.picked.and_then(|p| rows.iter().position(|&r| r == p));
                let next = match at {
                    Some(k) => (k as isize).saturating_add(delta),
                    // Nothing selected in the table yet: down starts at the top, up at the end.
                    None if delta > 0 => 0,
                    None => rows.len() as isize - 1,
                };
                let next = next.clamp(0, rows.len() as isize - 1) as usize;
                self.pick(Some(rows[next]));
            }
            Some(Panel::Skipped) => {
                let n = self.skipped_rows().count();
                let at = self.skipped_scroll.get() as isize;
                let last = n.saturating_sub(self.skipped_page.get()) as isize;
                self.skipped_scroll
                    .set(at.saturating_add(delta).clamp(0, last.max(0)) as usize);
            }
            Some(Panel::Diagrams) | None => {}
        }
    }

    // ---- the table's set and selection ----

    /// The set (sample solid) the table lists: the selected sample's, else the selected
    /// solid's if it is a sample set, else the first set.
    pub(super) fn table_set(&self) -> Option<usize> {
        if let Some(p) = self.picked {
            return self.samples[p].set;
        }
        let solid_set = self
            .selected
            .filter(|&k| self.samples.iter().any(|s| s.set == Some(k)));
        solid_set.or_else(|| self.samples.first().and_then(|s| s.set))
    }

    /// The table's rows, by sample index, in its order.
    pub(super) fn table_rows(&self) -> Vec<usize> {
        let verdicts = self.verdicts.as_ref().map(|v| v.by_sample.as_slice());
        self.sheet.rows(&self.samples, verdicts, self.table_set())
    }

    /// Selects sample `k` (or none).
    pub(super) fn pick(&mut self, k: Option<usize>) {
        self.picked = k.filter(|&k| k < self.samples.len());
    }

    /// After Tab chose another solid: a selected sample of another set is let go, so the
    /// table lists the set chosen.
    pub(super) fn on_selection_changed(&mut self) {
        let chose_set = self
            .selected
            .filter(|&k| self.samples.iter().any(|s| s.set == Some(k)));
        if let (Some(set), Some(p)) = (chose_set, self.picked) {
            if self.samples[p].set != Some(set) {
                self.picked = None;
            }
        }
    }

    /// Every skipped row of the sample files loaded, with its file.
    pub(super) fn skipped_rows(&self) -> impl Iterator<Item = (&str, &RowIssue)> + '_ {
        self.tables
            .iter()
            .flat_map(|t| t.skipped.iter().map(move |i| (t.source.as_str(), i)))
    }

    // ---- the background ----

    /// Takes in a finished classification or load; `true` if one came (the app needs a draw).
    pub(super) fn collect_background(&mut self) -> bool {
        let mut any = false;
        if let Some(task) = &self.classifying {
            match task.poll() {
                Progress::Running => {}
                Progress::Done(v) => {
                    self.classifying = None;
                    self.take_verdicts(v);
                    any = true;
                }
                Progress::Failed => {
                    self.classifying = None;
                    self.message = Some("classifying failed (the reason is printed above)".into());
                    any = true;
                }
            }
        }
        if let Some(opening) = &self.opening {
            let result = match opening.task.poll() {
                Progress::Running => None,
                Progress::Done(r) => Some(r),
                Progress::Failed => {
                    Some(Err("loading failed (the reason is printed above)".into()))
                }
            };
            if let Some(result) = result {
                let opening = self.opening.take().expect("polled above");
                self.opened(&opening.shown, result);
                any = true;
            }
        }
        any |= self.collect_sample_solids();
        self.dirty |= any;
        any
    }

    /// Whether a classification, a load or the sample solids' build is running.
    pub(super) fn background_busy(&self) -> bool {
        self.classifying.is_some() || self.opening.is_some() || self.building_sample_solids()
    }

    // ---- sample solids built at start ----

    /// Builds the sample solids a deferred load left, each to replace its stand-in in
    /// the scene when done: in the background, in file order, from the first draw on.
    pub fn build_sample_solids(&mut self, pending: Vec<PendingSampleSolid>) {
        self.to_build.extend(pending);
    }

    /// Starts building the sample solids waiting for the first draw.
    pub(super) fn start_building(&mut self) {
        if self.to_build.is_empty() || self.building.is_some() {
            return;
        }
        let pending = std::mem::take(&mut self.to_build);
        // Side by side, as a full load builds them; in file order.
        self.building = Some(Task::spawn("prismview-samples", move || {
            pending
                .par_iter()
                .map(|p| {
                    let built = p.build().map_err(|e| BuildFailure {
                        source: p.source.clone(),
                        message: format!("{e:#}"),
                    });
                    (p.solid, built)
                })
                .collect()
        }));
    }

    /// Whether sample solids are waiting to be built or being built.
    pub fn building_sample_solids(&self) -> bool {
        !self.to_build.is_empty() || self.building.is_some()
    }

    /// Puts the built sample solids in the scene; `true` if they came.
    fn collect_sample_solids(&mut self) -> bool {
        let Some(task) = &self.building else {
            return false;
        };
        // A render holding the scene (it never does between draws) leaves them in the task.
        let Some(scene) = Arc::get_mut(&mut self.scene) else {
            return false;
        };
        let built = match task.poll() {
            Progress::Running => return false,
            Progress::Done(built) => built,
            Progress::Failed => {
                self.building = None;
                self.message =
                    Some("building the sample solids failed (the reason is printed above)".into());
                return true;
            }
        };
        self.building = None;
        let mut failed = Vec::new();
        for (k, result) in built {
            match result {
                Ok(solid) => scene.solids[k].set_surface(solid),
                Err(f) => failed.push(f),
            }
        }
        // The first reason in full; when several files failed, all of them named first, so
        // that a narrow status line still shows each.
        let message = match failed.as_slice() {
            [] => None,
            [one] => Some(format!("not built: {}", one.message)),
            several => Some(format!(
                "{} sample solids not built ({}): {}",
                several.len(),
                several
                    .iter()
                    .map(|f| f.source.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                several[0].message
            )),
        };
        if let Some(m) = message {
            self.message = Some(sanitize(&m, ERROR_CHARS));
        }
        self.refiner = Refiner::new(&self.scene);
        self.drawn = Default::default();
        true
    }

    /// Waits up to `timeout` for the classification and a load to finish; `true` when none
    /// runs any more.
    pub(super) fn settle_background(&mut self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while self.background_busy() {
            let left = end.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            if !self.collect_background() {
                std::thread::sleep(left.min(Duration::from_millis(10)));
            }
        }
        true
    }

    fn take_verdicts(&mut self, v: verdicts::Verdicts) {
        if std::mem::take(&mut self.marks_stale) {
            self.mark_inside(&v);
        }
        self.verdicts = Some(v);
        if std::mem::take(&mut self.csv_waiting) {
            self.write_csv();
        }
    }

    /// The marks' icons (and the filter) after a file was opened follow the classification,
    /// which agrees with the exact surfaces as the first classification of the marks, at load,
    /// did.
    fn mark_inside(&mut self, v: &verdicts::Verdicts) {
        let inside: Vec<Option<bool>> = v
            .by_sample
            .iter()
            .map(|p| (!p.is_empty()).then(|| p.iter().any(|v| v.inside)))
            .collect();
        for (info, &i) in self.samples.iter_mut().zip(&inside) {
            info.inside = i;
        }
        if let Some(scene) = Arc::get_mut(&mut self.scene) {
            for (mark, &i) in scene.samples.iter_mut().zip(&inside) {
                mark.inside_pattern = i;
            }
        }
        self.on_scene_changed();
    }

    /// Classifies the scene again (after a file was opened).
    fn reclassify(&mut self) {
        self.verdicts = None;
        self.classifying = Some(verdicts::start(&self.scene));
    }

    // ---- opening files ----

    /// `O`: the prompt.
    pub(super) fn open_prompt(&mut self) {
        self.prompt = Some(Prompt::default());
    }

    /// A key for the open prompt.
    pub(super) fn prompt_key(&mut self, key: KeyEvent) {
        let Some(prompt) = &mut self.prompt else {
            return;
        };
        self.dirty = true;
        match prompt.key(key, &self.png_dir) {
            Outcome::Editing => {}
            Outcome::Cancel => self.prompt = None,
            Outcome::Open(path) => {
                prompt.note = Some(Note::Loading);
                let shown = sanitize(&prompt.text(), 200);
                self.start_open(&path, shown);
            }
        }
    }

    /// Loads `path` in the background (a sample solid can take a while to build).
    fn start_open(&mut self, path: &Path, shown: String) {
        let (path, options) = (path.to_path_buf(), self.open_options.clone());
        let task = Task::spawn("prismview-open", move || {
            load_file(&path, &options).map_err(|e| format!("{e:#}"))
        });
        self.opening = Some(Opening { shown, task });
    }

    /// A load finished: its solids join the scene (and the selection, visibility, the
    /// classification), or its error goes to the prompt (or, the prompt closed, the status
    /// line).
    fn opened(&mut self, shown: &str, result: Result<LoadedScene, String>) {
        let piece = match result {
            Ok(piece) => piece,
            Err(e) => {
                let e = sanitize(&e, ERROR_CHARS);
                match &mut self.prompt {
                    Some(p) => p.note = Some(Note::Error(e)),
                    None => self.message = Some(format!("not opened: {e}")),
                }
                return;
            }
        };
        let Some(scene) = Arc::get_mut(&mut self.scene) else {
            // A render still holds the scene (it never does between draws); try again later.
            self.message = Some(format!("{shown}: the view was busy; open it again"));
            return;
        };
        let kind = FileKind::of(Path::new(shown));
        let solids = piece.scene.solids.len();
        let mut loaded = LoadedScene {
            scene: std::mem::take(scene),
            sample_tables: std::mem::take(&mut self.tables),
            // The view keeps no sample solids apart from the scene's (`describe` needs them).
            sample_solids: Vec::new(),
            warnings: Vec::new(),
        };
        loaded.append(piece);
        self.samples = SampleInfo::of_scene(&loaded);
        *scene = loaded.scene;
        self.tables = loaded.sample_tables;
        self.name_headers = super::samples::name_headers(&self.tables);
        self.refiner = Refiner::new(&self.scene);
        self.drawn = Default::default();
        self.on_scene_changed();
        self.marks_stale = true;
        self.reclassify();
        self.prompt = None;
        self.message = Some(format!(
            "opened {shown} ({}, {solids} solid{})",
            kind.name(),
            if solids == 1 { "" } else { "s" }
        ));
    }
}
