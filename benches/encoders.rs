//! Terminal graphics encoders: time per frame and bytes per frame (DESIGN.md §14: a 200×60
//! half-block frame ≤ 2 ms, an 800×600 sixel frame ≤ 16 ms, render included).
//!
//! `cargo bench --bench encoders` times each encoder on a render-like image (two overlapping
//! translucent blobs shaded by thickness over the renderer's background, with thin dark
//! edges); the cell encoders' time includes turning the buffer into escape sequences, as a
//! full redraw (every cell changed, as while rotating) through the app's backend
//! (`tui::backend`). The bytes a frame costs are printed once per case. The `frames` group adds
//! the renderer: the embedded demo scene rendered and encoded as the app does it, with the
//! tessellation levels the view asks for already built and drawn at (as the app has them once
//! it has refined; `tui::refine::view_level`).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use prismview::render::pipeline::BACKGROUND;
use prismview::render::{lod::LodPolicy, render, RenderOptions};
use prismview::scene::{self, Camera, OrbitView, Scene, SceneSource};
use prismview::tui::backend::encode_cells;
use prismview::tui::encode::kitty::KittyEncoder;
use prismview::tui::encode::resample::Resampler;
use prismview::tui::encode::sixel::SixelEncoder;
use prismview::tui::encode::{halfblock, sextant, ColorDepth, RgbaImage};
use prismview::tui::refine::view_level;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

/// A picture like a render of the demo scene.
fn render_like(w: u32, h: u32) -> Vec<u8> {
    let blob = |x: f64, y: f64, cx: f64, cy: f64, r: f64| {
        let d = ((x - cx).powi(2) + (y - cy).powi(2)) / (r * r);
        if d < 1.0 {
            (1.0 - d).sqrt()
        } else {
            0.0
        }
    };
    let mut out = Vec::with_capacity((4 * w * h) as usize);
    for j in 0..h {
        for i in 0..w {
            let (x, y) = ((i as f64 + 0.5) / w as f64, (j as f64 + 0.5) / h as f64);
            let a = blob(x, y, 0.42, 0.5, 0.3);
            let b = blob(x, y, 0.6, 0.55, 0.25);
            let ta = 1.0 - (-2.0 * a).exp();
            let tb = 1.0 - (-2.5 * b).exp();
            let bg = BACKGROUND.0.map(f64::from);
            let mut c = [0.0; 3];
            for k in 0..3 {
                let pa = [59.0, 130.0, 246.0][k];
                let pb = [245.0, 158.0, 11.0][k];
                c[k] = bg[k] * (1.0 - ta) * (1.0 - tb) + pa * ta * (1.0 - tb) + pb * tb;
            }
            let edge = ((x - 0.1).abs() < 0.003) || ((y - 0.9).abs() < 0.004);
            let px = if edge {
                [0x33, 0x41, 0x55, 255]
            } else {
                [c[0] as u8, c[1] as u8, c[2] as u8, 255]
            };
            out.extend_from_slice(&px);
        }
    }
    out
}

/// Bytes the app's backend writes to draw every cell of `buf`.
fn redraw_bytes(buf: &Buffer, out: &mut Vec<u8>) -> usize {
    out.clear();
    let cells = buf.content.iter().enumerate().map(|(i, c)| {
        let (x, y) = buf.pos_of(i);
        (x, y, c)
    });
    encode_cells(out, cells);
    out.len()
}

fn cells(c: &mut Criterion) {
    let mut group = c.benchmark_group("cells");
    for (cols, rows) in [(80u16, 24u16), (200, 60)] {
        for (name, per_cell) in [("halfblock", (1, 2)), ("sextant", (2, 3))] {
            for depth in [ColorDepth::Truecolor, ColorDepth::Ansi256] {
                let (w, h) = (cols as u32 * per_cell.0, rows as u32 * per_cell.1);
                let pixels = render_like(w, h);
                let image = RgbaImage::new(w, h, &pixels).unwrap();
                let area = Rect::new(0, 0, cols, rows);
                let mut buf = Buffer::empty(area);
                let mut out = Vec::new();
                let encode = |buf: &mut Buffer| match name {
                    "halfblock" => halfblock::encode(image, depth, area, buf),
                    _ => sextant::encode(image, depth, area, buf),
                };
                encode(&mut buf);
                let bytes = redraw_bytes(&buf, &mut out);
                let d = match depth {
                    ColorDepth::Truecolor => "truecolor",
                    ColorDepth::Ansi256 => "256",
                };
                let id = format!("{name}/{d}/{cols}x{rows}");
                println!("bytes per frame {id}: {bytes}");
                group.bench_function(BenchmarkId::new("encode", &id), |b| {
                    b.iter(|| encode(black_box(&mut buf)))
                });
                group.bench_function(BenchmarkId::new("encode+write", &id), |b| {
                    b.iter(|| {
                        encode(&mut buf);
                        black_box(redraw_bytes(&buf, &mut out))
                    })
                });
            }
        }
    }
    group.finish();
}

fn images(c: &mut Criterion) {
    let mut group = c.benchmark_group("images");
    let (w, h) = (800u32, 600u32);
    let pixels = render_like(w, h);
    let image = RgbaImage::new(w, h, &pixels).unwrap();
    // As the app makes it: the renderer's background shown exactly.
    let mut sixel = SixelEncoder::with_exact_colors(&[BACKGROUND.0]);
    println!(
        "bytes per frame sixel/800x600: {}",
        sixel.encode(image).len()
    );
    group.bench_function("sixel/800x600", |b| {
        b.iter(|| black_box(sixel.encode(black_box(image)).len()))
    });
    let mut kitty = KittyEncoder::new(1);
    println!(
        "bytes per frame kitty/800x600: {}",
        kitty.encode(image, 80, 30).len()
    );
    group.bench_function("kitty/800x600", |b| {
        b.iter(|| black_box(kitty.encode(black_box(image), 80, 30).len()))
    });
    group.finish();
}

