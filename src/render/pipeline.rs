//! `render`: a scene and a camera to a finished frame — tessellate at the level the view
//! needs, scan-convert, stamp the overlay, composite, encode sRGB, draw the legend.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use rayon::prelude::*;

use super::frame::{Frame, RenderOptions, RenderStats};
use super::mode::Mode;
use super::overlay::canvas::Canvas;
use super::overlay::legend::{self, nice_ceiling};
use super::overlay::marks::{self, Mark};
use super::overlay::{labels, Overlay, Painter, Sizes};
use super::pool::{Pool, Recycled};
use super::queue::map_in_order;
use super::raster::clip::ClipSpace;
use super::raster::stream::worth_streaming;
use super::raster::{MeshRef, Prepared, BAND_ROWS};
use super::resolve::color::{linear, SrgbEncoder};
use super::resolve::composite::{CompositeSink, Look};
use super::resolve::optics::{Media, MediumSource};
use super::resolve::specular::Specular;
use super::resolve::sweep::{region_cutting, sweep_image, PixelStatus, RaySink, SweepCounts};
use crate::scene::{Camera, Scene};
use crate::solid::chord::Piece;
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::{Aabb, Tessellation};
use crate::style::Rgb;

/// Frames' sRGB pictures and thickness channels, for the next frames (two: a caller may hold
/// one frame while the next is made).
static RGBA: Pool<u8> = Pool::with_limit(2);
static CHANNELS: Pool<f32> = Pool::with_limit(2);

/// The background, composited behind everything (a warm white, like paper).
pub const BACKGROUND: Rgb = Rgb([0xfb, 0xfb, 0xf8]);
/// Images less high than this get no labels (they would cover the prism).
pub const MIN_LABEL_HEIGHT: u32 = 120;
/// Images smaller than this (width, height) get no legend.
pub const MIN_LEGEND_SIZE: (u32, u32) = (240, 160);

/// Renders `scene` as seen by `camera` (DESIGN.md §5–§7).
///
/// Each visible solid is tessellated at the level `opts.lod` picks (by default the one the
/// view needs, [`super::lod::automatic`]); hidden solids keep their (zero) thickness channels.
/// The frame's thickness has one channel per scene solid plus the overlap channel; its colour
/// follows `opts.mode`. Each pixel's ray counts only inside `scene.clip` where there is one
/// (DESIGN.md §4), exactly: the fragments' distances are clamped into the ray's window. An
/// invalid camera (see [`Camera::validate`]) gives a
/// background frame whose every pixel counts as NaN.
pub fn render(scene: &Scene, camera: &Camera, opts: &RenderOptions) -> Frame {
    // On a thread of the pool: the stages' parallel loops then start without handing work
    // over from outside the pool each time (a handoff a stage costs more than a small
    // frame's stage itself on a busy machine).
    rayon::scope(|_| render_on_pool(scene, camera, opts))
}

fn render_on_pool(scene: &Scene, camera: &Camera, opts: &RenderOptions) -> Frame {
    let t0 = Instant::now();
    if camera.validate().is_err() {
        return invalid_frame(scene, camera, opts, t0);
    }

    // Solids are tessellated side by side (a pattern's few ms beside a sample solid's
    // seconds), a sample solid of several pieces split into them; the list keeps scene order.
    let meshes: Vec<Drawn> = scene
        .solids
        .par_iter()
        .enumerate()
        .filter(|(_, s)| s.visible)
        .map(|(k, s)| {
            let level = opts.lod.level(k, camera, || s.levels.view_bounds());
            Drawn {
                solid: k as u32,
                tessellation: s.levels.get(level),
                pieces: s.pieces(level),
            }
        })
        .collect();
    let tessellate_s = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    // What the sweep numbers: each solid, or each of its pieces, with the medium it takes.
    let mut refs: Vec<MeshRef<'_>> = Vec::new();
    let mut media_of: Vec<MediumSource> = Vec::new();
    for Drawn {
        solid: k,
        tessellation: t,
        pieces,
    } in &meshes
    {
        let mut add = |mesh, mean_chord| {
            refs.push(MeshRef {
                mesh,
                solid: media_of.len() as u32,
            });
            media_of.push(MediumSource {
                solid: *k,
                mean_chord,
            });
        };
        match pieces {
            Some(pieces) => pieces
                .iter()
                .for_each(|p| add(&p.mesh, p.drawn_mean_chord(scene.clip.is_some()))),
            None => add(&t.mesh, None),
        }
    }
    let sources = Sources::Listed(&media_of);
    // The overlay needs only the camera: it is painted while the meshes are set up and binned.
    let (prepared, overlay) = rayon::join(
        || Prepared::new(&refs, camera),
        || paint_overlay(scene, camera, opts, &ClipSpace::new(camera)),
    );
    let raster_s = t1.elapsed().as_secs_f64();

    let specular = opts.specular.then(|| {
        Specular::new(
            camera,
            refs.iter().map(|r| r.mesh).collect(),
            &prepared.tag_base,
        )
    });
    let bounds = meshes
        .iter()
        .fold(Aabb::EMPTY, |b, d| b.union(d.tessellation.mesh.bounds()));
    let source = ScanSource {
        prepared: &prepared,
        region: region_cutting(scene.clip.as_ref(), bounds),
        solids: media_of.len(),
        fragments: AtomicUsize::new(0),
    };
    let mut frame = compose_over(scene, camera, opts, &overlay, specular, &source, sources);
    frame.stats.triangles = prepared.triangles;
    frame.stats.fragments = source.fragments.load(Ordering::Relaxed);
    frame.stats.tessellate_s = tessellate_s;
    frame.stats.raster_s = raster_s;
    frame.stats.total_s = t0.elapsed().as_secs_f64();
    frame
}

