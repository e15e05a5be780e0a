//! Interchange files (DESIGN.md §11): the PLY scene and OBJ meshes, written and read back;
//! NRRD label volumes ([`nrrd`]); PNG images and NPY thickness arrays.
//!
//! A scene file holds several closed solids; each keeps a name and a [`SolidKind`]. Reading
//! returns one `(name, kind, mesh)` per solid with its vertices renumbered from 0.

pub mod npy;
pub mod nrrd;
pub mod obj;
pub mod output;
pub mod ply;
pub mod png;

use std::fmt;

use glam::DVec3;

use crate::solid::SolidKind;
use crate::solid::TriangleMesh;

/// One solid to write.
#[derive(Debug, Clone, Copy)]
pub struct MeshPart<'a> {
    pub name: &'a str,
    pub kind: SolidKind,
    pub mesh: &'a TriangleMesh,
}

/// One solid read back: its name, kind and mesh.
pub type NamedMesh = (String, SolidKind, TriangleMesh);

/// Where in a file an error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line of a text file or of a PLY header.
    Line(usize),
    /// 1-based line and column (in bytes) of a text file.
    LineColumn(usize, usize),
    /// Byte offset into binary data.
    Byte(u64),
    Nowhere,
}

/// A mesh file that cannot be read (or written).
#[derive(Debug, thiserror::Error)]
pub struct MeshFileError {
    pub file: String,
    pub location: Location,
    pub message: String,
}

impl fmt::Display for MeshFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Location::Line(l) => write!(f, "{}:{}: {}", self.file, l, self.message),
            Location::LineColumn(l, c) => {
                write!(f, "{}:{}:{}: {}", self.file, l, c, self.message)
            }
            Location::Byte(b) => write!(f, "{}: at byte {}: {}", self.file, b, self.message),
            Location::Nowhere => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl MeshFileError {
    pub fn new(file: &str, location: Location, message: impl Into<String>) -> MeshFileError {
        MeshFileError {
            file: file.to_string(),
            location,
            message: message.into(),
        }
    }
}

/// The kind named in a `solid K KIND NAME` comment.
pub fn parse_kind(s: &str) -> Option<SolidKind> {
    match s {
        "pattern" => Some(SolidKind::Pattern),
        "samples" => Some(SolidKind::Samples),
        "mesh" => Some(SolidKind::Mesh),
        _ => None,
    }
}

/// A name fit for a one-line header: control characters become spaces.
pub fn one_line(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if s.trim().is_empty() {
        "unnamed".to_string()
    } else {
        s.trim().to_string()
    }
}

/// Splits one shared vertex array into solids: the triangles of solid k (in file order) with
/// the vertices they use, renumbered in ascending order of their index in the file.
/// `names[k]` gives each solid's name and kind (solids without one are "solid K", mesh).
/// `normals` is empty or one per position; a solid keeps them only when it has them all.
///
/// # Errors
/// A file without a single triangle is an error naming `file`: it holds no solid, and an
/// empty list of solids would read as if no mesh file had been given.
pub fn split_solids(
    file: &str,
    positions: &[DVec3],
    normals: &[DVec3],
    triangles: &[([u32; 3], usize)],
    names: &[(usize, SolidKind, String)],
) -> Result<Vec<NamedMesh>, MeshFileError> {
    if triangles.is_empty() {
        return Err(MeshFileError::new(
            file,
            Location::Nowhere,
            "the file has no faces: a mesh needs at least one triangle",
        ));
    }
    let count = triangles
        .iter()
        .map(|t| t.1 + 1)
        .chain(names.iter().map(|n| n.0 + 1))
        .max()
        .unwrap_or(0);
    let mut out = Vec::new();
    let mut map = vec![u32::MAX; positions.len()];
    for k in 0..count {
        let tris: Vec<[u32; 3]> = triangles.iter().filter(|t| t.1 == k).map(|t| t.0).collect();
        let named = names.iter().find(|n| n.0 == k);
        if tris.is_empty() && named.is_none() {
            continue;
        }
        let mut used: Vec<u32> = tris.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        for (new, &old) in used.iter().enumerate() {
            map[old as usize] = new as u32;
        }
        let mesh = TriangleMesh {
            positions: used.iter().map(|&i| positions[i as usize]).collect(),
            normals: if normals.len() == positions.len() {
                used.iter().map(|&i| normals[i as usize]).collect()
            } else {
                Vec::new()
            },
            triangles: tris.iter().map(|t| t.map(|i| map[i as usize])).collect(),
        };
        let (kind, name) = named.map_or((SolidKind::Mesh, format!("solid {k}")), |n| {
            (n.1, n.2.clone())
        });
        out.push((name, kind, mesh));
    }
    Ok(out)
}
