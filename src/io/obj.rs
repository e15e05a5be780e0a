//! Wavefront OBJ meshes: written with one `o` group per solid (and a `# solid K KIND NAME`
//! comment that keeps its kind); read with `v`, `vn` and `f` in the `v`, `v/vt`, `v//vn` and
//! `v/vt/vn` forms, negative (relative) indices, polygons fan-triangulated, and a new solid at
//! each `o` or `g`. Other statements are skipped. Errors name the file and line.

use std::io::Write;
use std::path::Path;

use glam::DVec3;

use super::{one_line, parse_kind, split_solids, Location, MeshFileError, MeshPart, NamedMesh};
use crate::solid::SolidKind;

/// Writes the parts as one OBJ file (normals as `vn` when a part has them).
pub fn write_obj(w: &mut impl Write, parts: &[MeshPart<'_>]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(w);
    writeln!(out, "# written by prismview")?;
    let mut base = 1usize;
    for (k, p) in parts.iter().enumerate() {
        let name = one_line(p.name);
        writeln!(out, "# solid {k} {} {name}\no {name}", p.kind.as_str())?;
        for v in &p.mesh.positions {
            writeln!(out, "v {} {} {}", v.x, v.y, v.z)?;
        }
        let normals = p.mesh.normals.len() == p.mesh.positions.len();
        if normals {
            for n in &p.mesh.normals {
                writeln!(out, "vn {} {} {}", n.x, n.y, n.z)?;
            }
        }
        for t in &p.mesh.triangles {
            let [a, b, c] = t.map(|i| i as usize + base);
            if normals {
                writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
            } else {
                writeln!(out, "f {a} {b} {c}")?;
            }
        }
        base += p.mesh.positions.len();
    }
    out.flush()
}

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<Vec<NamedMesh>, MeshFileError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| MeshFileError::new(&file, Location::Nowhere, format!("cannot read: {e}")))?;
    let text = String::from_utf8_lossy(&bytes);
    read_obj_str(&file, &text)
}

/// Resolves a 1-based or negative (relative) OBJ index against `count` items so far.
fn resolve(tok: &str, count: usize) -> Result<usize, String> {
    let i: i64 = tok
        .parse()
        .map_err(|_| format!("{tok:?} is not an index"))?;
    let r = if i > 0 { i - 1 } else { count as i64 + i };
    if i == 0 || r < 0 || r >= count as i64 {
        return Err(format!("index {i} is outside the {count} defined so far"));
    }
    Ok(r as usize)
}

/// Reads OBJ text; `file` names it in messages.
pub fn read_obj_str(file: &str, text: &str) -> Result<Vec<NamedMesh>, MeshFileError> {
    let mut positions: Vec<DVec3> = Vec::new();
    let mut normals: Vec<DVec3> = Vec::new();
    // Per position, the normal index its face corners name (None: none yet; MAX: conflicting).
    let mut corner_normal: Vec<Option<usize>> = Vec::new();
    let mut triangles: Vec<([u32; 3], usize)> = Vec::new();
    let mut names: Vec<(usize, SolidKind, String)> = Vec::new();
    let mut kinds: Vec<(usize, SolidKind)> = Vec::new();
    let mut solid = 0usize;
    let mut solid_has_faces = false;
    let mut every_corner_has_normal = true;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let err = |m: String| MeshFileError::new(file, Location::Line(line_no), m);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["#", "solid", k, kind, ..] => {
                if let (Ok(k), Some(kind)) = (k.parse::<usize>(), parse_kind(kind)) {
                    kinds.push((k, kind));
                }
            }
            ["v", x, y, z, ..] | ["vn", x, y, z] => {
                let p: Result<Vec<f64>, _> = [x, y, z].iter().map(|s| s.parse::<f64>()).collect();
                let p = p.map_err(|_| err(format!("{line:?} does not have three numbers")))?;
                let p = DVec3::new(p[0], p[1], p[2]);
                if !p.is_finite() {
                    return Err(err("a coordinate is not finite".into()));
                }
                if words[0] == "v" {
                    positions.push(p);
                    corner_normal.push(None);
                } else {
                    normals.push(p);
                }
            }
            ["v", ..] | ["vn", ..] => {
                return Err(err(format!("{line:?} does not have three numbers")))
            }
            ["o" | "g", rest @ ..] => {
                if solid_has_faces {
                    solid += 1;
                    solid_has_faces = false;
                }
                let name = one_line(&rest.join(" "));
                names.retain(|x| x.0 != solid);
                names.push((solid, SolidKind::Mesh, name));
            }
            ["f", corners @ ..] => {
                if corners.len() < 3 {
                    return Err(err(format!(
                        "a face needs three vertices, not {}",
                        corners.len()
                    )));
                }
                let mut idx = Vec::with_capacity(corners.len());
                for c in corners {
                    let mut parts = c.split('/');
                    let v = resolve(parts.next().unwrap_or(""), positions.len()).map_err(&err)?;
                    let _texture = parts.next();
                    match parts.next().filter(|s| !s.is_empty()) {
                        Some(vn) => {
                            let vn = resolve(vn, normals.len()).map_err(&err)?;
                            corner_normal[v] = match corner_normal[v] {
                                None => Some(vn),
                                Some(old) if old == vn => Some(vn),
                                Some(_) => Some(usize::MAX),
                            };
                        }
                        None => every_corner_has_normal = false,
                    }
                    idx.push(v as u32);
                }
                // Fan from the first corner keeps the polygon's orientation.
                for k in 1..idx.len() - 1 {
                    triangles.push(([idx[0], idx[k], idx[k + 1]], solid));
                }
                solid_has_faces = true;
            }
            _ => {}
        }
    }
    for (k, kind) in kinds {
        if let Some(n) = names.iter_mut().find(|n| n.0 == k) {
            n.1 = kind;
        }
    }
    // Per-vertex normals only when every face corner names one, the same for each use of a
    // vertex (vertices no face uses are dropped by the split).
    let vertex_normals: Vec<DVec3> =
        if every_corner_has_normal && !corner_normal.contains(&Some(usize::MAX)) {
            corner_normal
                .iter()
                .map(|c| c.map_or(DVec3::ZERO, |i| normals[i]))
                .collect()
        } else {
            Vec::new()
        };
    split_solids(file, &positions, &vertex_normals, &triangles, &names)
}
