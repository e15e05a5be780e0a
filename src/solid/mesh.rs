//! Triangle meshes of closed solids, and the checks that make them trustworthy for scan
//! conversion (closed, consistently and outwardly oriented).

use std::collections::HashMap;

use glam::DVec3;

/// An indexed triangle mesh in prism units.
///
/// # Guarantees (after [`TriangleMesh::check`] returns `Ok`)
/// - every undirected edge is used by exactly two triangles, once in each direction
///   (closed and consistently oriented);
/// - the signed volume is positive (faces are counter-clockwise seen from outside);
/// - no triangle repeats a vertex index.
///
/// `normals` is either empty or holds one unit outward normal per vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Axis-aligned bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a DVec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
    }

    pub fn grow(self, p: DVec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The box both boxes hold (empty when they do not meet).
    pub fn intersection(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.max(o.min),
            max: self.max.min(o.max),
        }
    }

    /// Whether `p` lies in the box (boundary included).
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    pub fn centre(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            (self.max - self.min).length()
        }
    }
}

/// What makes a mesh unfit to be a closed solid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshDefect {
    #[error("the mesh has no triangles")]
    Empty,
    #[error("triangle {triangle} refers to vertex {index}, but there are {count} vertices")]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        count: usize,
    },
    #[error("triangle {triangle} repeats a vertex")]
    DegenerateTriangle { triangle: usize },
    #[error("vertex {vertex} is not finite")]
    NonFinite { vertex: usize },
    #[error("edge {a}-{b} is used {forward} times in one direction and {backward} in the other (a closed, oriented mesh uses it once each way)")]
    OpenOrInconsistentEdge {
        a: u32,
        b: u32,
        forward: u32,
        backward: u32,
    },
    #[error("the signed volume is not a finite number ({volume}): the coordinates are too large for double precision")]
    VolumeNotFinite { volume: f64 },
    #[error("the signed volume is {volume:e}, not positive: the faces point inwards")]
    InsideOut { volume: f64 },
    #[error("the signed volume is 0: the mesh is flat and encloses nothing")]
    Flat,
}

/// Figures from a successful [`TriangleMesh::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshReport {
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    /// V − E + F; 2 for each sphere-like component.
    pub euler_characteristic: i64,
    pub volume: f64,
}

