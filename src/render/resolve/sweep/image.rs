//! The sweep of a whole image: every band of rows on all cores, a sink per band, each pixel's
//! ray factor and sorted list handed to the per-pixel [`Sweeper`].

use super::{RaySink, RayWindow, SweepCounts, Sweeper};
use crate::render::pool::Pool;
use crate::render::queue::map_in_order;
use crate::render::raster::clip::ClipSpace;
use crate::render::raster::fragment::{Band, BandSource, Fragment};
use crate::solid::clip::ConvexPolyhedron;

/// Ray factor buffers of finished bands, for the next band.
static FACTORS: Pool<f64> = Pool::new();

/// What [`sweep_image`] returns: the sinks in band order, the counts of unbalanced and NaN
/// pixels, and the number of fragments swept.
pub struct Swept<S> {
    pub sinks: Vec<S>,
    pub counts: SweepCounts,
    pub fragments: usize,
}

/// Sweeps every pixel of the bands of `lists` on all cores, each band as soon as it is had: a
/// sink per band from `make(first row, rows)`, writing `per_pixel` values a pixel into `out`
/// (row-major, `out.len() == per_pixel · width · height`; what it holds on entry does not
/// matter, see [`RaySink`]). Each pixel's ray counts from the near plane of `clip`, and only
/// inside `region` where one is given ([`RayWindow::of_pixel`]). The result does not depend
/// on the thread count.
pub fn sweep_image<L, S, F>(
    lists: &L,
    clip: &ClipSpace,
    region: Option<&ConvexPolyhedron>,
    solids: usize,
    out: &mut [S::Value],
    per_pixel: usize,
    make: F,
) -> Swept<S>
where
    L: BandSource,
    S: RaySink + Send,
    F: Fn(u32, u32) -> S + Sync,
{
    let (width, height, band_rows) = (lists.width(), lists.height(), lists.band_rows());
    assert!(per_pixel > 0 && out.len() == per_pixel * (width * height) as usize);
    let chunk = per_pixel * (width * band_rows) as usize;
    let results = map_in_order(out.chunks_mut(chunk), |b, out| {
        lists.with_band(b, |band| {
            let mut sink = make(band.y0, band.rows);
            let rays = Rays { clip, region };
            let counts = sweep_band(band, width, rays, solids, out, per_pixel, &mut sink);
            (sink, counts, band.len())
        })
    });
    let counts = results.iter().map(|r| r.1).sum();
    let fragments = results.iter().map(|r| r.2).sum();
    Swept {
        sinks: results.into_iter().map(|r| r.0).collect(),
        counts,
        fragments,
    }
}

/// How the pixels' rays are seen: the camera's clip space, and the region that clips them.
#[derive(Clone, Copy)]
struct Rays<'a> {
    clip: &'a ClipSpace,
    region: Option<&'a ConvexPolyhedron>,
}

/// Sweeps the pixels of one band into its rows of the output.
// Out of line: one call a band, and profiles then name the stage.
#[inline(never)]
fn sweep_band<S: RaySink>(
    band: &Band,
    width: u32,
    rays: Rays<'_>,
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
    // The ray factors first, in a pass of their own: the square roots then overlap instead of
    // each stalling its pixel's sweep.
    let mut factors = FACTORS.take();
    rays.clip.ray_factors(
        rows_of(band, width).map(|(_, x, y, _)| (x, y)),
        &mut factors,
    );
    let sources = band.sources();
    let mut next = 0u32;
    for ((p, x, y, list), &factor) in rows_of(band, width).zip(&factors) {
        if p > next {
            gap(sink, out, next, p);
        }
        sink.begin(x, y);
        let window = RayWindow::of_pixel(rays.clip, rays.region, x, y, factor);
        let pixel_out = &mut out[p as usize * per_pixel..(p as usize + 1) * per_pixel];
        let status = sweeper.sweep(list, sources, window, sink, pixel_out);
        counts.unbalanced += usize::from(!status.balanced);
        counts.nan += usize::from(status.nan);
        next = p + 1;
    }
    gap(sink, out, next, pixels);
    sink.end_band(out);
    FACTORS.give(factors);
    counts
}

/// The band's pixels with fragments as (band pixel, column, image row, sorted list).
fn rows_of(band: &Band, width: u32) -> impl Iterator<Item = (u32, u32, u32, &[Fragment])> + '_ {
    // Rows by counting (pixels increase), not by dividing.
    let (mut row, mut row_start) = (0u32, 0u32);
    band.pixels().map(move |(p, list)| {
        while p >= row_start + width {
            row += 1;
            row_start += width;
        }
        (p, p - row_start, band.y0 + row, list)
    })
}