/// Where the stretches of a frame's pixel rays come from: the scan converter's fragment lists
/// ([`render`]) or another engine (the voxel ray caster of `analysis`).
pub trait StretchSource: Sync {
    /// Sends every pixel of the image to a sink made by `make(first_row, rows)` for each band
    /// of [`BAND_ROWS`] rows (the last may be shorter), writing `per_pixel` values a pixel
    /// into `out` (row-major). Returns the sinks in band order and the counts of unbalanced
    /// and NaN pixels. The result must not depend on the thread count.
    fn drive<S, F>(&self, out: &mut [S::Value], per_pixel: usize, make: F) -> (Vec<S>, SweepCounts)
    where
        S: RaySink + Send,
        F: Fn(u32, u32) -> S + Sync;
}

/// [`StretchSource::drive`] for an engine that casts each pixel's ray on its own: bands of
/// [`BAND_ROWS`] rows of the `width`-wide image on all cores, each with a sink from `make` and
/// a scratch from `scratch()`; `cast(x, y, scratch, sink)` sends pixel (x, y)'s stretches to
/// the sink between its `begin` and `finish`.
pub fn cast_each_pixel<S, F, T>(
    width: u32,
    out: &mut [S::Value],
    per_pixel: usize,
    make: F,
    scratch: impl Fn() -> T + Sync,
    cast: impl Fn(u32, u32, &mut T, &mut S) -> PixelStatus + Sync,
) -> (Vec<S>, SweepCounts)
where
    S: RaySink + Send,
    F: Fn(u32, u32) -> S + Sync,
{
    let height = (out.len() / per_pixel) as u32 / width;
    let chunk = per_pixel * (width * BAND_ROWS) as usize;
    let results = map_in_order(out.chunks_mut(chunk), |band, out| {
        let y0 = band as u32 * BAND_ROWS;
        let mut sink = make(y0, BAND_ROWS.min(height - y0));
        let mut scratch = scratch();
        let mut counts = SweepCounts::default();
        for (p, px) in out.chunks_mut(per_pixel).enumerate() {
            let (x, y) = (p as u32 % width, y0 + p as u32 / width);
            sink.begin(x, y);
            let status = cast(x, y, &mut scratch, &mut sink);
            counts.unbalanced += usize::from(!status.balanced);
            counts.nan += usize::from(status.nan);
            sink.finish(px);
        }
        sink.end_band(out);
        (sink, counts)
    });
    let counts = results.iter().map(|r| r.1).sum();
    (results.into_iter().map(|r| r.0).collect(), counts)
}

/// The scan converter's bands, rasterized and swept one at a time.
struct ScanSource<'a> {
    prepared: &'a Prepared,
    /// The region the rays are clipped to.
    region: Option<&'a ConvexPolyhedron>,
    solids: usize,
    /// The fragments swept (set by `drive`).
    fragments: AtomicUsize,
}

impl StretchSource for ScanSource<'_> {
    fn drive<S, F>(&self, out: &mut [S::Value], per_pixel: usize, make: F) -> (Vec<S>, SweepCounts)
    where
        S: RaySink + Send,
        F: Fn(u32, u32) -> S + Sync,
    {
        let p = self.prepared;
        let swept = sweep_image(p, &p.clip, self.region, self.solids, out, per_pixel, make);
        self.fragments.store(swept.fragments, Ordering::Relaxed);
        (swept.sinks, swept.counts)
    }
}

