//! The exact reference engine (DESIGN.md §8, §12): every pixel's ray against the exact surface
//! of each visible solid through [`Surface::crossings`] (patterns: Newton on S(u, v) seeded
//! from a fine mesh; sample solids: roots of W − (s − c)² along the ray; meshes: exact
//! ray–triangle tests), accurate to 1e-9 prism units, with no tessellation at all.
//!
//! The crossings become the same stretches the scan converter's sweep gives — distances along
//! the pixel's ray from the eye (or the eye's plane for orthographic views), starting at the
//! near plane, cut to the scene's clip region by the same [`RayWindow`], a solid occupying a
//! stretch where its winding is > 0, every event of one distance applied together — and go
//! to the same ray sinks, so thickness channels and optics are the
//! renderer's own ([`crate::render::pipeline::compose`]). The sweep here is separate from the
//! renderer's because the renderer's fragments carry f32 depths (2⁻²⁴ relative), which would
//! spoil the 1e-9 this engine exists to give.
//!
//! Exact surfaces carry no triangle tags, so the reference reports no surface entries and its
//! frames have no specular highlights; everything else (modes, overlay, legend) is as
//! [`crate::render::render`] draws it.

use std::time::Instant;

use crate::render::pipeline::{cast_each_pixel, compose, invalid_frame, StretchSource};
use crate::render::raster::clip::ClipSpace;
use crate::render::resolve::sweep::{PixelStatus, RaySink, RayWindow, SweepCounts};
use crate::render::resolve::thickness::ThicknessSink;
use crate::render::{Frame, RenderOptions, RenderStats};
use crate::scene::{Camera, Scene};
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::Surface;

/// One crossing of a pixel's ray with a solid's exact surface.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Crossing {
    /// Distance along the ray (prism units; the ray's direction is a unit vector).
    t: f64,
    solid: u32,
    entering: bool,
}

/// The exact crossings of every visible solid, swept into stretches per pixel.
pub struct ReferenceSource<'a> {
    camera: &'a Camera,
    clip: ClipSpace,
    /// (channel, exact surface) of each solid that is drawn.
    solids: Vec<(u32, &'a dyn Surface)>,
    /// The region the rays are clipped to.
    region: Option<&'a ConvexPolyhedron>,
    /// Channels of the output: the scene's solid count.
    channels: usize,
}

/// Per-band scratch state: crossings of one pixel and the winding per solid.
struct Scratch {
    crossings: Vec<Crossing>,
    winding: Vec<i32>,
    /// The solids the pixel's ray crosses, increasing.
    touched: Vec<u32>,
    inside: Vec<u32>,
}

impl<'a> ReferenceSource<'a> {
    /// The visible solids of `scene` (hidden solids keep zero channels) seen by a valid
    /// `camera`, clipped to `scene.clip`.
    pub fn new(scene: &'a Scene, camera: &'a Camera) -> Self {
        let surfaces = scene
            .solids
            .iter()
            .enumerate()
            .filter(|(_, s)| s.visible)
            .map(|(k, s)| (k as u32, &**s.surface()))
            .collect();
        Self::from_surfaces(surfaces, scene.solids.len(), camera, scene.clip.as_ref())
    }

