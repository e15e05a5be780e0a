//! `describe`: the JSON keys on the demo scene and their values against figures found another
//! way (the sample solid's quadrature against its clipped mesh, a sphere cut in half by a
//! face of the prism against the half sphere's volume and area, a sphere outside the prism).

use std::process::Command;
use std::sync::Arc;

use glam::DVec3;
use prismview::analysis::describe::{describe, SolidDescription};
use prismview::scene::{load, Scene, SceneSolid, SceneSource};
use prismview::solid::clip::clip_to_prism;
use prismview::solid::shapes::icosphere;
use prismview::solid::{MeshSolid, SolidKind};

use crate::common::json::sorted_keys;

/// Every key of a solid, sorted.
const KEYS: [&str; 18] = [
    "area",
    "area_error",
    "chordal_error",
    "clipped_share",
    "clipped_share_error",
    "components",
    "dropped_pieces",
    "far_share",
    "far_share_error",
    "inside",
    "kind",
    "mean_chord",
    "mean_chord_error",
    "name",
    "reach",
    "samples_per_component",
    "volume",
    "volume_error",
];

fn describe_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .arg("describe")
        .args(args)
        .output()
        .expect("prismview runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn the_demo_scene_has_every_key_and_consistent_figures() {
    let json = describe_json(&["--json"]);
    let solids = json["solids"].as_array().expect("solids");
    assert_eq!(solids.len(), 2);
    let prism_volume = 0.75f64.sqrt() / 2.0;
    for s in solids {
        assert_eq!(sorted_keys(s), KEYS);
        let f = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k}: {s}"));
        assert!(f("volume") > 0.0 && f("volume") < prism_volume, "{s}");
        assert!(f("volume_error") < 0.01 * f("volume"), "{s}");
        assert!(f("area_error") < 0.01 * f("area"), "{s}");
        let chord = 4.0 * f("volume") / f("area");
        assert!((f("mean_chord") - chord).abs() < 1e-12, "{s}");
        assert!((0.0..=1.0).contains(&f("clipped_share")), "{s}");
        assert!(f("components") >= 1.0);
    }
    let pattern = &solids[0];
    assert_eq!(pattern["kind"], "pattern");
    for k in [
        "samples_per_component",
        "dropped_pieces",
        "reach",
        "far_share",
        "inside",
    ] {
        assert!(pattern[k].is_null(), "{k}: {pattern}");
    }
    let samples = &solids[1];
    assert_eq!(samples["kind"], "samples");
    let per: Vec<u64> = samples["samples_per_component"]
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_u64().expect("count"))
        .collect();
    assert_eq!(per.len() as u64, samples["components"].as_u64().unwrap());
    assert!(per.iter().all(|&n| n > 0), "{per:?}");
    // Every one of the demo's samples is inside its solid, and in one piece of it.
    let demo = load(&SceneSource::default()).expect("demo");
    let n = demo.scene.samples.len() as u64;
    assert_eq!(samples["inside"].as_f64(), Some(1.0));
    assert_eq!(per.iter().sum::<u64>(), n);
    let far = samples["far_share"].as_f64().unwrap();
    assert!((0.0..=0.05).contains(&far), "{samples}");
    assert!(samples["far_share_error"].as_f64().unwrap() < 0.01);
    // The quadrature's volume against the clipped mesh's (another method, the same solid).
    let mesh = clip_to_prism(&demo.scene.solids[1].levels.for_error(1e-3).mesh).volume();
    let v = samples["volume"].as_f64().unwrap();
    assert!((v - mesh).abs() < 0.02 * v, "{v} against the mesh's {mesh}");
}

fn mesh_scene(meshes: Vec<prismview::solid::TriangleMesh>, clipped: bool) -> Scene {
    let mut scene = Scene {
        solids: meshes
            .into_iter()
            .enumerate()
            .map(|(k, m)| {
                let solid = MeshSolid::new(m).expect("closed");
                SceneSolid::new(format!("mesh {k}"), SolidKind::Mesh, Arc::new(solid))
            })
            .collect(),
        ..Scene::default()
    };
    if !clipped {
        scene.clip = None;
    }
    scene
}

#[test]
fn a_sphere_cut_by_a_face_is_described_by_its_half() {
    // Centred on the Fe³⁺ = 0 face (y = 0): the prism keeps half of it.
    let r = 0.2;
    let cut = icosphere(5, DVec3::new(0.5, 0.0, 0.5), r);
    let outside = icosphere(3, DVec3::new(0.5, -0.5, 0.5), 0.1);
    let whole = cut.volume();
    let [d, gone]: [SolidDescription; 2] = describe(&mesh_scene(vec![cut, outside], true), &[])
        .try_into()
        .expect("two solids");
    let pi = std::f64::consts::PI;
    let (volume, area) = (2.0 / 3.0 * pi * r.powi(3), 3.0 * pi * r * r);
    assert!((d.volume - volume).abs() < 2e-3 * volume, "{d:?}");
    assert!((d.area - area).abs() < 2e-3 * area, "{d:?}");
    assert!((d.mean_chord - 4.0 * volume / area).abs() < 4e-3 * d.mean_chord);
    assert!((d.clipped_share - 0.5).abs() < 1e-3, "{d:?}");
    assert_eq!(d.components, 1);
    // A mesh is its own tessellation: the two levels agree.
    assert_eq!((d.volume_error, d.area_error), (0.0, 0.0));
    assert_eq!(d.kind, "mesh");
    assert!(d.samples_per_component.is_none() && d.far_share.is_none() && d.inside.is_none());
    assert_eq!((gone.volume, gone.area, gone.components), (0.0, 0.0, 0));
    assert_eq!(gone.clipped_share, 1.0);
    // --no-clip: the whole sphere, still saying what the prism would cut.
    let cut = icosphere(5, DVec3::new(0.5, 0.0, 0.5), r);
    let [raw]: [SolidDescription; 1] = describe(&mesh_scene(vec![cut], false), &[])
        .try_into()
        .expect("one solid");
    assert!((raw.volume - whole).abs() < 1e-12 * whole);
    assert!((raw.clipped_share - 0.5).abs() < 1e-3);
}