/// The frame of `scene` seen by a valid `camera` whose rays' stretches come from `source`:
/// overlay at depth, optics of `opts.mode` (with `specular` highlights where given), sRGB and
/// the legend. Stats give width, height, unbalanced and NaN pixels and `composite_s`; the
/// caller fills in the rest.
pub fn compose(
    scene: &Scene,
    camera: &Camera,
    opts: &RenderOptions,
    clip: &ClipSpace,
    specular: Option<Specular<'_>>,
    source: &impl StretchSource,
) -> Frame {
    let t2 = Instant::now();
    let painted = paint_overlay(scene, camera, opts, clip);
    let mut frame = compose_over(
        scene,
        camera,
        opts,
        &painted,
        specular,
        source,
        Sources::Solids,
    );
    frame.stats.composite_s = t2.elapsed().as_secs_f64();
    frame
}

/// What is drawn besides the solids, made from the camera alone: the overlay in the scene (the
/// prism's edges) and the sample markers over it, as `opts` asks for them.
struct Painted {
    overlay: Overlay,
    marks: Vec<Mark>,
}

fn paint_overlay(
    scene: &Scene,
    camera: &Camera,
    opts: &RenderOptions,
    clip: &ClipSpace,
) -> Painted {
    let (w, h) = (camera.width, camera.height);
    let sizes = Sizes::for_height(h);
    let mut painter = Painter::new(clip, w, h);
    if opts.prism {
        painter.prism(sizes);
    }
    let neutral = opts.mode == Mode::Thickness;
    let marks = if opts.icons {
        marks::marks(scene, clip, w, h, sizes.icon_radius, neutral)
    } else {
        Vec::new()
    };
    Painted {
        overlay: painter.finish(),
        marks,
    }
}

/// A visible solid at the level drawn, and its pieces if it is drawn piece by piece.
struct Drawn {
    solid: u32,
    tessellation: Arc<Tessellation>,
    pieces: Option<Arc<[Piece]>>,
}

/// What the ids of a [`StretchSource`]'s stretches are.
#[derive(Clone, Copy)]
enum Sources<'a> {
    /// Id k is scene solid k.
    Solids,
    /// Id k is a solid or a piece of one, with the medium it takes.
    Listed(&'a [MediumSource]),
}