    /// The given surfaces, each writing channel `k` of `channels` (k < channels), clipped to
    /// `region` where one is given.
    pub fn from_surfaces(
        surfaces: Vec<(u32, &'a dyn Surface)>,
        channels: usize,
        camera: &'a Camera,
        region: Option<&'a ConvexPolyhedron>,
    ) -> Self {
        // No culling by bounds here: each surface culls its own rays, and a sample solid's
        // bounds cost a tessellation.
        let solids = surfaces
            .into_iter()
            .filter(|(k, _)| (*k as usize) < channels)
            .collect();
        ReferenceSource {
            camera,
            clip: ClipSpace::new(camera),
            solids,
            region,
            channels,
        }
    }

    fn scratch(&self) -> Scratch {
        Scratch {
            crossings: Vec::new(),
            winding: vec![0; self.channels],
            touched: Vec::new(),
            inside: Vec::new(),
        }
    }

    /// Sends the stretches of pixel (x, y) to `sink` (between its `begin` and `finish`).
    fn cast(&self, x: u32, y: u32, scratch: &mut Scratch, sink: &mut impl RaySink) -> PixelStatus {
        let (origin, direction) = self.camera.pixel_ray(f64::from(x), f64::from(y));
        let factor = self.clip.ray_factor(x, y);
        let near = self.clip.near() * factor;
        let window = RayWindow::of_pixel(&self.clip, self.region, x, y, factor);
        let found = &mut scratch.crossings;
        found.clear();
        for &(solid, surface) in &self.solids {
            found.extend(
                surface
                    .crossings(origin, direction)
                    .into_iter()
                    // What lies in front of the near plane is clipped away, as in the raster.
                    .filter(|&(t, _)| t > near || t.is_nan())
                    .map(|(t, entering)| Crossing { t, solid, entering }),
            );
        }
        sweep(scratch, window, sink)
    }
}

/// Sweeps one pixel's crossings (`scratch.crossings`, any order, none in front of the near
/// plane) through `window`: sorted by (distance, solid, leaving before entering); each solid's
/// winding starts at minus its net count, so a ray that starts inside counts from the
/// window's start; a stretch goes to the sink for each run between distinct distances where
/// some solid's winding is > 0, its ends clamped into the window. The status is unbalanced
/// when a solid's net count is neither 0 nor −1 or its winding goes negative (a missed
/// crossing), NaN when a distance is.
fn sweep(scratch: &mut Scratch, window: RayWindow, sink: &mut impl RaySink) -> PixelStatus {
    let Scratch {
        crossings,
        winding,
        touched,
        inside,
    } = scratch;
    let mut status = PixelStatus {
        balanced: true,
        nan: false,
    };
    if crossings.iter().any(|c| c.t.is_nan()) {
        status.nan = true;
        sink.invalid();
        return status;
    }
    crossings.sort_unstable_by(|a, b| {
        a.t.total_cmp(&b.t)
            .then(a.solid.cmp(&b.solid))
            .then(a.entering.cmp(&b.entering))
    });
    touched.clear();
    touched.extend(crossings.iter().map(|c| c.solid));
    touched.sort_unstable();
    touched.dedup();
    for &s in touched.iter() {
        winding[s as usize] = 0;
    }
    for c in crossings.iter() {
        winding[c.solid as usize] -= if c.entering { 1 } else { -1 };
    }
    status.balanced = touched
        .iter()
        .all(|&s| matches!(winding[s as usize], 0 | 1));
    let refresh = |inside: &mut Vec<u32>, winding: &[i32]| {
        inside.clear();
        inside.extend(touched.iter().filter(|&&s| winding[s as usize] > 0));
    };
    refresh(inside, winding);
    let mut from = window.start;
    let mut i = 0;
    while i < crossings.len() {
        let raw = crossings[i].t;
        let at = window.clamp(raw);
        if !inside.is_empty() && at > from {
            sink.segment(from, at, inside);
        }
        while i < crossings.len() && crossings[i].t == raw {
            let c = crossings[i];
            let w = &mut winding[c.solid as usize];
            *w += if c.entering { 1 } else { -1 };
            status.balanced &= *w >= 0;
            i += 1;
        }
        refresh(inside, winding);
        from = at;
    }
    status
}

impl StretchSource for ReferenceSource<'_> {
    fn drive<S, F>(&self, out: &mut [S::Value], per_pixel: usize, make: F) -> (Vec<S>, SweepCounts)
    where
        S: RaySink + Send,
        F: Fn(u32, u32) -> S + Sync,
    {
        cast_each_pixel(
            self.camera.width,
            out,
            per_pixel,
            make,
            || self.scratch(),
            |x, y, scratch, sink| self.cast(x, y, scratch, sink),
        )
    }
}

/// Renders `scene` as `camera` sees it on the exact surfaces: the frame
/// [`crate::render::render`] would give with an exact tessellation, less the specular
/// highlights (see the module's notes). Stats: width, height, unbalanced and NaN pixels,
/// `composite_s` (crossings and compositing) and `total_s`; no triangles or fragments. An
/// invalid camera gives the renderer's background frame of NaN pixels.
pub fn render_reference(scene: &Scene, camera: &Camera, opts: &RenderOptions) -> Frame {
    let t0 = Instant::now();
    if camera.validate().is_err() {
        return invalid_frame(scene, camera, opts, t0);
    }
    let source = ReferenceSource::new(scene, camera);
    let mut frame = compose(scene, camera, opts, &source.clip, None, &source);
    frame.stats.total_s = t0.elapsed().as_secs_f64();
    frame
}

/// The exact thickness image of the visible solids of `scene` seen by a valid `camera`, in the
/// layout of [`crate::render::thickness_image`] (row, column, channel; channel k the length in
/// solid k, the last the length inside two or more), without the colour work of
/// [`render_reference`]. Stats: width, height, unbalanced and NaN pixels, `composite_s` and
/// `total_s`.
pub fn reference_thickness(scene: &Scene, camera: &Camera) -> (Vec<f32>, RenderStats) {
    let t0 = Instant::now();
    let solids = scene.solids.len();
    let source = ReferenceSource::new(scene, camera);
    let mut out = vec![0f32; camera.width as usize * camera.height as usize * (solids + 1)];
    let (_, counts) = source.drive(&mut out, solids + 1, |_, _| {
        ThicknessSink::new(solids, false)
    });
    let t = t0.elapsed().as_secs_f64();
    let stats = RenderStats {
        width: camera.width,
        height: camera.height,
        unbalanced_pixels: counts.unbalanced,
        nan_pixels: counts.nan,
        composite_s: t,
        total_s: t,
        ..RenderStats::default()
    };
    (out, stats)
}
