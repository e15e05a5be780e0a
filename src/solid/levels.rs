//! A cache of tessellation levels, so rotating never re-tessellates and zooming only steps
//! between cached levels (DESIGN.md §5).

use std::sync::{Arc, Mutex};

use super::{Aabb, Surface, Tessellation};

/// Level k asks for chordal error `COARSEST_ERROR / 2^k` prism units.
pub const COARSEST_ERROR: f64 = 0.02;
/// The finest level; its error is `COARSEST_ERROR / 2^MAX_LEVEL` ≈ 1.2e-6 prism units.
pub const MAX_LEVEL: u32 = 14;

/// A tessellation level: level k asks for a chordal error of `COARSEST_ERROR / 2^k` prism
/// units, so each level halves the error of the one before (and about doubles a curved
/// solid's triangles).
///
/// # Guarantees
/// `0 ≤ index ≤ MAX_LEVEL`: every constructor clamps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Level(u32);

impl Level {
    /// Level 0, [`COARSEST_ERROR`].
    pub const COARSEST: Level = Level(0);
    /// Level [`MAX_LEVEL`].
    pub const FINEST: Level = Level(MAX_LEVEL);

    /// Level `k`, clamped to [`MAX_LEVEL`].
    pub fn new(k: u32) -> Level {
        Level(k.min(MAX_LEVEL))
    }

    /// The coarsest level whose requested error is at most `max_error` (the finest for a
    /// non-positive or NaN error).
    pub fn for_error(max_error: f64) -> Level {
        if max_error.is_nan() || max_error <= 0.0 {
            return Level::FINEST;
        }
        let k = (COARSEST_ERROR / max_error).log2().ceil();
        Level(k.clamp(0.0, MAX_LEVEL as f64) as u32)
    }

    /// k.
    pub fn index(self) -> u32 {
        self.0
    }

    /// The chordal error this level asks for (prism units).
    pub fn error(self) -> f64 {
        COARSEST_ERROR / f64::powi(2.0, self.0 as i32)
    }

    /// `n` levels finer, at most [`Level::FINEST`].
    pub fn finer(self, n: u32) -> Level {
        Level::new(self.0.saturating_add(n))
    }

    /// Every level from `self` to `last` (inclusive; empty when `last` is coarser).
    pub fn up_to(self, last: Level) -> impl DoubleEndedIterator<Item = Level> {
        (self.0..=last.0).map(Level)
    }

    /// Every level, coarsest first.
    pub fn all() -> impl DoubleEndedIterator<Item = Level> {
        Level::COARSEST.up_to(Level::FINEST)
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// Lazily built tessellations of one surface, one per level.
///
/// Clones share the cache: a level built through one is there for all (so a background thread
/// can build levels for a scene it does not own).
#[derive(Clone)]
pub struct TessellationLevels {
    surface: Arc<dyn Surface>,
    levels: Arc<Mutex<Vec<Option<Arc<Tessellation>>>>>,
}

impl TessellationLevels {
    pub fn new(surface: Arc<dyn Surface>) -> Self {
        TessellationLevels {
            surface,
            levels: Arc::new(Mutex::new(vec![None; MAX_LEVEL as usize + 1])),
        }
    }

    pub fn surface(&self) -> &Arc<dyn Surface> {
        &self.surface
    }

    /// The tessellation at `level` if it is built already; never tessellates (nor waits for a
    /// tessellation in progress).
    pub fn cached(&self, level: Level) -> Option<Arc<Tessellation>> {
        self.levels.lock().unwrap_or_else(|e| e.into_inner())[level.0 as usize].clone()
    }

    /// The tessellation at `level`, built on first use.
    pub fn get(&self, level: Level) -> Arc<Tessellation> {
        if let Some(t) = self.cached(level) {
            return t;
        }
        // Built outside the lock: tessellating is slow and other levels stay readable.
        let t = Arc::new(self.surface.tessellate(level.error()));
        let mut levels = self.levels.lock().unwrap_or_else(|e| e.into_inner());
        levels[level.0 as usize].get_or_insert(t).clone()
    }

    /// Bounds holding the exact solid, for choosing its levels: the surface's own, or, where
    /// those cost a tessellation ([`Surface::bounds_need_tessellation`]), the coarsest
    /// level's grown by twice its error (a view makes that level anyway: its framing and
    /// mean chord).
    pub fn view_bounds(&self) -> Aabb {
        if self.surface.bounds_need_tessellation() {
            self.get(Level::COARSEST).grown_bounds()
        } else {
            self.surface.bounds()
        }
    }

    /// The cached tessellation that meets `max_error`.
    pub fn for_error(&self, max_error: f64) -> Arc<Tessellation> {
        self.get(Level::for_error(max_error))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_levels_and_cached_never_builds() {
        let mesh = crate::solid::shapes::icosphere(1, glam::DVec3::splat(0.3), 0.1);
        let solid = crate::solid::mesh_solid::MeshSolid::new(mesh).unwrap();
        let a = TessellationLevels::new(Arc::new(solid));
        let b = a.clone();
        assert!(a.cached(Level::COARSEST).is_none() && b.cached(Level::COARSEST).is_none());
        let t = a.get(Level::COARSEST);
        assert!(Arc::ptr_eq(&b.cached(Level::COARSEST).unwrap(), &t));
        assert!(b.cached(Level::new(1)).is_none());
    }

    #[test]
    fn levels_clamp_and_halve() {
        assert_eq!(Level::new(99), Level::FINEST);
        assert_eq!(Level::FINEST.finer(3), Level::FINEST);
        assert_eq!(Level::for_error(f64::NAN), Level::FINEST);
        assert_eq!(Level::for_error(-1.0), Level::FINEST);
        assert_eq!(Level::all().count(), MAX_LEVEL as usize + 1);
        for l in Level::COARSEST.up_to(Level::new(MAX_LEVEL - 1)) {
            assert_eq!(l.error(), 2.0 * l.finer(1).error());
        }
    }

    #[test]
    fn levels_meet_the_request() {
        for e in [1.0, 0.02, 0.019, 1e-3, 2.5e-4, 1e-9] {
            let k = Level::for_error(e);
            assert!(k.error() <= e || k == Level::FINEST, "{e}");
            if k > Level::COARSEST {
                assert!(
                    Level::new(k.index() - 1).error() > e,
                    "{e} not the coarsest"
                );
            }
        }
    }
}