/// [`compose`] with the overlay already painted, the stretches' ids as `sources` says.
fn compose_over(
    scene: &Scene,
    camera: &Camera,
    opts: &RenderOptions,
    painted: &Painted,
    specular: Option<Specular<'_>>,
    source: &impl StretchSource,
    sources: Sources<'_>,
) -> Frame {
    let overlay = &painted.overlay;
    let probes: Vec<(u32, f32)> = painted
        .marks
        .iter()
        .map(|m| (m.pixel, m.distance))
        .collect();
    let (w, h) = (camera.width, camera.height);
    let solids = scene.solids.len();
    let pixels = w as usize * h as usize;
    let t2 = Instant::now();
    let channels = solids + 1;
    let (media, channel_of) = match sources {
        Sources::Solids => (Media::new(scene, opts.mode, opts.density_scale), Vec::new()),
        Sources::Listed(listed) => (
            Media::of_sources(scene, listed, opts.mode, opts.density_scale),
            listed.iter().map(|m| m.solid).collect(),
        ),
    };
    let look = Look {
        media,
        channel_of,
        specular,
        overlay,
        background: linear(BACKGROUND).map(|c| c as f32),
        encoder: SrgbEncoder::shared(),
        width: w,
        false_color: opts.mode == Mode::Thickness,
        solids,
        streamed: worth_streaming(size_of::<f32>() * pixels * channels),
        probes: &probes,
    };
    // Every value of both is written below (see `RaySink`).
    let mut thickness = if opts.thickness_channels {
        Recycled::stale(&CHANNELS, pixels * channels, 0.0)
    } else {
        Recycled::from(Vec::new())
    };
    // Each band's rows of the thickness channels, for its compositor to fill.
    let band_channels: Vec<Mutex<Option<&mut [f32]>>> = thickness
        .chunks_mut(channels * (w * BAND_ROWS) as usize)
        .map(|c| Mutex::new(Some(c)))
        .collect();
    let mut rgba = Recycled::stale(&RGBA, 4 * pixels, 0);
    let (sinks, counts) = source.drive(&mut rgba, 4, |y0, rows| {
        let band = band_channels.get((y0 / BAND_ROWS) as usize);
        let channels = band.and_then(|c| c.lock().ok()?.take());
        CompositeSink::new(&look, y0, rows, channels)
    });
    let color_top = look.false_color.then(|| {
        let top = sinks
            .iter()
            .flat_map(|s| s.lengths.iter().map(|p| p[0]))
            .filter(|v| v.is_finite())
            .fold(0f32, f32::max);
        nice_ceiling(f64::from(top))
    });
    if let Some(top) = color_top {
        rgba.par_chunks_mut(4 * (w * BAND_ROWS) as usize)
            .zip(sinks.par_iter())
            .for_each(|(out, sink)| sink.paint_false_color(top, out));
    }
    // The probes' depths, band after band: in the order of the probes, the marks'.
    let depths: Vec<f32> = sinks
        .iter()
        .flat_map(|s| s.probe_depths.iter().copied())
        .collect();
    let mut canvas = Canvas {
        rgba: &mut rgba,
        width: w,
        height: h,
    };
    marks::draw(&mut canvas, &painted.marks, &depths);
    let mut blocked = Vec::new();
    if opts.legend && w >= MIN_LEGEND_SIZE.0 && h >= MIN_LEGEND_SIZE.1 {
        // What a panel would hide: overlay strokes and markers (a few pixels of a label carry
        // more than as many of a solid's inside, hence the weight), and pixels that see a solid.
        const OVERLAY_WEIGHT: f64 = 4.0;
        let busy = |x0: f64, y0: f64, x1: f64, y1: f64| {
            let marked = painted
                .marks
                .iter()
                .filter(|m| (x0..x1).contains(&m.centre.x) && (y0..y1).contains(&m.centre.y))
                .map(|m| m.style.radius.powi(2) * std::f64::consts::PI)
                .sum::<f64>();
            let (x0, x1) = (x0.max(0.0) as u32, (x1.max(0.0) as u32).min(w));
            let (y0, y1) = (y0.max(0.0) as u32, (y1.max(0.0) as u32).min(h));
            let mut sum = OVERLAY_WEIGHT * marked;
            for y in y0..y1 {
                let row = overlay.range(y * w + x0, y * w + x1);
                sum += OVERLAY_WEIGHT * row.iter().map(|o| f64::from(o.1.alpha)).sum::<f64>();
                let (band, first) = (&sinks[(y / BAND_ROWS) as usize], y % BAND_ROWS * w);
                sum += f64::from(band.seeing(first + x0, first + x1));
            }
            sum
        };
        let top = color_top.unwrap_or(1.0);
        blocked.push(legend::draw(&mut canvas, scene, opts, top, busy));
    }
    if opts.prism && opts.labels && h >= MIN_LABEL_HEIGHT {
        labels::draw(&mut canvas, camera, Sizes::for_height(h), &blocked);
    }
    // The compositors hold the bands of the thickness channels.
    drop(sinks);
    drop(band_channels);
    let composite_s = t2.elapsed().as_secs_f64();

    Frame {
        width: w,
        height: h,
        rgba,
        solids,
        thickness,
        color_top,
        stats: RenderStats {
            width: w,
            height: h,
            unbalanced_pixels: counts.unbalanced,
            nan_pixels: counts.nan,
            composite_s,
            ..RenderStats::default()
        },
    }
}

/// The frame of an invalid camera: background, every pixel NaN (so are the thickness
/// channels, when `opts` asks for them).
pub fn invalid_frame(scene: &Scene, camera: &Camera, opts: &RenderOptions, t0: Instant) -> Frame {
    let (w, h) = (camera.width, camera.height);
    let solids = scene.solids.len();
    let pixels = w as usize * h as usize;
    let mut rgba = Recycled::stale(&RGBA, 4 * pixels, 255);
    for p in rgba.chunks_exact_mut(4) {
        p.copy_from_slice(&[BACKGROUND.0[0], BACKGROUND.0[1], BACKGROUND.0[2], 255]);
    }
    Frame {
        width: w,
        height: h,
        rgba,
        solids,
        thickness: Recycled::from(if opts.thickness_channels {
            vec![f32::NAN; pixels * (solids + 1)]
        } else {
            Vec::new()
        }),
        color_top: None,
        stats: RenderStats {
            width: w,
            height: h,
            nan_pixels: pixels,
            total_s: t0.elapsed().as_secs_f64(),
            ..RenderStats::default()
        },
    }
}
