//! The per-pixel sweep (DESIGN.md §6): from a pixel's sorted fragments to the stretches of its
//! ray and the solids that occupy each.
//!
//! Each solid has a winding counter, +1 where the ray enters it and −1 where it leaves. A ray
//! that starts inside a solid (the camera, or the near plane, inside it) has one more leaving
//! than entering fragment, so every counter starts at minus its solid's net count and the first
//! stretch runs from the near plane. All events of one depth are applied before the next
//! stretch is emitted; a solid occupies a stretch where its winding is > 0. A pixel is
//! *unbalanced* when some solid's net count is neither 0 nor −1, or its winding goes negative.
//!
//! Only the ray's [`RayWindow`] counts: from the near plane, or where the ray enters the clip
//! region if that is later, to where it leaves the region (DESIGN.md §4: every solid is
//! clipped to the prism). Each crossing's distance is clamped into the window, so a stretch
//! outside it has no length and one across its ends is cut there; the windings, and so the
//! balance, are those of the whole ray.
//!
//! Most pixels are of two kinds that need none of this bookkeeping: one solid entered and then
//! left ([`OneStretch`]), and two solids each entered and then left ([`TwoSolids`]). An image's
//! sweep hands them to the sink whole ([`RaySink::one_stretch`], [`RaySink::two_solids`]), so
//! a sink can do in one call what the stretches would tell it.

mod image;
mod window;

pub use image::{sweep_image, Swept};
pub use window::{region_cutting, RayWindow};

use crate::render::raster::fragment::{Fragment, Source};

/// What a pixel's sweep reports, in the order along the ray.
///
/// The calls that end pixels (`finish`, `one_stretch`, `two_solids`, `empty`) write all the
/// values of those pixels in `out`, or leave them to [`RaySink::end_band`] or a later pass of
/// the sink's own: an image's output buffer is not cleared first.
pub trait RaySink {
    /// What the sink writes per pixel into the output image.
    type Value: Send;

    /// A new pixel starts.
    fn begin(&mut self, x: u32, y: u32);

    /// The stretch `[start, end)` of the ray (distances along it, prism units, `start < end`)
    /// lies inside exactly the solids `inside` (increasing, non-empty).
    fn segment(&mut self, start: f64, end: f64, inside: &[u32]);

    /// The ray enters `solid` from outside it at `distance` through the triangle `tag`, inside
    /// the ray's window; called after the stretches in front of it.
    fn enter(&mut self, _solid: u32, _distance: f64, _tag: u32) {}

    /// A fragment's depth is NaN (from non-finite input): the pixel's values are undefined.
    fn invalid(&mut self) {}

    /// The pixel is done: write its values.
    fn finish(&mut self, out: &mut [Self::Value]);

    /// A whole pixel of the commonest kind (begun, not finished): by default what the sweep
    /// of its fragments calls, then `finish`.
    #[inline]
    fn one_stretch(&mut self, one: OneStretch, out: &mut [Self::Value]) {
        one.replay(self);
        self.finish(out);
    }

    /// A whole pixel of the next commonest kind (begun, not finished) seen through `window`.
    /// By default what the sweep of its fragments calls, then `finish`.
    #[inline]
    fn two_solids(&mut self, two: &TwoSolids<'_>, window: RayWindow, out: &mut [Self::Value]) {
        two.replay(window, self);
        self.finish(out);
    }

    /// Every pixel of the sink's band has ended: `out` holds the values of the whole band
    /// (row-major from its first row). A sink that left some pixels' values for later may
    /// write them here.
    fn end_band(&mut self, _out: &mut [Self::Value]) {}

    /// Pixels `x..x + n` of row `y` have no fragments (most of an image). `out` holds their
    /// values; by default each is a pixel with nothing in it.
    fn empty(&mut self, x: u32, y: u32, n: u32, out: &mut [Self::Value]) {
        let per_pixel = out.len() / n.max(1) as usize;
        for (k, out) in out.chunks_exact_mut(per_pixel.max(1)).enumerate() {
            self.begin(x + k as u32, y);
            self.finish(out);
        }
    }
}

