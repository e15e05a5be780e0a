//! Per-pixel inside intervals: for each pixel's ray, where it is inside each solid. The
//! voxelizer calls this with an orthographic camera looking down the prism's z axis.

use std::time::Instant;

use super::sweep::{region_cutting, sweep_image, RaySink};
use super::thickness::sweep_stats;
use crate::render::frame::RenderStats;
use crate::render::raster::{MeshRef, Prepared};
use crate::scene::Camera;
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::{Aabb, TriangleMesh};

/// A stretch of a pixel's ray inside one solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Index of the solid (its mesh in the input).
    pub solid: u32,
    /// Distances along the ray (prism units; from the eye, or from the eye's plane for an
    /// orthographic camera), `enter < exit`.
    pub enter: f64,
    pub exit: f64,
}

/// Every pixel's intervals.
///
/// # Guarantees
/// For each pixel, the maximal intervals where each solid's winding is > 0 (inside the clip
/// region, where there is one), sorted by (enter, solid); a solid's intervals do not touch or
/// overlap. An interval that starts at the near plane (the ray starts inside the solid) has
/// `enter` = the near plane's distance along the ray (0 for orthographic cameras).
#[derive(Debug, Clone, PartialEq)]
pub struct PixelIntervals {
    pub width: u32,
    pub height: u32,
    offsets: Vec<usize>,
    intervals: Vec<Interval>,
}

impl PixelIntervals {
    /// The intervals of pixel (x, y), row 0 at the top.
    pub fn at(&self, x: u32, y: u32) -> &[Interval] {
        let p = (y * self.width + x) as usize;
        &self.intervals[self.offsets[p]..self.offsets[p + 1]]
    }

    /// All intervals, pixel after pixel (row-major).
    pub fn all(&self) -> &[Interval] {
        &self.intervals
    }
}

struct IntervalSink {
    intervals: Vec<Interval>,
    /// Per solid: the index of its open interval, if it belongs to the current pixel.
    open: Vec<usize>,
    pixel_start: usize,
}

impl RaySink for IntervalSink {
    type Value = u32;

    fn begin(&mut self, _: u32, _: u32) {
        self.pixel_start = self.intervals.len();
    }

    fn segment(&mut self, start: f64, end: f64, inside: &[u32]) {
        for &s in inside {
            let i = self.open[s as usize];
            // Stretches come in order and share their end points exactly, so a solid's
            // interval continues when its last stretch ended where this one starts.
            if i >= self.pixel_start && i < self.intervals.len() && self.intervals[i].exit == start
            {
                self.intervals[i].exit = end;
            } else {
                self.open[s as usize] = self.intervals.len();
                self.intervals.push(Interval {
                    solid: s,
                    enter: start,
                    exit: end,
                });
            }
        }
    }

    fn finish(&mut self, out: &mut [u32]) {
        let mine = &mut self.intervals[self.pixel_start..];
        mine.sort_by(|a, b| a.enter.total_cmp(&b.enter).then(a.solid.cmp(&b.solid)));
        out[0] = mine.len() as u32;
    }
}

/// The inside intervals of `meshes` (solid k is `meshes[k]`) along every pixel's ray of a valid
/// `camera`, cut to `region` where one is given (an interval across its boundary ends there,
/// one outside it is gone), with the stats of [`super::thickness::thickness_image`].
pub fn segments(
    meshes: &[&TriangleMesh],
    camera: &Camera,
    region: Option<&ConvexPolyhedron>,
) -> (PixelIntervals, RenderStats) {
    let t0 = Instant::now();
    let refs = MeshRef::numbered(meshes);
    let prepared = Prepared::new(&refs, camera);
    let raster_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (w, h) = (camera.width, camera.height);
    let mut counts = vec![0u32; (w * h) as usize];
    let swept = sweep_image(
        &prepared,
        &prepared.clip,
        region_cutting(
            region,
            meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(m.bounds())),
        ),
        meshes.len(),
        &mut counts,
        1,
        |_, _| IntervalSink {
            intervals: Vec::new(),
            open: vec![usize::MAX; meshes.len()],
            pixel_start: 0,
        },
    );
    let mut offsets = Vec::with_capacity(counts.len() + 1);
    offsets.push(0);
    for c in &counts {
        offsets.push(offsets.last().copied().unwrap_or(0) + *c as usize);
    }
    let intervals: Vec<Interval> = swept.sinks.into_iter().flat_map(|s| s.intervals).collect();
    let stats = sweep_stats(
        camera,
        prepared.triangles,
        swept.fragments,
        swept.counts,
        raster_s,
        t0,
        t1,
    );
    (
        PixelIntervals {
            width: w,
            height: h,
            offsets,
            intervals,
        },
        stats,
    )
}
