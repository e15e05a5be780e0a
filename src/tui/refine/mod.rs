//! Tessellation off the input thread: the app draws each solid at a level already built and a
//! background thread builds the level the view needs, so no picture waits for a tessellation
//! (seconds for a fine level of a sample solid) and the app stays responsive.
//!
//! The app says what it wants after each picture ([`Refiner::choose`]): for every visible
//! solid, first any level at all (the coarsest, fast), then its bounds (the level of detail
//! needs them, and a sample solid's bounds cost a tessellation), then the level the view asks
//! for. The thread works down that list, newest list first, one job at a time, and reports
//! each result; the app then draws again. It is never joined: quitting drops the [`Refiner`],
//! which tells the thread to stop after its current job, and the process exits without it.
//!
//! Here is the scheduler; the thread's side is `worker.rs`, and which level each solid is asked
//! for and drawn at is [`policy`].

pub mod policy;
mod worker;

use std::sync::mpsc;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use policy::{asked_level, good_enough, stand_ins};
pub use policy::{view_level, FINER_LEVELS};
use worker::{lock, Done, Shared, Wants, Worker};

use crate::render::lod::{Level, LodPolicy};
use crate::scene::{Camera, Scene};
use crate::solid::{Aabb, TessellationLevels};

/// One piece of work for the thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Want {
    /// Tessellation level `.1` of solid `.0`.
    Level(usize, Level),
    /// The bounds of solid `.0`.
    Bounds(usize),
}

/// What a picture is for: the view's wants come first, then a PNG's, then the coarser levels
/// of the previews drawn while the view moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    View,
    Png,
    Preview,
}

/// The levels to draw now, for one camera.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Choice {
    /// Per scene solid, the level to draw; `None` for hidden solids.
    pub per_solid: Vec<Option<Level>>,
    /// (solid, level) drawn, for each visible solid that has a level.
    pub levels: Vec<(usize, Level)>,
    /// Some visible solid has no level yet: there is nothing to draw.
    pub missing: bool,
    /// Some visible solid is not drawn at the level the view asks for (coarser, much finer,
    /// or its need is not known yet): a better picture follows.
    pub refining: bool,
}

impl Choice {
    /// Every visible solid is drawn at the level the view asks for.
    pub fn is_exact(&self) -> bool {
        !self.missing && !self.refining
    }

    /// The renderer's policy that draws these levels.
    pub fn policy(&self) -> LodPolicy {
        LodPolicy::PerSolid(self.per_solid.clone())
    }
}

/// The background tessellator of a scene's solids and what it has built.
pub struct Refiner {
    shared: Arc<Shared>,
    done: mpsc::Receiver<Done>,
    /// Shares each solid's level cache with the thread.
    levels: Vec<TessellationLevels>,
    bounds: Vec<Option<Aabb>>,
    /// Without a thread (none could be spawned) the wants are worked off in place.
    inline: Option<Worker>,
    /// The thread is gone with work undone: a tessellation panicked.
    failed: bool,
}

impl Refiner {
    pub fn new(scene: &Scene) -> Refiner {
        let levels: Vec<TessellationLevels> =
            scene.solids.iter().map(|s| s.levels.clone()).collect();
        let shared = Arc::new(Shared {
            wants: Mutex::new(Wants::default()),
            changed: Condvar::new(),
        });
        let (tx, done) = mpsc::channel();
        let worker = || Worker::new(Arc::clone(&shared), levels.clone(), tx.clone());
        let thread = worker();
        let spawned = std::thread::Builder::new()
            .name("prismview-tessellate".into())
            .spawn(move || {
                // A pool of its own: the renders' parallel work (on the global pool) never
                // queues behind a tessellation's; the two share the cores.
                match rayon::ThreadPoolBuilder::new()
                    .thread_name(|i| format!("prismview-tessellate-{i}"))
                    .build()
                {
                    Ok(pool) => pool.install(|| thread.run()),
                    Err(_) => thread.run(),
                }
            });
        let inline = spawned.is_err().then(worker);
        Refiner {
            bounds: vec![None; levels.len()],
            shared,
            done,
            levels,
            inline,
            failed: false,
        }
    }

