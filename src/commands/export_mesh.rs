//! `prismview export-mesh`: every solid of the scene, tessellated at one chordal error, as the
//! PLY scene of DESIGN.md §11 (binary little-endian, with the `solid` face property and one
//! `comment solid K KIND NAME` line per solid) or as OBJ (one `o` group per solid).
//!
//! The file is written whole to a temporary name beside it and then renamed, so a failed export
//! never leaves half a mesh behind; an existing file is replaced.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::{check_max_error, UsageError};
use crate::io::output::write_replacing;
use crate::io::{obj, ply, MeshPart};
use crate::scene::Scene;

/// The plain options of `prismview export-mesh`.
#[derive(Debug, Clone)]
pub struct ExportMeshArgs {
    /// `.ply` or `.obj`.
    pub out: PathBuf,
    /// Chordal error of every solid's tessellation, prism units.
    pub max_error: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum MeshFormat {
    Ply,
    Obj,
}

fn format_of(path: &Path) -> Option<MeshFormat> {
    match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
        "ply" => Some(MeshFormat::Ply),
        "obj" => Some(MeshFormat::Obj),
        _ => None,
    }
}

/// Writes the scene's solids; reports on stderr what was written.
pub fn run(args: &ExportMeshArgs, scene: &Scene) -> anyhow::Result<()> {
    let format = format_of(&args.out).ok_or_else(|| {
        UsageError(format!(
            "{}: the output must end in .ply or .obj",
            args.out.display()
        ))
    })?;
    check_max_error(args.max_error)?;
    let tessellations: Vec<_> = scene
        .solids
        .iter()
        .map(|s| s.levels.for_error(args.max_error))
        .collect();
    let parts: Vec<MeshPart<'_>> = scene
        .solids
        .iter()
        .zip(&tessellations)
        .map(|(s, t)| MeshPart {
            name: &s.name,
            kind: s.kind,
            mesh: &t.mesh,
        })
        .collect();
    let shown = args.out.display();
    write_replacing(&args.out, |w| {
        match format {
            MeshFormat::Ply => ply::write_ply(w, &parts),
            MeshFormat::Obj => obj::write_obj(w, &parts),
        }
        .with_context(|| format!("{shown}: cannot write the mesh"))
    })?;
    for (s, t) in scene.solids.iter().zip(&tessellations) {
        eprintln!(
            "{shown}: {} `{}`: {} triangles, chordal error {:.2e} (asked {:.2e})",
            s.kind.as_str(),
            s.name,
            t.mesh.triangles.len(),
            t.chordal_error,
            args.max_error
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{load, SceneSource};
    use crate::solid::SolidKind;

    #[test]
    fn the_demo_scene_exports_closed_solids_that_read_back() {
        let scene = load(&SceneSource::default()).unwrap().scene;
        let dir = tempfile::tempdir().unwrap();
        for name in ["demo.ply", "demo.obj"] {
            let out = dir.path().join(name);
            run(
                &ExportMeshArgs {
                    out: out.clone(),
                    max_error: 2e-3,
                },
                &scene,
            )
            .unwrap();
            let back = load::read_mesh_file(&out).unwrap();
            assert_eq!(back.len(), 2);
            if name.ends_with("ply") {
                assert_eq!(back[0].1, SolidKind::Pattern);
                assert_eq!(back[1].1, SolidKind::Samples);
            }
            for (_, _, mesh) in &back {
                let report = mesh.check().unwrap();
                assert!(report.volume > 0.0);
            }
        }
        let bad = run(
            &ExportMeshArgs {
                out: dir.path().join("demo.stl"),
                max_error: 1e-3,
            },
            &scene,
        );
        assert!(bad.unwrap_err().downcast_ref::<UsageError>().is_some());
    }
}
