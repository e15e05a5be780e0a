//! The per-pixel sweep (DESIGN.md §6): from a pixel's sorted fragments to the stretches of its
//! ray and the solids that occupy each.
//!
//! Each solid has a winding counter, +1 where the ray enters it and −1 where it leaves. A ray
//! that starts inside a solid (the camera, or the near plane, inside it) has one more leaving
//! than entering fragment, so every counter starts at minus its solid's net count and the first
//! stretch runs from the near plane. All events of one depth are applied before the next
//! stretch is emitted; a solid occupies a stretch where its winding is > 0. A pixel is
//! *unbalanced* when some solid's net count is neither 0 nor −1, or its winding goes negative.

use rayon::prelude::*;

use super::clip::ClipSpace;
use super::fragment::{Band, Fragment, FragmentLists};

/// What a pixel's sweep reports, in the order along the ray.
pub trait RaySink {
    /// What the sink writes per pixel into the output image.
    type Value: Send;

    /// A new pixel starts.
    fn begin(&mut self, x: u32, y: u32);

    /// The stretch `[start, end)` of the ray (distances along it, prism units, `start < end`)
    /// lies inside exactly the solids `inside` (increasing, non-empty).
    fn segment(&mut self, start: f64, end: f64, inside: &[u32]);

    /// The ray enters `solid` from outside it at `distance` through the triangle `tag`; called
    /// after the stretches in front of it.
    fn enter(&mut self, _solid: u32, _distance: f64, _tag: u32) {}

    /// A fragment's depth is NaN (from non-finite input): the pixel's values are undefined.
    fn invalid(&mut self) {}

    /// The pixel is done: write its values.
    fn finish(&mut self, out: &mut [Self::Value]);

    /// Pixels `x..x + n` of row `y` have no fragments (most of an image). `out` holds their
    /// values, zero on entry; by default each is a pixel with nothing in it.
    fn empty(&mut self, x: u32, y: u32, n: u32, out: &mut [Self::Value]) {
        let per_pixel = out.len() / n.max(1) as usize;
        for (k, out) in out.chunks_exact_mut(per_pixel.max(1)).enumerate() {
            self.begin(x + k as u32, y);
            self.finish(out);
        }
    }
}

/// What the sweep found at one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelStatus {
    pub balanced: bool,
    /// A fragment had a NaN depth.
    pub nan: bool,
}

/// Counts over an image.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepCounts {
    pub unbalanced: usize,
    pub nan: usize,
}

/// Per-band scratch state of the sweep (reused from pixel to pixel, so nothing is allocated
/// per pixel).
pub struct Sweeper {
    solids: usize,
    /// The solids seen at the current pixel, increasing, and their windings.
    ids: Vec<u32>,
    winding: Vec<i32>,
    /// The solids whose winding is > 0, increasing.
    inside: Vec<u32>,
}

impl Sweeper {
    pub fn new(solids: usize) -> Sweeper {
        Sweeper {
            solids,
            ids: Vec::new(),
            winding: Vec::new(),
            inside: Vec::new(),
        }
    }

    /// Sweeps one pixel's sorted fragments. `near` is the distance along the ray of the near
    /// plane and `factor` turns view depth into distance along the ray. Fragments of solids
    /// beyond the sweeper's count are ignored; a NaN depth (they sort last) ends the sweep and
    /// calls [`RaySink::invalid`].
    pub fn sweep(
        &mut self,
        fragments: &[Fragment],
        near: f64,
        factor: f64,
        sink: &mut impl RaySink,
    ) -> PixelStatus {
        // The commonest pixel: one solid, entered once and left once.
        if let [a, b] = fragments {
            let s = a.solid();
            if b.solid() == s
                && a.entering()
                && !b.entering()
                && a.depth_bits() < b.depth_bits()
                && (s as usize) < self.solids
                && !b.depth().is_nan()
            {
                let enter = (f64::from(a.depth()) * factor).max(near);
                let exit = (f64::from(b.depth()) * factor).max(near);
                if exit > enter {
                    sink.segment(enter, exit, &[s]);
                }
                sink.enter(s, enter, a.tag);
                return PixelStatus {
                    balanced: true,
                    nan: false,
                };
            }
        }
        self.sweep_general(fragments, near, factor, sink)
    }

    /// The slot of solid `s` among the pixel's solids (they are few: a linear search).
    #[inline]
    fn slot(&self, s: u32) -> Option<usize> {
        self.ids.iter().position(|&i| i == s)
    }