/// The commonest pixel: its fragments are one solid's, entered once and then left once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneStretch {
    pub solid: u32,
    /// Distances along the ray where it enters and leaves, clamped into its window
    /// (`enter ≤ exit`).
    pub enter: f64,
    pub exit: f64,
    /// The triangle it enters through.
    pub tag: u32,
    /// Whether it enters inside the window (otherwise the stretch starts at the window's
    /// start, or has no length).
    pub entered: bool,
}

impl OneStretch {
    /// The stretch of a pixel's sorted `fragments`, if they are one solid (below `solids`)
    /// entered and then left at distinct, non-NaN depths, seen through `window`.
    #[inline]
    pub fn of(
        fragments: &[Fragment],
        sources: &[Source],
        window: RayWindow,
        solids: usize,
    ) -> Option<OneStretch> {
        let [a, b] = fragments else {
            return None;
        };
        let (sa, sb) = (sources[a.source() as usize], sources[b.source() as usize]);
        let s = sa.solid();
        (sa.entering()
            && sb == Source::new(s, false, sb.tag())
            && a.depth_bits() < b.depth_bits()
            && b.depth_bits() <= f32::INFINITY.to_bits()
            && (s as usize) < solids)
            .then(|| {
                let enter = window.distance(a.depth());
                OneStretch {
                    solid: s,
                    enter: window.clamp(enter),
                    exit: window.clamp(window.distance(b.depth())),
                    tag: sa.tag(),
                    entered: window.admits(enter),
                }
            })
    }

