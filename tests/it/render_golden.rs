//! Golden images: a small fixed scene (render_frame's ellipsoid pattern, sphere sample solid
//! and twelve markers) at its default view, in each of the five modes, at a PNG size (legend,
//! labels, ticks and markers drawn into the picture) and at a terminal size (the picture the
//! half-block encoder gets: the terminal writes legend, markers and labels in text),
//! compared pixel for pixel with the PNGs in `tests/golden/render/`. Any change in the look
//! shows here and in review as a changed PNG.
//!
//! After a deliberate change, look at the new pictures and re-bless them:
//! `PRISMVIEW_BLESS=1 cargo test --test it -- render_golden::`. A failing comparison writes
//! the picture it got to `target/golden-got/` for a look.

use std::path::{Path, PathBuf};

use prismview::render::{render, Frame, Mode, RenderOptions};
use prismview::scene::{OrbitView, Scene};

use crate::render_frame::demo;

/// The switch that writes the pictures instead of comparing them.
const BLESS: &str = "PRISMVIEW_BLESS";

const MODES: [(Mode, &str); 5] = [
    (Mode::Physical, "physical"),
    (Mode::PatternFirst, "pattern-first"),
    (Mode::SamplesFirst, "samples-first"),
    (Mode::Intersection, "intersection"),
    (Mode::Thickness, "thickness"),
];

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/render")
}

fn view(scene: &Scene, (w, h): (u32, u32), options: &RenderOptions) -> Frame {
    let camera = OrbitView {
        focus: scene.focus(),
        ..OrbitView::default()
    }
    .camera(w, h);
    render(scene, &camera, options)
}

/// Small PNGs: the best compression png has (the renderer's own writer is for speed).
fn encode(f: &Frame) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, f.width, f.height);
    e.set_color(png::ColorType::Rgba);
    e.set_depth(png::BitDepth::Eight);
    e.set_compression(png::Compression::High);
    let mut w = e.write_header().expect("header");
    w.write_image_data(&f.rgba).expect("pixels");
    w.finish().expect("finished");
    out
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with {BLESS}=1)", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    let mut rgba = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut rgba).expect("pixels");
    assert_eq!(info.color_type, png::ColorType::Rgba, "{}", path.display());
    rgba.truncate(info.buffer_size());
    (info.width, info.height, rgba)
}

/// Compares `frame` with the golden `name.png`, or writes it there when blessing.
fn check(name: &str, frame: &Frame) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os(BLESS).is_some() {
        std::fs::create_dir_all(golden_dir()).expect("golden folder");
        std::fs::write(&path, encode(frame)).expect("writable");
        return;
    }
    let (w, h, want) = decode(&path);
    let differing = want
        .chunks(4)
        .zip(frame.rgba.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    if (w, h) != (frame.width, frame.height) || differing > 0 {
        let got = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-got");
        std::fs::create_dir_all(&got).expect("target folder");
        std::fs::write(got.join(format!("{name}.png")), encode(frame)).expect("writable");
        panic!(
            "{name}: {}x{} against the golden {w}x{h}, {differing} pixels differ; the picture \
             is in {} (bless with {BLESS}=1 if the change is meant)",
            frame.width,
            frame.height,
            got.display()
        );
    }
}

/// [`check`]s the five modes of the fixed scene at `size`, `options` otherwise.
fn check_modes(prefix: &str, size: (u32, u32), options: RenderOptions) {
    let scene = demo();
    for (mode, name) in MODES {
        let options = RenderOptions {
            mode,
            thickness_channels: false,
            ..options.clone()
        };
        check(&format!("{prefix}-{name}"), &view(&scene, size, &options));
    }
}

#[test]
fn the_five_modes_at_a_png_size_match_their_golden_images() {
    check_modes("png", (320, 240), RenderOptions::default());
}

/// An 80×24 terminal's picture in half-blocks: 80 cells by 23 rows (the status line takes
/// one), two pixels a cell.
#[test]
fn the_five_modes_at_a_terminal_size_match_their_golden_images() {
    let cells = RenderOptions {
        legend: false,
        icons: false,
        labels: false,
        ..RenderOptions::default()
    };
    check_modes("halfblock", (80, 46), cells);
}
