//! Thickness images: for each pixel, the length of its ray inside each solid and inside two or
//! more (the NPY layout of DESIGN.md §11), straight from meshes.

use std::time::Instant;

use super::sweep::{sweep_image, OneStretch, RaySink, RayWindow, SweepCounts, TwoSolids};
use crate::render::frame::RenderStats;
use crate::render::pool::{Pool, Recycled};
use crate::render::raster::stream::{fence, stream_fill, worth_streaming};
use crate::render::raster::{MeshRef, Prepared};
use crate::scene::Camera;
use crate::solid::TriangleMesh;

/// Thickness images already dropped, for the next ones: every value is overwritten. Two, so
/// that a caller holding one image while it makes the next still finds one.
static IMAGES: Pool<f32> = Pool::with_limit(2);

/// Accumulates per-solid and overlap lengths of one pixel.
///
/// # Guarantees
/// `lengths` is all zeros between pixels: `finish` writes and clears it. Every call that ends
/// a pixel writes all its channels, so an output buffer need not be cleared first.
pub struct ThicknessSink {
    lengths: Vec<f64>,
    streamed: bool,
    /// The channel of each source the sweep numbers (a solid, or a piece of one); empty: source
    /// k is channel k.
    channel_of: Vec<u32>,
}

impl ThicknessSink {
    /// A sink for `solids` solids; `streamed` where the image is large enough to write its
    /// runs of empty pixels with streaming stores, past the cache (see `render::raster::stream`).
    pub fn new(solids: usize, streamed: bool) -> Self {
        ThicknessSink {
            lengths: vec![0.0; solids + 1],
            streamed,
            channel_of: Vec::new(),
        }
    }

    /// A sink for `solids` solids whose sources are pieces of them: source k lies in solid
    /// `channel_of[k]` (< `solids`). Two pieces of one solid that a stretch lies in both
    /// count once, and not as an overlap.
    pub fn of_pieces(solids: usize, streamed: bool, channel_of: Vec<u32>) -> Self {
        ThicknessSink {
            channel_of,
            ..ThicknessSink::new(solids, streamed)
        }
    }

    #[inline]
    fn channel(&self, source: u32) -> usize {
        self.channel_of.get(source as usize).map_or(source, |&c| c) as usize
    }

    /// A sink for an image of `values` values, streamed if it is large.
    pub fn for_image(solids: usize, values: usize) -> Self {
        ThicknessSink::new(solids, worth_streaming(size_of::<f32>() * values))
    }
}

impl RaySink for ThicknessSink {
    type Value = f32;

    fn begin(&mut self, _: u32, _: u32) {}

    fn segment(&mut self, start: f64, end: f64, inside: &[u32]) {
        let len = end - start;
        if self.channel_of.is_empty() {
            for &s in inside {
                self.lengths[s as usize] += len;
            }
            if inside.len() >= 2 {
                *self.lengths.last_mut().expect("solids + 1 channels") += len;
            }
            return;
        }
        // `inside` holds a few sources: each channel once, by looking back.
        let mut channels = 0;
        for (k, &s) in inside.iter().enumerate() {
            let c = self.channel(s);
            if inside[..k].iter().all(|&t| self.channel(t) != c) {
                self.lengths[c] += len;
                channels += 1;
            }
        }
        if channels >= 2 {
            *self.lengths.last_mut().expect("solids + 1 channels") += len;
        }
    }

    fn invalid(&mut self) {
        self.lengths.iter_mut().for_each(|l| *l = f64::NAN);
    }

    fn finish(&mut self, out: &mut [f32]) {
        for (o, l) in out.iter_mut().zip(&mut self.lengths) {
            *o = *l as f32;
            *l = 0.0;
        }
    }

    fn one_stretch(&mut self, one: OneStretch, out: &mut [f32]) {
        out.fill(0.0);
        out[self.channel(one.solid)] = (one.exit - one.enter) as f32;
    }