    /// What the sweep sends a sink for this pixel.
    #[inline]
    pub fn replay(self, sink: &mut (impl RaySink + ?Sized)) {
        if self.entered {
            sink.enter(self.solid, self.enter, self.tag);
        }
        if self.exit > self.enter {
            sink.segment(self.enter, self.exit, &[self.solid]);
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

impl std::iter::Sum for SweepCounts {
    fn sum<I: Iterator<Item = SweepCounts>>(counts: I) -> SweepCounts {
        counts.fold(SweepCounts::default(), |a, b| SweepCounts {
            unbalanced: a.unbalanced + b.unbalanced,
            nan: a.nan + b.nan,
        })
    }
}

/// Per-band scratch state of the sweep (reused from pixel to pixel, so nothing is allocated
/// per pixel).
///
/// # Guarantees
/// Between pixels, every per-solid entry is at rest: winding and change 0, entry `u32::MAX`,
/// not seen.
pub struct Sweeper {
    solids: usize,
    /// Per solid: its winding, the change of the events at the current depth, the least tag
    /// entering it there (`u32::MAX`: none) and whether the pixel has fragments of it.
    winding: Vec<i32>,
    change: Vec<i32>,
    entry: Vec<u32>,
    seen: Vec<bool>,
    /// The solids the pixel has fragments of, increasing.
    present: Vec<u32>,
    /// The solids with events at the current depth, increasing.
    group: Vec<u32>,
    /// The solids whose winding is > 0, increasing.
    inside: Vec<u32>,
}

impl Sweeper {
    pub fn new(solids: usize) -> Sweeper {
        Sweeper {
            solids,
            winding: vec![0; solids],
            change: vec![0; solids],
            entry: vec![u32::MAX; solids],
            seen: vec![false; solids],
            present: Vec::new(),
            group: Vec::new(),
            inside: Vec::new(),
        }
    }

    /// Sweeps one pixel's fragments, sorted by depth, whose sources are in `sources`, seen
    /// through `window` (see the module's notes), and ends the pixel in `out`. The two commonest kinds of pixel go to the
    /// sink whole ([`RaySink::one_stretch`], [`RaySink::two_solids`]); any other is swept in
    /// general and then [`RaySink::finish`]ed. Fragments of solids beyond the sweeper's count
    /// are ignored; a NaN depth (they sort last) ends the sweep and calls
    /// [`RaySink::invalid`]. The result does not depend on the order of fragments of equal
    /// depth.
    #[inline]
    pub fn sweep<S: RaySink>(
        &mut self,
        fragments: &[Fragment],
        sources: &[Source],
        window: RayWindow,
        sink: &mut S,
        out: &mut [S::Value],
    ) -> PixelStatus {
        const BALANCED: PixelStatus = PixelStatus {
            balanced: true,
            nan: false,
        };
        if let Some(one) = OneStretch::of(fragments, sources, window, self.solids) {
            sink.one_stretch(one, out);
            return BALANCED;
        }
        if let Some(two) = TwoSolids::of(fragments, sources, self.solids) {
            sink.two_solids(&two, window, out);
            return BALANCED;
        }
        let status = self.sweep_general(fragments, sources, window, sink);
        sink.finish(out);
        status
    }

    /// [`Sweeper::sweep`] without looking for the two commonest kinds of pixel first, nor
    /// ending the pixel.
    fn sweep_general(
        &mut self,
        fragments: &[Fragment],
        sources: &[Source],
        window: RayWindow,
        sink: &mut impl RaySink,
    ) -> PixelStatus {
        let solids = self.solids;
        // Net count per solid; each winding starts at minus it.
        self.present.clear();
        for f in fragments {
            let src = sources[f.source() as usize];
            let s = src.solid() as usize;
            if s >= solids {
                continue;
            }
            if !self.seen[s] {
                self.seen[s] = true;
                self.present.push(s as u32);
            }
            self.winding[s] += if src.entering() { -1 } else { 1 };
        }
        self.present.sort_unstable();
        let mut status = PixelStatus {
            balanced: true,
            nan: false,
        };
        self.inside.clear();
        for &s in &self.present {
            let w = self.winding[s as usize];
            status.balanced &= matches!(w, 0 | 1);
            if w > 0 {
                self.inside.push(s);
            }
        }

        let mut from = window.start;
        let mut i = 0;
        while i < fragments.len() {
            let bits = fragments[i].depth_bits();
            if bits > f32::INFINITY.to_bits() {
                // NaN (they sort last).
                status.nan = true;
                sink.invalid();
                break;
            }
            let raw = window.distance(fragments[i].depth());
            let at = window.clamp(raw);
            // Entries outside the window are not the clipped solid's surface.
            let entries = window.admits(raw);
            if !self.inside.is_empty() && at > from {
                sink.segment(from, at, &self.inside);
            }
            let mut j = i + 1;
            while j < fragments.len() && fragments[j].depth_bits() == bits {
                j += 1;
            }
            if j == i + 1 {
                // One event at this depth (the common case).
                let src = sources[fragments[i].source() as usize];
                let s = src.solid() as usize;
                if s < solids {
                    let change = if src.entering() { 1 } else { -1 };
                    let tag = if entries { src.tag() } else { u32::MAX };
                    self.apply(s, change, tag, at, &mut status, sink);
                }
            } else {
                // Gather every event of this depth, per solid, then apply them together.
                self.group.clear();
                for f in &fragments[i..j] {
                    let src = sources[f.source() as usize];
                    let s = src.solid() as usize;
                    if s >= solids {
                        continue;
                    }
                    if !self.group.contains(&(s as u32)) {
                        self.group.push(s as u32);
                    }
                    if src.entering() {
                        self.change[s] += 1;
                        if entries {
                            self.entry[s] = self.entry[s].min(src.tag());
                        }
                    } else {
                        self.change[s] -= 1;
                    }
                }
                self.group.sort_unstable();
                for g in 0..self.group.len() {
                    let s = self.group[g] as usize;
                    let change = std::mem::take(&mut self.change[s]);
                    let entry = std::mem::replace(&mut self.entry[s], u32::MAX);
                    self.apply(s, change, entry, at, &mut status, sink);
                }
            }
            from = at;
            i = j;
        }
        for &s in &self.present {
            self.winding[s as usize] = 0;
            self.seen[s as usize] = false;
        }
        status
    }

    /// Applies the net `change` of solid `s`'s events at distance `at`, of which `entry` is
    /// the least entering tag (`u32::MAX`: none), keeping `inside` increasing.
    #[inline]
    fn apply(
        &mut self,
        s: usize,
        change: i32,
        entry: u32,
        at: f64,
        status: &mut PixelStatus,
        sink: &mut impl RaySink,
    ) {
        let before = self.winding[s];
        let w = before + change;
        self.winding[s] = w;
        status.balanced &= w >= 0;
        if (before > 0) == (w > 0) {
            return;
        }
        // `inside` holds a few solids: shift by hand (`Vec::insert` and `remove` call memmove).
        let inside = &mut self.inside;
        if w > 0 {
            inside.push(s as u32);
            let mut k = inside.len() - 1;
            while k > 0 && inside[k - 1] > s as u32 {
                inside.swap(k - 1, k);
                k -= 1;
            }
            if entry != u32::MAX {
                sink.enter(s as u32, at, entry);
            }
        } else if let Some(k) = inside.iter().position(|&i| i == s as u32) {
            for j in k..inside.len() - 1 {
                inside[j] = inside[j + 1];
            }
            inside.pop();
        }
    }
}

/// The next commonest pixel, where two solids overlap or follow each other: its four sorted
/// fragments are two solids', each entered once and then left once, at distinct non-NaN
/// depths, the first solid entered first (so the general sweep would start outside both, apply
/// one event a depth and find the pixel balanced).
#[derive(Debug, Clone, Copy)]
pub struct TwoSolids<'a> {
    pub fragments: &'a [Fragment; 4],
    /// The fragments' sources, in the same order.
    pub sources: [Source; 4],
    /// The solid the ray enters first, and the other one.
    pub first: u32,
    pub second: u32,
    /// The crossing (1, 2 or 3) where the ray leaves `first`: before, inside or after `second`.
    pub first_exit: usize,
}

impl<'a> TwoSolids<'a> {
    /// The pixel of sorted `fragments` (sources in `sources`), if it is of this kind with both
    /// solids below `solids`.
    #[inline]
    pub fn of(fragments: &'a [Fragment], sources: &[Source], solids: usize) -> Option<Self> {
        let four: &[Fragment; 4] = fragments.try_into().ok()?;
        let src = four.map(|f| sources[f.source() as usize]);
        let (first_exit, second) = two_intervals(&four.map(|f| f.depth_bits()), &src, solids)?;
        Some(TwoSolids {
            fragments: four,
            sources: src,
            first: src[0].solid(),
            second,
            first_exit,
        })
    }

    /// The crossings' distances along the ray, clamped into `window`.
    #[inline]
    pub fn distances(&self, window: RayWindow) -> [f64; 4] {
        self.fragments
            .map(|f| window.clamp(window.distance(f.depth())))
    }

    /// What the sweep sends a sink for this pixel seen through `window`.
    #[inline]
    pub fn replay(&self, window: RayWindow, sink: &mut (impl RaySink + ?Sized)) {
        let mut inside = [0u32; 2];
        let mut n = 0;
        let mut from = window.start;
        for (f, src) in self.fragments.iter().zip(self.sources) {
            let raw = window.distance(f.depth());
            let at = window.clamp(raw);
            if n > 0 && at > from {
                sink.segment(from, at, &inside[..n]);
            }
            let s = src.solid();
            if src.entering() {
                // Kept increasing.
                inside[n] = s;
                if n == 1 && inside[0] > s {
                    inside.swap(0, 1);
                }
                n += 1;
                if window.admits(raw) {
                    sink.enter(s, at, src.tag());
                }
            } else {
                if inside[0] == s {
                    inside[0] = inside[1];
                }
                n -= 1;
            }
            from = at;
        }
    }
}

/// Whether four fragments of increasing, distinct, non-NaN depths (`bits`) from `src` are two
/// solids below `solids`, each entered once and then left once, the first entered first (see
/// [`TwoSolids`]); if so, where the first is left and which the second solid is.
#[inline]
fn two_intervals(bits: &[u32; 4], src: &[Source; 4], solids: usize) -> Option<(usize, u32)> {
    if !(bits[0] < bits[1]
        && bits[1] < bits[2]
        && bits[2] < bits[3]
        && bits[3] <= f32::INFINITY.to_bits()
        && src[0].entering())
    {
        return None;
    }
    let s = src[0].solid();
    // The other solid's two fragments, and the first solid's exit.
    let (mut other, mut exit) = ([0usize; 2], 0usize);
    let mut k = 0;
    for (i, f) in src.iter().enumerate().skip(1) {
        if f.solid() == s {
            exit = i;
        } else if k < 2 {
            other[k] = i;
            k += 1;
        } else {
            return None;
        }
    }
    let t = src[other[0]].solid();
    (k == 2
        && src[other[1]].solid() == t
        && src[other[0]].entering()
        && !src[other[1]].entering()
        && !src[exit].entering()
        && (s as usize) < solids
        && (t as usize) < solids)
        .then_some((exit, t))
}

/// Two-solid pixels for the sinks' tests of [`RaySink::two_solids`].
#[cfg(test)]
pub(crate) mod two_solid_cases {
    use crate::render::raster::fragment::{Fragment, Source};

    /// Crossings as (solid, entering), in depth order: each way two of three solids can follow
    /// each other along a ray, either solid first.
    pub const ORDERS: [[(u32, bool); 4]; 7] = [
        [(0, true), (0, false), (2, true), (2, false)],
        [(0, true), (2, true), (0, false), (2, false)],
        [(0, true), (2, true), (2, false), (0, false)],
        [(2, true), (0, true), (2, false), (0, false)],
        [(2, true), (0, true), (0, false), (2, false)],
        [(1, true), (1, false), (0, true), (0, false)],
        [(1, true), (0, true), (1, false), (0, false)],
    ];

    /// The sorted fragments of crossings `order` at increasing `depths`, and their sources.
    pub fn pixel(order: &[(u32, bool); 4], depths: [f64; 4]) -> (Vec<Fragment>, Vec<Source>) {
        let sources = (5..)
            .zip(order)
            .map(|(tag, &(s, e))| Source::new(s, e, tag));
        let fragments = (0..4).map(|k| Fragment::new(depths[k], k as u32));
        (fragments.collect(), sources.collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records what the sweep reports.
    #[derive(Default)]
    struct Log {
        segments: Vec<(f64, f64, Vec<u32>)>,
        entered: Vec<(u32, f64)>,
        /// Stretches (false) and entries (true) in the order reported.
        order: Vec<bool>,
    }

    impl RaySink for Log {
        type Value = ();
        fn begin(&mut self, _: u32, _: u32) {}
        fn segment(&mut self, a: f64, b: f64, inside: &[u32]) {
            self.segments.push((a, b, inside.to_vec()));
            self.order.push(false);
        }
        fn enter(&mut self, s: u32, d: f64, _: u32) {
            self.entered.push((s, d));
            self.order.push(true);
        }
        fn finish(&mut self, _: &mut [()]) {}
    }

    /// Sweeps fragments (depth, solid, entering), one source each, in the given order and
    /// reversed before sorting by depth, from a near plane at 0.5: both must agree.
    fn run(f: &[(f64, u32, bool)]) -> (Log, bool) {
        run_in(f, RayWindow::from_near(0.5, 1.0))
    }

    /// [`run`] through `window`.
    fn run_in(f: &[(f64, u32, bool)], window: RayWindow) -> (Log, bool) {
        let sources: Vec<Source> = f
            .iter()
            .enumerate()
            .map(|(k, &(_, s, e))| Source::new(s, e, k as u32))
            .collect();
        let mut results = Vec::new();
        for reversed in [false, true] {
            let mut v: Vec<Fragment> = (0..f.len())
                .map(|k| Fragment::new(f[k].0, k as u32))
                .collect();
            if reversed {
                v.reverse();
            }
            v.sort_by_key(|f| f.depth_bits());
            let mut log = Log::default();
            let status = Sweeper::new(3).sweep(&v, &sources, window, &mut log, &mut []);
            results.push((log, status.balanced));
        }
        let second = results.pop().expect("two runs");
        let first = results.pop().expect("two runs");
        assert_eq!(first.0.segments, second.0.segments);
        assert_eq!(first.0.entered, second.0.entered);
        assert_eq!(first.1, second.1);
        first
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
    fn a_window_cuts_the_stretches_and_keeps_the_entries_inside_it() {
        let crossings = [
            (1.0, 0, true),
            (3.0, 0, false),
            (2.0, 1, true),
            (6.0, 1, false),
            (4.5, 2, true),
            (5.0, 2, false),
        ];
        let (log, ok) = run_in(&crossings, RayWindow::new(1.5, 4.0, 1.0));
        assert!(ok);
        assert_eq!(
            log.segments,
            vec![
                (1.5, 2.0, vec![0]),
                (2.0, 3.0, vec![0, 1]),
                (3.0, 4.0, vec![1])
            ]
        );
        // Solid 0 is entered before the window, solid 2 after it.
        assert_eq!(log.entered, vec![(1, 2.0)]);
        // A ray that misses the clip region: nothing, and still balanced.
        let (log, ok) = run_in(&crossings, RayWindow::new(7.0, 7.0, 1.0));
        assert!(ok && log.segments.is_empty() && log.entered.is_empty());
        // Clipping does not hide an unbalanced pixel.
        assert!(!run_in(&[(5.0, 0, true)], RayWindow::new(1.0, 2.0, 1.0)).1);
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
        let sources = [Source::new(0, true, 0), Source::new(0, false, 1)];
        let mut v = vec![Fragment::new(1.0, 0), Fragment::new(f64::NAN, 1)];
        v.sort();
        let window = RayWindow::from_near(0.0, 1.0);
        let s = Sweeper::new(1).sweep(&v, &sources, window, &mut Log::default(), &mut []);
        assert!(s.nan);
    }

    #[test]
    fn short_cuts_agree_with_the_general_sweep() {
        // Every assignment of depths from {1, 2, 3, 4} (ties and a stretch in front of the
        // near plane included) to the events of up to two solids, and both facings; through
        // a window from the near plane on, and through windows that clip.
        let events = [(0, true), (0, false), (1, true), (1, false)];
        let windows = [
            RayWindow::from_near(1.0, 1.5),
            RayWindow::new(1.0, 4.0, 1.5),
            RayWindow::new(2.25, 3.75, 1.5),
            RayWindow::new(3.0, 3.0, 1.5),
        ];
        let mut cases = 0;
        for (n, window) in [2usize, 4]
            .into_iter()
            .flat_map(|n| windows.map(|w| (n, w)))
        {
            for code in 0..4usize.pow(n as u32) * (1 << n) {
                let depth = |k: usize| 0.5 + (code / 4usize.pow(k as u32) % 4) as f64;
                let flip = |k: usize| (code / 4usize.pow(n as u32)) >> k & 1 == 1;
                let sources: Vec<Source> = (0..n)
                    .map(|k| {
                        let (s, e) = events[k];
                        Source::new(s, e != flip(k), k as u32)
                    })
                    .collect();
                let mut v: Vec<Fragment> =
                    (0..n).map(|k| Fragment::new(depth(k), k as u32)).collect();
                v.sort();
                let (mut fast, mut general) = (Log::default(), Log::default());
                let a = Sweeper::new(2).sweep(&v, &sources, window, &mut fast, &mut []);
                let b = Sweeper::new(2).sweep_general(&v, &sources, window, &mut general);
                assert_eq!(a, b, "{v:?} {sources:?}");
                assert_eq!(fast.segments, general.segments, "{v:?} {sources:?}");
                assert_eq!(fast.entered, general.entered, "{v:?} {sources:?}");
                assert_eq!(fast.order, general.order, "{v:?} {sources:?}");
                cases += 1;
            }
        }
        assert_eq!(cases, (16 * 4 + 256 * 16) * windows.len());
    }
}