    fn sweep_general(
        &mut self,
        fragments: &[Fragment],
        near: f64,
        factor: f64,
        sink: &mut impl RaySink,
    ) -> PixelStatus {
        let mut status = PixelStatus {
            balanced: true,
            nan: false,
        };
        // Net count per solid; each winding starts at minus it.
        self.ids.clear();
        self.winding.clear();
        for f in fragments {
            let s = f.solid();
            if s as usize >= self.solids {
                continue;
            }
            let k = match self.slot(s) {
                Some(k) => k,
                None => {
                    // Keep the solids increasing: push and bubble down (there are few, and
                    // `Vec::insert` would call memmove for each).
                    self.ids.push(s);
                    self.winding.push(0);
                    let mut k = self.ids.len() - 1;
                    while k > 0 && self.ids[k - 1] > s {
                        self.ids.swap(k - 1, k);
                        self.winding.swap(k - 1, k);
                        k -= 1;
                    }
                    k
                }
            };
            self.winding[k] -= if f.entering() { 1 } else { -1 };
        }
        status.balanced = self.winding.iter().all(|&w| matches!(w, 0 | 1));
        self.refresh_inside();

        let mut from = near;
        let mut i = 0;
        while i < fragments.len() {
            let bits = fragments[i].depth_bits();
            let depth = f64::from(fragments[i].depth());
            if depth.is_nan() {
                status.nan = true;
                sink.invalid();
                break;
            }
            let at = (depth * factor).max(near);
            if !self.inside.is_empty() && at > from {
                sink.segment(from, at, &self.inside);
            }
            // Apply every event of this depth together. Fragments are sorted by (depth, solid,
            // facing), so each solid's events of this depth are one run, leaving before entering.
            let mut changed = false;
            while i < fragments.len() && fragments[i].depth_bits() == bits {
                let s = fragments[i].solid();
                let mut j = i;
                let mut entry_tag = None;
                let mut change = 0;
                while j < fragments.len()
                    && fragments[j].depth_bits() == bits
                    && fragments[j].solid() == s
                {
                    if fragments[j].entering() {
                        change += 1;
                        entry_tag.get_or_insert(fragments[j].tag);
                    } else {
                        change -= 1;
                    }
                    j += 1;
                }
                if let Some(k) = self.slot(s) {
                    let before = self.winding[k];
                    let w = before + change;
                    self.winding[k] = w;
                    status.balanced &= w >= 0;
                    if (before > 0) != (w > 0) {
                        changed = true;
                        if let (true, Some(tag)) = (w > 0, entry_tag) {
                            sink.enter(s, at, tag);
                        }
                    }
                }
                i = j;
            }
            if changed {
                self.refresh_inside();
            }
            from = at;
        }
        status
    }

    fn refresh_inside(&mut self) {
        self.inside.clear();
        for (&s, &w) in self.ids.iter().zip(&self.winding) {
            if w > 0 {
                self.inside.push(s);
            }
        }
    }
}

/// `n` zeros, written on all cores (a large image's zeroing is otherwise a sequential pass).
pub fn zeros<T: Default + Send>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    v.par_extend(
        (0..n)
            .into_par_iter()
            .with_min_len(1 << 16)
            .map(|_| T::default()),
    );
    v
}

/// Sweeps every pixel of `lists` on all cores: a sink per band from `make(first row, rows)`, writing
/// `per_pixel` values a pixel into `out` (row-major, `out.len() == per_pixel · width · height`,
/// zero-filled: sinks may leave empty pixels alone).
/// Returns the sinks in band order and the counts of unbalanced and NaN pixels.
pub fn sweep_image<S, F>(
    lists: &FragmentLists,
    clip: &ClipSpace,
    solids: usize,
    out: &mut [S::Value],
    per_pixel: usize,
    make: F,
) -> (Vec<S>, SweepCounts)
where
    S: RaySink + Send,
    F: Fn(u32, u32) -> S + Sync,
{
    let width = lists.width;
    assert!(per_pixel > 0 && out.len() == per_pixel * (width * lists.height) as usize);
    let chunk = per_pixel * (width * lists.band_rows) as usize;
    let results: Vec<(S, SweepCounts)> = lists
        .bands
        .par_iter()
        .zip(out.par_chunks_mut(chunk))
        .map(|(band, out)| {
            let mut sink = make(band.y0, band.rows);
            let counts = sweep_band(band, width, clip, solids, out, per_pixel, &mut sink);
            (sink, counts)
        })
        .collect();
    let counts = SweepCounts {
        unbalanced: results.iter().map(|r| r.1.unbalanced).sum(),
        nan: results.iter().map(|r| r.1.nan).sum(),
    };
    (results.into_iter().map(|r| r.0).collect(), counts)
}