impl TriangleMesh {
    /// Bounds of the vertex positions.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.positions)
    }

    /// Signed volume by the divergence theorem (positive for outward faces).
    pub fn volume(&self) -> f64 {
        // Relative to the bounds' centre, so huge coordinates keep their precision.
        let o = self.bounds().centre();
        let o = if o.is_finite() { o } else { DVec3::ZERO };
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize] - o);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Surface area: the sum of the triangles' areas (prism units²).
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                (b - a).cross(c - a).length()
            })
            .sum::<f64>()
            * 0.5
    }

    /// The triangles whose vertex indices are in range, as meshes of the groups that share
    /// vertices (union–find over the triangles' corners), in order of their first triangle;
    /// each keeps only the vertices it uses. For a closed mesh, its connected pieces.
    pub fn components(&self) -> Vec<TriangleMesh> {
        let n = self.positions.len();
        let valid: Vec<[u32; 3]> = self
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| (i as usize) < n))
            .collect();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn root(parent: &mut [u32], mut i: u32) -> u32 {
            while parent[i as usize] != i {
                let up = parent[parent[i as usize] as usize];
                parent[i as usize] = up;
                i = up;
            }
            i
        }
        for t in &valid {
            let r0 = root(&mut parent, t[0]);
            for &v in &t[1..] {
                let r = root(&mut parent, v);
                if r != r0 {
                    parent[r as usize] = r0;
                }
            }
        }
        let mut index_of: HashMap<u32, usize> = HashMap::new();
        let mut groups: Vec<Vec<[u32; 3]>> = Vec::new();
        for t in valid {
            let r = root(&mut parent, t[0]);
            let g = *index_of.entry(r).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(t);
        }
        groups.iter().map(|g| self.subset(g)).collect()
    }

    /// The mesh of `triangles` (indices in range of this mesh's vertices) with only the
    /// vertices they use, renumbered in order of use; normals kept where this mesh has one
    /// per vertex.
    pub fn subset(&self, triangles: &[[u32; 3]]) -> TriangleMesh {
        let mut map = vec![u32::MAX; self.positions.len()];
        let mut out = TriangleMesh::default();
        let normals = self.normals.len() == self.positions.len();
        for t in triangles {
            let t = t.map(|i| {
                let m = &mut map[i as usize];
                if *m == u32::MAX {
                    *m = out.positions.len() as u32;
                    out.positions.push(self.positions[i as usize]);
                    if normals {
                        out.normals.push(self.normals[i as usize]);
                    }
                }
                *m
            });
            out.triangles.push(t);
        }
        out
    }

    /// Appends `other`, renumbering its indices.
    pub fn append(&mut self, other: &TriangleMesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        if self.normals.len() + other.normals.len() == self.positions.len() {
            self.normals.extend_from_slice(&other.normals);
        } else {
            self.normals.clear();
        }
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// Verifies the guarantees above; the first defect found is returned.
    pub fn check(&self) -> Result<MeshReport, MeshDefect> {
        if self.triangles.is_empty() {
            return Err(MeshDefect::Empty);
        }
        let n = self.positions.len();
        if let Some(v) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshDefect::NonFinite { vertex: v });
        }
        // Directed-edge counts keyed by the undirected edge (min, max).
        let mut edges: HashMap<(u32, u32), (u32, u32)> =
            HashMap::with_capacity(self.triangles.len() * 2);
        for (t, tri) in self.triangles.iter().enumerate() {
            for &index in tri {
                if index as usize >= n {
                    return Err(MeshDefect::IndexOutOfRange {
                        triangle: t,
                        index,
                        count: n,
                    });
                }
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] {
                return Err(MeshDefect::DegenerateTriangle { triangle: t });
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_default();
                if a < b {
                    e.0 += 1;
                } else {
                    e.1 += 1;
                }
            }
        }
        let mut bad: Vec<_> = edges
            .iter()
            .filter(|(_, &(f, b))| f != 1 || b != 1)
            .collect();
        if !bad.is_empty() {
            bad.sort(); // report the same edge every time
            let (&(a, b), &(forward, backward)) = bad[0];
            return Err(MeshDefect::OpenOrInconsistentEdge {
                a,
                b,
                forward,
                backward,
            });
        }
        let volume = self.volume();
        if !volume.is_finite() {
            return Err(MeshDefect::VolumeNotFinite { volume });
        }
        if volume == 0.0 {
            return Err(MeshDefect::Flat);
        }
        if volume < 0.0 {
            return Err(MeshDefect::InsideOut { volume });
        }
        let used = {
            let mut seen = vec![false; n];
            for t in &self.triangles {
                for &i in t {
                    seen[i as usize] = true;
                }
            }
            seen.iter().filter(|&&s| s).count()
        };
        Ok(MeshReport {
            vertices: used,
            edges: edges.len(),
            triangles: self.triangles.len(),
            euler_characteristic: used as i64 - edges.len() as i64 + self.triangles.len() as i64,
            volume,
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A unit cube [0,1]³ with outward faces; used by tests across the crate.
    pub fn cube() -> TriangleMesh {
        crate::solid::shapes::cuboid(DVec3::ZERO, DVec3::ONE)
    }

    #[test]
    fn cube_is_closed_and_outward() {
        let r = cube().check().unwrap();
        assert_eq!(r.euler_characteristic, 2);
        assert!((r.volume - 1.0).abs() < 1e-15);
        assert!((cube().area() - 6.0).abs() < 1e-15);
    }

    #[test]
    fn components_are_the_pieces_that_share_vertices() {
        let mut two = cube();
        let mut far = cube();
        far.positions
            .iter_mut()
            .for_each(|p| *p += DVec3::splat(3.0));
        two.append(&far);
        let parts = two.components();
        assert_eq!(parts.len(), 2);
        assert!(parts[1].positions.iter().all(|p| p.min_element() >= 3.0));
        for p in &parts {
            assert_eq!(p.positions.len(), 8);
            assert!((p.check().unwrap().volume - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn defects_are_named() {
        let mut m = cube();
        m.triangles.pop();
        assert!(matches!(
            m.check(),
            Err(MeshDefect::OpenOrInconsistentEdge { .. })
        ));
        let mut m = cube();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        assert!(matches!(m.check(), Err(MeshDefect::InsideOut { .. })));
        let mut m = cube();
        for p in &mut m.positions {
            *p *= 1e150;
        }
        assert!(matches!(m.check(), Err(MeshDefect::VolumeNotFinite { .. })));
        // A triangle and its back: closed and consistently oriented, but flat.
        let sheet = TriangleMesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            normals: vec![],
            triangles: vec![[0, 1, 2], [0, 2, 1]],
        };
        assert_eq!(sheet.check(), Err(MeshDefect::Flat));
        let mut m = cube();
        m.triangles[0][0] = 99;
        assert!(matches!(m.check(), Err(MeshDefect::IndexOutOfRange { .. })));
        assert_eq!(TriangleMesh::default().check(), Err(MeshDefect::Empty));
    }
}
