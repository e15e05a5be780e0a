//! The tessellation thread's side: it works off the wants the scheduler leaves in [`Shared`],
//! newest list first, one at a time, and reports each result over a channel.

use std::collections::HashSet;
use std::sync::mpsc;
use std::sync::{Arc, Condvar, Mutex};

use super::{Purpose, Want};
use crate::solid::{Aabb, TessellationLevels};

/// A finished piece of work.
pub(super) enum Done {
    Level,
    Bounds(usize, Aabb),
}

/// The wants of each purpose, and whether the thread is to stop.
#[derive(Default)]
pub(super) struct Wants {
    view: Vec<Want>,
    png: Vec<Want>,
    preview: Vec<Want>,
    pub stop: bool,
}

impl Wants {
    pub fn of(&mut self, purpose: Purpose) -> &mut Vec<Want> {
        match purpose {
            Purpose::View => &mut self.view,
            Purpose::Png => &mut self.png,
            Purpose::Preview => &mut self.preview,
        }
    }

    /// Every want, in the order they are worked off.
    pub fn all(&self) -> impl Iterator<Item = Want> + '_ {
        self.view
            .iter()
            .chain(&self.png)
            .chain(&self.preview)
            .copied()
    }
}

/// What the scheduler and the thread share: the wants, and a signal when they change.
pub(super) struct Shared {
    pub wants: Mutex<Wants>,
    pub changed: Condvar,
}

pub(super) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The thread's side: works off the wants, newest first, and reports each result.
pub(super) struct Worker {
    shared: Arc<Shared>,
    levels: Vec<TessellationLevels>,
    /// Solids whose bounds were computed and reported.
    bounded: HashSet<usize>,
    tx: mpsc::Sender<Done>,
}

impl Worker {
    pub fn new(
        shared: Arc<Shared>,
        levels: Vec<TessellationLevels>,
        tx: mpsc::Sender<Done>,
    ) -> Worker {
        Worker {
            shared,
            levels,
            bounded: HashSet::new(),
            tx,
        }
    }

    pub fn run(mut self) {
        loop {
            let want = {
                let mut wants = lock(&self.shared.wants);
                loop {
                    if wants.stop {
                        return;
                    }
                    if let Some(w) = self.next(&wants) {
                        break w;
                    }
                    wants = self
                        .shared
                        .changed
                        .wait(wants)
                        .unwrap_or_else(|e| e.into_inner());
                }
            };
            if !self.work(want) {
                return;
            }
        }
    }

    /// Does the next unmet want, if any; `false` when there was none.
    pub fn step(&mut self) -> bool {
        let want = self.next(&lock(&self.shared.wants));
        want.is_some_and(|w| self.work(w))
    }

    fn next(&self, wants: &Wants) -> Option<Want> {
        wants.all().find(|&w| match w {
            Want::Level(k, l) => self.levels[k].cached(l).is_none(),
            Want::Bounds(k) => !self.bounded.contains(&k),
        })
    }

    /// Does `want` and reports it; `false` if nobody listens any more.
    fn work(&mut self, want: Want) -> bool {
        let done = match want {
            Want::Level(k, l) => {
                self.levels[k].get(l);
                Done::Level
            }
            Want::Bounds(k) => {
                self.bounded.insert(k);
                Done::Bounds(k, self.levels[k].view_bounds())
            }
        };
        self.tx.send(done).is_ok()
    }
}
