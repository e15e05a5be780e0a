//! `export-mesh` clips every solid to the prism and caps the cut: a sphere halved by a face
//! comes out closed, inside the prism, with half its volume; one wholly outside is left out
//! and named on stderr; `--no-clip` writes both whole.

use std::process::Command;

use glam::DVec3;
use prismview::composition::prism::PRISM;
use prismview::io::ply::{read_ply, write_ply};
use prismview::io::MeshPart;
use prismview::solid::clip::CLIP_MARGIN;
use prismview::solid::shapes::icosphere;
use prismview::solid::SolidKind;

fn export(dir: &std::path::Path, out: &str, extra: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .current_dir(dir)
        .args(["export-mesh", "--mesh", "in.ply", "--out", out])
        .args(extra)
        .output()
        .expect("prismview runs");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    stderr
}

#[test]
fn solids_are_clipped_capped_or_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let halved = icosphere(4, DVec3::new(0.5, 0.0, 0.5), 0.2);
    let outside = icosphere(2, DVec3::new(0.5, -0.5, 0.5), 0.1);
    let mut file = Vec::new();
    write_ply(
        &mut file,
        &[
            MeshPart {
                name: "halved",
                kind: SolidKind::Mesh,
                mesh: &halved,
            },
            MeshPart {
                name: "outside",
                kind: SolidKind::Mesh,
                mesh: &outside,
            },
        ],
    )
    .unwrap();
    std::fs::write(dir.path().join("in.ply"), file).unwrap();

    let stderr = export(dir.path(), "clipped.ply", &[]);
    assert!(
        stderr.contains("`outside` lies wholly outside the prism"),
        "{stderr}"
    );
    let clipped = read_ply(&dir.path().join("clipped.ply")).unwrap();
    assert_eq!(clipped.len(), 1);
    let (name, _, mesh) = &clipped[0];
    assert_eq!(name, "halved");
    mesh.check().expect("closed and oriented");
    // The cut lies on the clip region: the prism's faces moved out by CLIP_MARGIN (up to
    // 2/√3 of it in `PRISM.contains`'s barycentric units).
    let within = 1.2 * CLIP_MARGIN;
    assert!(mesh.positions.iter().all(|&p| PRISM.contains(p, within)));
    assert!(mesh
        .positions
        .iter()
        .any(|&p| !PRISM.contains(p, 0.5 * CLIP_MARGIN)));
    let v = mesh.volume();
    assert!((v / halved.volume() - 0.5).abs() < 2e-3, "{v}");

    export(dir.path(), "raw.ply", &["--no-clip"]);
    let raw = read_ply(&dir.path().join("raw.ply")).unwrap();
    assert_eq!(raw.len(), 2);
    assert_eq!(raw[0].2.triangles.len(), halved.triangles.len());
    assert!((raw[0].2.volume() - halved.volume()).abs() < 1e-12);
}