    fn two_solids(&mut self, two: &TwoSolids<'_>, window: RayWindow, out: &mut [f32]) {
        // The sums `segment` would make, in the same order.
        let t = two.distances(window);
        let (s1, s2, s3) = (t[1] - t[0], t[2] - t[1], t[3] - t[2]);
        let exit = two.first_exit;
        let both = if exit >= 2 { s2 } else { 0.0 };
        out.fill(0.0);
        let (first, second) = (self.channel(two.first), self.channel(two.second));
        let first_length = s1 + both + if exit == 3 { s3 } else { 0.0 };
        let second_length = both + if exit <= 2 { s3 } else { 0.0 };
        if first == second {
            // Two pieces of one solid: their union, no overlap (summed as `segment` sums it).
            out[first] = (s1 + both + s3) as f32;
            return;
        }
        out[first] = first_length as f32;
        out[second] = second_length as f32;
        *out.last_mut().expect("solids + 1 channels") = both as f32;
    }

    fn empty(&mut self, _: u32, _: u32, _: u32, out: &mut [f32]) {
        // Most of an image is empty, in long runs, and nothing reads the image before it is
        // handed back: in a large image, runs of 48 values (192 bytes, 16 pixels of two
        // solids) or more are cleared with streaming stores, which do not read the lines first
        // (docs/performance.md has what it gave).
        if self.streamed && out.len() >= 48 {
            stream_fill(out, 0.0);
        } else {
            out.fill(0.0);
        }
    }

    fn end_band(&mut self, _: &mut [f32]) {
        // The streamed zeros reach memory before the band is reported done.
        fence();
    }
}

/// The thickness image of `meshes` (solid k is `meshes[k]`) as seen by a valid `camera`.
///
/// Returns the image as f32 (its buffer serves a later call once dropped), laid out (row,
/// column, channel) with `meshes.len() + 1` channels (row 0 at the top): channel k is the
/// length in prism units of the pixel's ray (through its centre, from the eye — or from the
/// near plane where the ray starts inside a solid — with no far limit) inside mesh k; the last
/// channel is the length inside two or more meshes. Nothing clips the rays: the meshes need
/// not be in the prism (a scene's frame, [`crate::render::render`], clips them to it). The
/// stats give width, height, triangles, fragments, unbalanced and NaN pixels, `raster_s`
/// (clip, setup and binning), `composite_s` (coverage, sorting and the sweep, band by band)
/// and `total_s`; `tessellate_s` is 0.
///
/// Meshes are used as they are: one that is not closed and consistently oriented gives
/// unbalanced pixels, which the stats count.
pub fn thickness_image(meshes: &[&TriangleMesh], camera: &Camera) -> (Recycled<f32>, RenderStats) {
    let t0 = Instant::now();
    let refs = MeshRef::numbered(meshes);
    let prepared = Prepared::new(&refs, camera);
    let raster_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let solids = meshes.len();
    let pixels = camera.width as usize * camera.height as usize;
    let mut image = Recycled::stale(&IMAGES, pixels * (solids + 1), 0.0);
    let values = image.len();
    let swept = sweep_image(
        &prepared,
        &prepared.clip,
        None,
        solids,
        &mut image,
        solids + 1,
        |_, _| ThicknessSink::for_image(solids, values),
    );
    let stats = sweep_stats(
        camera,
        prepared.triangles,
        swept.fragments,
        swept.counts,
        raster_s,
        t0,
        t1,
    );
    (image, stats)
}

