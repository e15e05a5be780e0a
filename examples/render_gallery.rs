//! Renders a synthetic pattern and sample solid in every mode, to look at the renderer.
//!
//!     cargo run --release --example render_gallery -- OUT_DIR [WIDTHxHEIGHT]
//!
//! The solids are ellipsoids placed in the prism (not real data): a "pattern" along a
//! Cr-rich, Fe²⁺-rising trend and a "samples" solid that overlaps part of it, with scattered
//! sample icons coloured by whether they fall inside the pattern.

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;
use prismview::io::png::write_rgba;
use prismview::render::Mode;
use prismview::render::{render, RenderOptions};
use prismview::scene::{OrbitView, SampleMark, Scene, SceneSolid};
use prismview::solid::shapes::ellipsoid;
use prismview::solid::MeshSolid;
use prismview::solid::SolidKind;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "gallery".into()));
    let (w, h) = args
        .next()
        .and_then(|s| {
            let (a, b) = s.split_once('x')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((800, 600));
    std::fs::create_dir_all(&dir)?;
    let axis = DVec3::new(0.15, 0.05, 0.9).normalize();
    let side = axis.cross(DVec3::X).normalize();
    let third = axis.cross(side);
    let centre = DVec3::new(0.62, 0.16, 0.42);
    let pattern = ellipsoid(5, centre, [side * 0.13, third * 0.09, axis * 0.33]);
    let s_centre = DVec3::new(0.5, 0.25, 0.62);
    let samples = ellipsoid(
        5,
        s_centre,
        [
            DVec3::new(0.14, 0.03, 0.0),
            DVec3::new(-0.02, 0.1, 0.02),
            DVec3::new(0.0, -0.02, 0.12),
        ],
    );
    let inside_pattern = |p: DVec3| {
        let d = p - centre;
        (d.dot(side) / 0.13).powi(2) + (d.dot(third) / 0.09).powi(2) + (d.dot(axis) / 0.33).powi(2)
            < 1.0
    };
    let mut scene = Scene {
        solids: vec![
            SceneSolid::new(
                "Talnakh trend (synthetic)",
                SolidKind::Pattern,
                Arc::new(MeshSolid::new(pattern)?),
            ),
            SceneSolid::new(
                "new samples (synthetic)",
                SolidKind::Samples,
                Arc::new(MeshSolid::new(samples)?),
            ),
        ],
        samples: vec![],
        ..Scene::default()
    };
    // Scattered samples around the sample solid (a fixed low-discrepancy pattern).
    for k in 0..60 {
        let t = k as f64;
        let d = DVec3::new(
            (t * 0.618_034).fract() - 0.5,
            (t * 0.754_878).fract() - 0.5,
            (t * 0.569_840).fract() - 0.5,
        );
        let p = s_centre + DVec3::new(d.x * 0.26, d.y * 0.2, d.z * 0.24);
        scene.samples.push(SampleMark {
            position: p,
            label: format!("S{k}"),
            solid: Some(1),
            inside_pattern: Some(inside_pattern(p)),
        });
    }
    let cam = OrbitView::default().camera(w, h);
    for mode in Mode::ALL {
        for specular in [false, true] {
            let opts = RenderOptions {
                mode,
                specular,
                ..Default::default()
            };
            let f = render(&scene, &cam, &opts);
            let name = format!(
                "{}{}.png",
                mode.name(),
                if specular { "-specular" } else { "" }
            );
            write_rgba(&dir.join(&name), w, h, &f.rgba)?;
            println!("{name}: {:?}", f.stats);
        }
    }
    let empty = Scene::default();
    let f = render(&empty, &cam, &RenderOptions::default());
    write_rgba(&dir.join("prism.png"), w, h, &f.rgba)?;
    Ok(())
}