    /// Takes in what the thread finished; `true` if anything (the picture can improve).
    pub fn collect(&mut self) -> bool {
        let mut any = false;
        loop {
            match self.done.try_recv() {
                Ok(done) => {
                    self.take(done);
                    any = true;
                }
                Err(mpsc::TryRecvError::Empty) => return any,
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.failed = true;
                    return any;
                }
            }
        }
    }

    fn take(&mut self, done: Done) {
        if let Done::Bounds(k, b) = done {
            self.bounds[k] = Some(b);
        }
    }

    /// Whether the thread died (a tessellation panicked; the panic hook has reported it).
    pub fn failed(&self) -> bool {
        self.failed
    }

    /// Waits until every want of the last choices is met (or `timeout` passes, or the thread
    /// failed); `true` if they are.
    pub fn settle(&mut self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        self.collect();
        while self.has_work() {
            let left = end.saturating_duration_since(Instant::now());
            match self.done.recv_timeout(left.min(Duration::from_millis(20))) {
                Ok(done) => self.take(done),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    self.failed = true;
                    return false;
                }
                Err(mpsc::RecvTimeoutError::Timeout) if left.is_zero() => return false,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
        }
        true
    }

    /// Whether some want of the last choices is not met yet.
    pub fn has_work(&self) -> bool {
        lock(&self.shared.wants).all().any(|want| !self.met(want))
    }

    fn met(&self, want: Want) -> bool {
        match want {
            Want::Level(k, l) => self.levels[k].cached(l).is_some(),
            Want::Bounds(k) => self.bounds[k].is_some(),
        }
    }

    /// The levels to draw each visible solid of `scene` at for `camera` now, from those built;
    /// asks the thread for what is missing (replacing the earlier wants for `purpose`).
    /// `fixed` (`--max-error`) fixes the level instead of the level of detail.
    pub fn choose(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        fixed: Option<Level>,
        purpose: Purpose,
    ) -> Choice {
        self.collect();
        let mut choice = Choice {
            per_solid: vec![None; scene.solids.len()],
            ..Choice::default()
        };
        let (mut first, mut bounds, mut needed, mut coarser) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (k, s) in scene.solids.iter().enumerate() {
            if !s.visible || k >= self.levels.len() {
                continue;
            }
            let asked = asked_level(camera, self.bounds[k], fixed, purpose);
            let built = |l: Level| self.levels[k].cached(l).is_some();
            let drawn = match asked {
                Some(a) => match good_enough(a).find(|&l| built(l)) {
                    Some(l) => {
                        // A PNG is drawn once: a finer level only makes it better.
                        if l > a && purpose != Purpose::Png {
                            coarser.push(Want::Level(k, a));
                        }
                        Some(l)
                    }
                    None => {
                        needed.push(Want::Level(k, a));
                        choice.refining = true;
                        stand_ins(a).find(|&l| built(l))
                    }
                },
                None => {
                    bounds.push(Want::Bounds(k));
                    choice.refining = true;
                    Level::all().find(|&l| built(l))
                }
            };
            match drawn {
                Some(l) => {
                    choice.per_solid[k] = Some(l);
                    choice.levels.push((k, l));
                }
                None => {
                    choice.missing = true;
                    first.push(Want::Level(k, Level::COARSEST));
                }
            }
        }
        self.request(
            purpose,
            first
                .into_iter()
                .chain(bounds)
                .chain(needed)
                .chain(coarser)
                .collect(),
        );
        choice
    }

    /// The levels for a preview (a picture at a fraction of the resolution while the view
    /// moves) seen by `camera`: each solid of the `full` picture's choice at the coarsest
    /// level built between the one the preview asks for and the full picture's, so a preview
    /// is never coarser than it needs nor finer than the full picture. Asks the thread for the
    /// preview's levels last of all.
    pub fn choose_preview(
        &mut self,
        camera: &Camera,
        fixed: Option<Level>,
        full: &Choice,
    ) -> Choice {
        self.collect();
        let mut choice = Choice {
            per_solid: vec![None; full.per_solid.len()],
            ..full.clone()
        };
        choice.levels.clear();
        let mut wants = Vec::new();
        for &(k, full_level) in &full.levels {
            let asked = asked_level(camera, self.bounds[k], fixed, Purpose::Preview)
                .unwrap_or(full_level)
                .min(full_level);
            if self.levels[k].cached(asked).is_none() {
                wants.push(Want::Level(k, asked));
            }
            let l = asked
                .up_to(full_level)
                .find(|&l| self.levels[k].cached(l).is_some())
                .unwrap_or(full_level);
            choice.per_solid[k] = Some(l);
            choice.levels.push((k, l));
        }
        self.request(Purpose::Preview, wants);
        choice
    }

    /// Replaces the wants for `purpose` and wakes the thread (or, without one, does them).
    fn request(&mut self, purpose: Purpose, wants: Vec<Want>) {
        *lock(&self.shared.wants).of(purpose) = wants;
        self.shared.changed.notify_all();
        if let Some(worker) = &mut self.inline {
            while worker.step() {}
            self.collect();
        }
    }

    /// Forgets the wants for `purpose` (a PNG saved or given up).
    pub fn drop_wants(&mut self, purpose: Purpose) {
        lock(&self.shared.wants).of(purpose).clear();
    }
}