/// The stats of a sweep of given meshes (no tessellation) seen by `camera`: raster time
/// `raster_s`, the sweep from `t1` and the whole from `t0` until now.
pub(crate) fn sweep_stats(
    camera: &Camera,
    triangles: usize,
    fragments: usize,
    counts: SweepCounts,
    raster_s: f64,
    t0: Instant,
    t1: Instant,
) -> RenderStats {
    RenderStats {
        width: camera.width,
        height: camera.height,
        triangles,
        fragments,
        unbalanced_pixels: counts.unbalanced,
        nan_pixels: counts.nan,
        tessellate_s: 0.0,
        raster_s,
        composite_s: t1.elapsed().as_secs_f64(),
        total_s: t0.elapsed().as_secs_f64(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::resolve::sweep::two_solid_cases;

    #[test]
    fn streamed_empty_runs_are_zeros() {
        for streamed in [false, true] {
            let mut sink = ThicknessSink::new(2, streamed);
            for n in [1usize, 15, 16, 100] {
                let mut out = vec![7f32; 3 * n + 6];
                sink.empty(0, 0, n as u32, &mut out[3..3 + 3 * n]);
                sink.end_band(&mut out);
                assert!(out[3..3 + 3 * n].iter().all(|&t| t.to_bits() == 0), "{n}");
                assert!(out[..3].iter().chain(&out[3 + 3 * n..]).all(|&t| t == 7.0));
            }
        }
    }

    #[test]
    fn one_stretch_writes_what_the_sweep_would() {
        let mut sink = ThicknessSink::new(3, false);
        for (solid, enter, exit) in [(0, 1.0, 2.5), (2, 0.1, 0.1), (1, 3.0, 1e9), (2, 1e-9, 2e-9)] {
            let one = OneStretch {
                solid,
                enter,
                exit,
                tag: 7,
                entered: true,
            };
            let (mut fast, mut slow) = ([0f32; 4], [0f32; 4]);
            sink.begin(0, 0);
            sink.one_stretch(one, &mut fast);
            sink.begin(0, 0);
            one.replay(&mut sink);
            sink.finish(&mut slow);
            assert_eq!(fast.map(f32::to_bits), slow.map(f32::to_bits), "{one:?}");
        }
    }

    #[test]
    fn pieces_of_one_solid_fill_its_channel_once_and_never_overlap() {
        // Sources 0 and 2 are pieces of solid 0, source 1 is solid 1.
        let mut sink = ThicknessSink::of_pieces(2, false, vec![0, 1, 0]);
        let mut out = [0f32; 3];
        sink.begin(0, 0);
        sink.segment(0.0, 1.0, &[0]);
        sink.segment(1.0, 1.5, &[0, 2]);
        sink.segment(1.5, 2.0, &[1, 2]);
        sink.finish(&mut out);
        assert_eq!(out, [2.0, 0.5, 0.5]);
        // Orders of sources 0 and 2 only: pieces of solid 0.
        let pieces = two_solid_cases::ORDERS
            .iter()
            .filter(|o| o.iter().all(|c| c.0 != 1));
        for order in pieces {
            let (fragments, sources) = two_solid_cases::pixel(order, [1.0, 1.25, 2.5, 3.0]);
            let two = TwoSolids::of(&fragments, &sources, 3).expect("two pieces");
            let window = RayWindow::from_near(0.0, 1.0);
            let (mut fast, mut slow) = ([0f32; 3], [0f32; 3]);
            sink.begin(0, 0);
            sink.two_solids(&two, window, &mut fast);
            sink.begin(0, 0);
            two.replay(window, &mut sink);
            sink.finish(&mut slow);
            assert_eq!(fast.map(f32::to_bits), slow.map(f32::to_bits), "{order:?}");
            assert_eq!(fast[2], 0.0);
        }
    }

    #[test]
    fn two_solids_write_what_the_sweep_would() {
        let mut sink = ThicknessSink::new(3, false);
        for order in two_solid_cases::ORDERS {
            for depths in [
                [1.0, 1.25, 2.5, 3.0],
                [0.1, 0.2, 0.7, 1e6],
                [0.01, 0.02, 0.03, 0.5],
            ] {
                let (fragments, sources) = two_solid_cases::pixel(&order, depths);
                let two = TwoSolids::of(&fragments, &sources, 3).expect("two solids");
                // A near plane past the first crossings clamps them to it, and so does a
                // window's end the last ones.
                for window in [
                    RayWindow::from_near(0.0, 1.0),
                    RayWindow::from_near(0.5, 1.3),
                    RayWindow::new(0.5, 2.0, 1.3),
                ] {
                    let (mut fast, mut slow) = ([0f32; 4], [0f32; 4]);
                    sink.begin(0, 0);
                    sink.two_solids(&two, window, &mut fast);
                    sink.begin(0, 0);
                    two.replay(window, &mut sink);
                    sink.finish(&mut slow);
                    assert_eq!(
                        fast.map(f32::to_bits),
                        slow.map(f32::to_bits),
                        "{order:?} {depths:?} {window:?}"
                    );
                }
            }
        }
    }
}
