//! A cache of tessellation levels, so rotating never re-tessellates and zooming only steps
//! between cached levels (DESIGN.md §5).

use std::sync::{Arc, Mutex};

use super::{Surface, Tessellation};

/// Level k asks for chordal error `COARSEST_ERROR / 2^k` prism units.
pub const COARSEST_ERROR: f64 = 0.02;
/// The finest level; its error is `COARSEST_ERROR / 2^MAX_LEVEL` ≈ 1.2e-6 prism units.
pub const MAX_LEVEL: u32 = 14;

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

    /// The coarsest level whose requested error is at most `max_error`.
    pub fn level_for(max_error: f64) -> u32 {
        if max_error.is_nan() || max_error <= 0.0 {
            return MAX_LEVEL;
        }
        let k = (COARSEST_ERROR / max_error).log2().ceil();
        k.clamp(0.0, MAX_LEVEL as f64) as u32
    }

    /// The error level `k` asks for.
    pub fn level_error(level: u32) -> f64 {
        COARSEST_ERROR / f64::powi(2.0, level.min(MAX_LEVEL) as i32)
    }

    /// The tessellation at `level` if it is built already; never tessellates (nor waits for a
    /// tessellation in progress).
    pub fn cached(&self, level: u32) -> Option<Arc<Tessellation>> {
        let level = level.min(MAX_LEVEL) as usize;
        self.levels.lock().unwrap_or_else(|e| e.into_inner())[level].clone()
    }

    /// The tessellation at `level`, built on first use.
    pub fn get(&self, level: u32) -> Arc<Tessellation> {
        if let Some(t) = self.cached(level) {
            return t;
        }
        let level = level.min(MAX_LEVEL) as usize;
        // Built outside the lock: tessellating is slow and other levels stay readable.
        let t = Arc::new(self.surface.tessellate(Self::level_error(level as u32)));
        let mut levels = self.levels.lock().unwrap_or_else(|e| e.into_inner());
        levels[level].get_or_insert(t).clone()
    }

    /// The cached tessellation that meets `max_error`.
    pub fn for_error(&self, max_error: f64) -> Arc<Tessellation> {
        self.get(Self::level_for(max_error))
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
        assert!(a.cached(0).is_none() && b.cached(0).is_none());
        let t = a.get(0);
        assert!(Arc::ptr_eq(&b.cached(0).unwrap(), &t));
        assert!(b.cached(1).is_none());
    }

    #[test]
    fn levels_meet_the_request() {
        for e in [1.0, 0.02, 0.019, 1e-3, 2.5e-4, 1e-9] {
            let k = TessellationLevels::level_for(e);
            assert!(
                TessellationLevels::level_error(k) <= e || k == MAX_LEVEL,
                "{e}"
            );
            if k > 0 {
                assert!(
                    TessellationLevels::level_error(k - 1) > e,
                    "{e} not the coarsest"
                );
            }
        }
    }
}
