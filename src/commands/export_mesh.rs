//! `prismview export-mesh`: every solid of the scene, tessellated at one chordal error and
//! clipped to the prism (the cut capped, so each stays closed; `--no-clip` writes them whole),
//! as the PLY scene of DESIGN.md §11 (binary little-endian, with the `solid` face property and
//! one `comment solid K KIND NAME` line per solid) or as OBJ (one `o` group per solid). A
//! solid with nothing inside the prism is left out of the file, and stderr says so.
//!
//! The file is written whole to a temporary name beside it and then renamed, so a failed export
//! never leaves half a mesh behind; an existing file is replaced.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::{check_max_error, UsageError};
use crate::io::output::write_replacing;
use crate::io::{obj, ply, MeshPart};
use crate::scene::Scene;
use crate::solid::clip::clip_mesh;
use crate::solid::TriangleMesh;

/// The plain options of `prismview export-mesh`.
#[derive(Debug, Clone)]
pub struct ExportMeshArgs {
    /// `.ply` or `.obj`.
    pub out: PathBuf,
    /// Chordal error of every solid's tessellation, prism units.
    pub max_error: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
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

/// The format `--out` names by its extension, else bad usage (checked before anything is
/// read, and again by [`run`]).
pub fn check_out(out: &Path) -> Result<MeshFormat, UsageError> {
    format_of(out).ok_or_else(|| {
        UsageError(format!(
            "{}: the output must end in .ply or .obj",
            out.display()
        ))
    })
}

/// Writes the scene's solids; reports on stderr what was written.
pub fn run(args: &ExportMeshArgs, scene: &Scene) -> anyhow::Result<()> {
    let format = check_out(&args.out)?;
    check_max_error(args.max_error)?;
    let tessellations: Vec<_> = scene
        .solids
        .iter()
        .map(|s| s.levels.for_error(args.max_error))
        .collect();
    let clipped: Vec<Option<TriangleMesh>> = tessellations
        .iter()
        .map(|t| scene.clip.as_ref().map(|region| clip_mesh(&t.mesh, region)))
        .collect();
    let meshes: Vec<&TriangleMesh> = tessellations
        .iter()
        .zip(&clipped)
        .map(|(t, c)| c.as_ref().unwrap_or(&t.mesh))
        .collect();
    let parts: Vec<MeshPart<'_>> = scene
        .solids
        .iter()
        .zip(&meshes)
        .filter(|(_, m)| !m.triangles.is_empty())
        .map(|(s, m)| MeshPart {
            name: &s.name,
            kind: s.kind,
            mesh: m,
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
    for ((s, t), c) in scene.solids.iter().zip(&tessellations).zip(&clipped) {
        let name = super::classify::printable(&s.name);
        let kind = s.kind.as_str();
        let m = c.as_ref().unwrap_or(&t.mesh);
        if m.triangles.is_empty() {
            let why = if t.mesh.triangles.is_empty() {
                "has no triangles at this error"
            } else {
                "lies wholly outside the prism"
            };
            crate::text::eprintln(format_args!("{shown}: {kind} `{name}` {why}: left out"));
            continue;
        }
        let cut = if m == &t.mesh {
            String::new()
        } else {
            format!(" (clipped to the prism; {} whole)", t.mesh.triangles.len())
        };
        crate::text::eprintln(format_args!(
            "{shown}: {kind} `{name}`: {} triangles{cut}, chordal error {:.2e} (asked {:.2e})",
            m.triangles.len(),
            t.chordal_error,
            args.max_error
        ));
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