/// Sweeps the pixels of one band into its rows of the output.
// Out of line: one call a band, and profiles then name the stage.
#[inline(never)]
fn sweep_band<S: RaySink>(
    band: &Band,
    width: u32,
    clip: &ClipSpace,
    solids: usize,
    out: &mut [S::Value],
    per_pixel: usize,
    sink: &mut S,
) -> SweepCounts {
    let mut sweeper = Sweeper::new(solids);
    let mut counts = SweepCounts::default();
    let pixels = band.rows * width;
    // The empty pixels from `from` up to `to` (band pixel indices), split at row ends.
    let gap = |sink: &mut S, out: &mut [S::Value], from: u32, to: u32| {
        let mut p = from;
        while p < to {
            let (row, x) = (p / width, p % width);
            let n = (width - x).min(to - p);
            let span = &mut out[p as usize * per_pixel..(p + n) as usize * per_pixel];
            sink.empty(x, band.y0 + row, n, span);
            p += n;
        }
    };
    let f = &band.fragments;
    let (mut a, mut next) = (0usize, 0u32);
    // The row of the current pixel and its first pixel, stepped (pixels only increase).
    let (mut row, mut row_start) = (0u32, 0u32);
    while a < f.len() {
        let p = f[a].pixel;
        let mut b = a + 1;
        while b < f.len() && f[b].pixel == p {
            b += 1;
        }
        gap(sink, out, next, p);
        while p >= row_start + width {
            row += 1;
            row_start += width;
        }
        let (x, y) = (p - row_start, band.y0 + row);
        let factor = clip.ray_factor(x, y);
        sink.begin(x, y);
        let status = sweeper.sweep(&f[a..b], clip.near() * factor, factor, sink);
        counts.unbalanced += usize::from(!status.balanced);
        counts.nan += usize::from(status.nan);
        sink.finish(&mut out[p as usize * per_pixel..(p as usize + 1) * per_pixel]);
        next = p + 1;
        a = b;
    }
    gap(sink, out, next, pixels);
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records what the sweep reports.
    #[derive(Default)]
    struct Log {
        segments: Vec<(f64, f64, Vec<u32>)>,
        entered: Vec<(u32, f64)>,
    }

    impl RaySink for Log {
        type Value = ();
        fn begin(&mut self, _: u32, _: u32) {}
        fn segment(&mut self, a: f64, b: f64, inside: &[u32]) {
            self.segments.push((a, b, inside.to_vec()));
        }
        fn enter(&mut self, s: u32, d: f64, _: u32) {
            self.entered.push((s, d));
        }
        fn finish(&mut self, _: &mut [()]) {}
    }

    fn run(f: &[(f64, u32, bool)]) -> (Log, bool) {
        let mut v: Vec<Fragment> = f
            .iter()
            .map(|&(d, s, e)| Fragment::new(d, s, e, 0, 0))
            .collect();
        v.sort();
        let mut log = Log::default();
        let status = Sweeper::new(3).sweep(&v, 0.5, 1.0, &mut log);
        (log, status.balanced)
    }

    #[test]
    fn overlapping_solids() {
        let (log, ok) = run(&[
            (1.0, 0, true),
            (3.0, 0, false),
            (2.0, 1, true),
            (4.0, 1, false),
        ]);
        assert!(ok);
        assert_eq!(
            log.segments,
            vec![
                (1.0, 2.0, vec![0]),
                (2.0, 3.0, vec![0, 1]),
                (3.0, 4.0, vec![1])
            ]
        );
        assert_eq!(log.entered, vec![(0, 1.0), (1, 2.0)]);
    }

    #[test]
    fn coincident_faces_do_not_overlap() {
        // Solid 0 ends where solid 1 begins, at the same depth.
        let (log, ok) = run(&[
            (1.0, 0, true),
            (2.0, 0, false),
            (2.0, 1, true),
            (3.0, 1, false),
        ]);
        assert!(ok);
        assert!(
            log.segments.iter().all(|s| s.2.len() == 1),
            "{:?}",
            log.segments
        );
    }

    #[test]
    fn starting_inside_counts_from_the_near_plane() {
        let (log, ok) = run(&[(2.0, 0, false), (1.0, 1, false)]);
        assert!(ok);
        assert_eq!(
            log.segments,
            vec![(0.5, 1.0, vec![0, 1]), (1.0, 2.0, vec![0])]
        );
        assert!(log.entered.is_empty());
    }

    #[test]
    fn unbalanced_pixels_are_caught() {
        assert!(!run(&[(1.0, 0, true)]).1);
        assert!(!run(&[(1.0, 0, false), (2.0, 0, false)]).1);
        // Net 0 but leaving before entering: the winding goes negative.
        assert!(!run(&[(1.0, 0, false), (2.0, 0, true)]).1);
        assert!(run(&[]).1);
    }

    #[test]
    fn nan_depths_are_reported() {
        let mut v = vec![
            Fragment::new(1.0, 0, true, 0, 0),
            Fragment::new(f64::NAN, 0, false, 0, 0),
        ];
        v.sort();
        let s = Sweeper::new(1).sweep(&v, 0.0, 1.0, &mut Log::default());
        assert!(s.nan);
    }
}