impl Drop for Refiner {
    fn drop(&mut self) {
        lock(&self.shared.wants).stop = true;
        self.shared.changed.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::lod;
    use crate::scene::{OrbitView, SceneSolid};
    use crate::solid::mesh_solid::MeshSolid;
    use crate::solid::shapes::icosphere;
    use crate::solid::SolidKind;
    use glam::DVec3;

    fn scene() -> Scene {
        let solid = |c: f64| {
            let mesh = icosphere(2, DVec3::new(c, 0.3, 0.3), 0.1);
            Arc::new(MeshSolid::new(mesh).unwrap())
        };
        Scene {
            solids: vec![
                SceneSolid::new("a", SolidKind::Mesh, solid(0.3)),
                SceneSolid::new("b", SolidKind::Mesh, solid(0.5)),
            ],
            samples: Vec::new(),
            ..Scene::default()
        }
    }

    #[test]
    fn first_any_level_then_the_level_the_view_asks_for() {
        let mut scene = scene();
        scene.solids[1].visible = false;
        let camera = OrbitView::default().camera(200, 150);
        let mut r = Refiner::new(&scene);
        let c = r.choose(&scene, &camera, None, Purpose::View);
        assert!(c.missing && c.levels.is_empty());
        assert_eq!(c.per_solid, vec![None, None]);
        let mut last = c;
        for _ in 0..4 {
            assert!(r.settle(Duration::from_secs(10)));
            last = r.choose(&scene, &camera, None, Purpose::View);
        }
        assert!(last.is_exact(), "{last:?}");
        let asked = view_level(&camera, scene.solids[0].levels.view_bounds());
        assert_eq!(last.levels, vec![(0, asked)]);
        assert_eq!(last.per_solid, vec![Some(asked), None]);
        assert!(
            scene.solids[1].levels.cached(Level::COARSEST).is_none(),
            "hidden: not built"
        );
    }

    #[test]
    fn the_view_takes_the_level_nearest_its_need_and_a_png_the_renderers() {
        let scene = scene();
        let bounds = scene.solids[0].levels.view_bounds();
        let mut coarser = 0;
        for (w, h) in [(80, 46), (200, 118), (640, 480), (800, 600), (1600, 1200)] {
            let camera = OrbitView::default().camera(w, h);
            let need = lod::needed_error(&camera, bounds);
            let strict = lod::automatic(&camera, bounds);
            let l = view_level(&camera, bounds);
            let e = l.error();
            assert!(e <= std::f64::consts::SQRT_2 * need, "{w}×{h}");
            assert!(
                l == Level::COARSEST || 2.0 * e > std::f64::consts::SQRT_2 * need,
                "{w}×{h}"
            );
            assert!(l <= strict && l.finer(1) >= strict, "{w}×{h}: {l} {strict}");
            coarser += usize::from(l < strict);
            let mut r = Refiner::new(&scene);
            for (purpose, asked) in [(Purpose::View, l), (Purpose::Png, strict)] {
                let mut c = r.choose(&scene, &camera, None, purpose);
                while !c.is_exact() {
                    assert!(r.settle(Duration::from_secs(10)));
                    c = r.choose(&scene, &camera, None, purpose);
                }
                assert_eq!(c.levels[0], (0, asked), "{w}×{h} {purpose:?}");
            }
        }
        assert!(coarser > 0, "the two rules never differed");
    }

    #[test]
    fn a_fixed_error_needs_no_bounds_and_finer_levels_are_used() {
        let scene = scene();
        let camera = OrbitView::default().camera(20, 15);
        let mut r = Refiner::new(&scene);
        let l = Level::new;
        scene.solids[0].levels.get(l(6));
        scene.solids[1].levels.get(l(9));
        let c = r.choose(&scene, &camera, Some(l(5)), Purpose::View);
        // Solid 0: one level finer is drawn as it is. Solid 1: four finer is drawn, but the
        // picture is refining. Both get level 5 built.
        assert_eq!(c.levels, vec![(0, l(6)), (1, l(9))]);
        assert!(c.refining && !c.missing);
        assert!(r.settle(Duration::from_secs(10)));
        assert!(scene.solids[0].levels.cached(l(5)).is_some());
        assert!(scene.solids[1].levels.cached(l(5)).is_some());
        let c = r.choose(&scene, &camera, Some(l(5)), Purpose::View);
        assert_eq!(c.levels, vec![(0, l(5)), (1, l(5))]);
        assert!(c.is_exact());
        // A PNG takes the finer level and asks for nothing.
        let c = r.choose(&scene, &camera, Some(l(4)), Purpose::Png);
        assert_eq!(c.levels, vec![(0, l(5)), (1, l(5))]);
        assert!(c.is_exact() && !r.has_work());
    }

    #[test]
    fn previews_are_never_coarser_than_they_need_nor_finer_than_the_view() {
        let scene = scene();
        let view = OrbitView::default().camera(400, 300);
        let preview = OrbitView::default().camera(100, 75);
        let mut r = Refiner::new(&scene);
        let mut full = r.choose(&scene, &view, None, Purpose::View);
        while !full.is_exact() {
            assert!(r.settle(Duration::from_secs(10)));
            full = r.choose(&scene, &view, None, Purpose::View);
        }
        let asked = |c: &Camera| view_level(c, scene.solids[0].levels.view_bounds());
        let (lv, lp) = (asked(&view), asked(&preview));
        assert!(lp.finer(1) < lv, "{lp} {lv}");
        // Only level 0 and the view's are built: the preview draws the view's.
        let p = r.choose_preview(&preview, None, &full);
        assert_eq!(p.levels[0], (0, lv));
        assert!(r.settle(Duration::from_secs(10)));
        let p = r.choose_preview(&preview, None, &full);
        assert_eq!(p.levels[0], (0, lp), "its own level, once built");
        assert_eq!(p.per_solid[0], Some(lp));
    }
}