/// CPU time of the calling thread so far (ns), where Linux reports it.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Milliseconds of CPU a frame costs on one thread (a pool of one: every parallel stage runs
/// on it), over 30 frames: a figure a busy machine disturbs far less than the wall time.
fn cpu_ms_per_frame(frame: &mut (dyn FnMut() + Send)) -> Option<f64> {
    const FRAMES: u32 = 30;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .ok()?;
    pool.install(|| {
        frame();
        let start = thread_cpu_ns()?;
        for _ in 0..FRAMES {
            frame();
        }
        Some((thread_cpu_ns()? - start) as f64 / f64::from(FRAMES) / 1e6)
    })
}

fn print_cpu(id: &str, frame: &mut (dyn FnMut() + Send)) {
    if let Some(ms) = cpu_ms_per_frame(frame) {
        println!("cpu per frame on one thread {id}: {ms:.2} ms");
    }
}

/// `options` with each solid at the level the app draws it at for `camera`
/// ([`view_level`]).
fn as_the_app(scene: &Scene, camera: &Camera, options: &RenderOptions) -> RenderOptions {
    let levels = scene
        .solids
        .iter()
        .map(|s| Some(view_level(camera, s.surface().bounds())))
        .collect();
    RenderOptions {
        lod: LodPolicy::PerSolid(levels),
        ..options.clone()
    }
}

/// Render plus encode of the embedded demo scene, as the app does it (the tessellation is built
/// before timing: the app builds each level once). Besides criterion's wall times it prints
/// the bytes of each frame and its CPU time on one thread.
fn frames(c: &mut Criterion) {
    let scene = match scene::load(&SceneSource::default()) {
        Ok(loaded) => loaded.scene,
        Err(e) => {
            eprintln!("no demo scene ({e:#}): skipping the render + encode figures");
            return;
        }
    };
    let options = RenderOptions {
        // The app's cell encoders draw the legend in text, and it shows colour only.
        legend: false,
        thickness_channels: false,
        ..RenderOptions::default()
    };
    let view = OrbitView::default();
    let mut group = c.benchmark_group("frames");
    group.sample_size(20);
    let mut out = Vec::new();
    for (cols, rows) in [(80u16, 24u16), (200, 60)] {
        for name in ["halfblock", "sextant"] {
            let area = Rect::new(0, 0, cols, rows - 1);
            // Sextant cells are 2×3 pixels but the render has square pixels: 2×4, resampled.
            let (w, h, grid_h) = match name {
                "halfblock" => (cols as u32, 2 * area.height as u32, 2 * area.height as u32),
                _ => (
                    2 * cols as u32,
                    4 * area.height as u32,
                    3 * area.height as u32,
                ),
            };
            let camera = view.camera(w, h);
            let options = as_the_app(&scene, &camera, &options);
            let _ = render(&scene, &camera, &options);
            let mut buf = Buffer::empty(area);
            let mut resampler = Resampler::default();
            let mut frame_once = |buf: &mut Buffer, out: &mut Vec<u8>| {
                let frame = render(&scene, &camera, &options);
                let image = RgbaImage::new(frame.width, frame.height, &frame.rgba).unwrap();
                let image = resampler.resample(image, w, grid_h);
                match name {
                    "halfblock" => halfblock::encode(image, ColorDepth::Truecolor, area, buf),
                    _ => sextant::encode(image, ColorDepth::Truecolor, area, buf),
                }
                redraw_bytes(buf, out)
            };
            let bytes = frame_once(&mut buf, &mut out);
            let id = format!("{name}/{cols}x{rows}");
            println!("bytes per frame (demo, truecolor) {id}: {bytes}");
            print_cpu(&id, &mut || {
                black_box(frame_once(&mut buf, &mut out));
            });
            group.bench_function(BenchmarkId::new("render+encode+write", &id), |b| {
                b.iter(|| black_box(frame_once(&mut buf, &mut out)))
            });
        }
    }
    let camera = view.camera(800, 600);
    // The sixel picture has the legend in its pixels.
    let options = as_the_app(&scene, &camera, &RenderOptions::default());
    let frame = render(&scene, &camera, &options);
    println!("triangles (demo) sixel/800x600: {}", frame.stats.triangles);
    let mut sixel = SixelEncoder::with_exact_colors(&[BACKGROUND.0]);
    println!(
        "bytes per frame (demo) sixel/800x600: {}",
        sixel
            .encode(RgbaImage::new(frame.width, frame.height, &frame.rgba).unwrap())
            .len()
    );
    // Where the frame's time goes: the render alone, then the encode alone.
    print_cpu("sixel/800x600 render", &mut || {
        black_box(render(&scene, &camera, &options).rgba.len());
    });
    print_cpu("sixel/800x600 encode", &mut || {
        let image = RgbaImage::new(frame.width, frame.height, &frame.rgba).unwrap();
        black_box(sixel.encode(image).len());
    });
    let mut frame_once = || {
        let frame = render(&scene, &camera, &options);
        let image = RgbaImage::new(frame.width, frame.height, &frame.rgba).unwrap();
        sixel.encode(image).len()
    };
    print_cpu("sixel/800x600", &mut || {
        black_box(frame_once());
    });
    group.bench_function("render+encode/sixel/800x600", |b| {
        b.iter(|| black_box(frame_once()))
    });
    group.finish();
}

criterion_group!(benches, cells, images, frames);
criterion_main!(benches);
