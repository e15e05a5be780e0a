//! Simple closed meshes for tests, benches and the peers scene: icospheres and boxes.
//!
//! Both are closed and outward ([`TriangleMesh::check`] holds); the icosphere carries its exact
//! sphere normals, the box none (its edges are sharp, so the renderer uses face normals).

use std::collections::HashMap;

use glam::DVec3;

use super::TriangleMesh;

/// Triangles of an icosphere with `subdivisions` levels: 20·4^subdivisions
/// (6 levels give 81,920).
pub fn icosphere_triangles(subdivisions: u32) -> usize {
    20 * 4usize.pow(subdivisions)
}

/// A sphere of `radius` about `centre`: the icosahedron subdivided `subdivisions` times, each
/// new vertex pushed out to the sphere. Vertices lie on the sphere (to rounding), normals are
/// the exact radial directions. Edge midpoints are shared by index, so the mesh is watertight.
pub fn icosphere(subdivisions: u32, centre: DVec3, radius: f64) -> TriangleMesh {
    let (mut dirs, mut triangles) = icosahedron();
    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 2);
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let mut mid = |i: u32, j: u32| {
                *midpoints.entry((i.min(j), i.max(j))).or_insert_with(|| {
                    dirs.push((dirs[i as usize] + dirs[j as usize]).normalize());
                    dirs.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    TriangleMesh {
        positions: dirs.iter().map(|&d| centre + d * radius).collect(),
        normals: dirs,
        triangles,
    }
}

/// An ellipsoid: the icosphere of `subdivisions` levels mapped by p = centre + Σ dᵢ·axesᵢ
/// for each unit direction d, so its semi-axes are `axes` (any independent vectors, in
/// right-handed order for outward faces). Normals are the exact ellipsoid normals.
pub fn ellipsoid(subdivisions: u32, centre: DVec3, axes: [DVec3; 3]) -> TriangleMesh {
    let m = glam::DMat3::from_cols(axes[0], axes[1], axes[2]);
    let normal_map = m.inverse().transpose();
    let sphere = icosphere(subdivisions, DVec3::ZERO, 1.0);
    TriangleMesh {
        positions: sphere.normals.iter().map(|&d| centre + m * d).collect(),
        normals: sphere
            .normals
            .iter()
            .map(|&d| (normal_map * d).normalize())
            .collect(),
        triangles: sphere.triangles,
    }
}

/// The regular icosahedron: unit vertex directions and outward (counter-clockwise) faces.
fn icosahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let dirs = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z).normalize())
    .to_vec();
    let triangles = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (dirs, triangles)
}

/// The axis-aligned box `[min, max]`, two triangles a face, outward, without normals.
/// Each face's diagonal runs from its lowest corner index to the opposite one, so two boxes
/// that share a face triangulate it the same way.
pub fn cuboid(min: DVec3, max: DVec3) -> TriangleMesh {
    let positions = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    // Counter-clockwise seen from outside, starting at the face's lowest corner index.
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // z = min
        [4, 5, 7, 6], // z = max
        [0, 1, 5, 4], // y = min
        [2, 6, 7, 3], // y = max
        [0, 4, 6, 2], // x = min
        [1, 3, 7, 5], // x = max
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    TriangleMesh {
        positions,
        normals: vec![],
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icospheres_are_closed_spheres() {
        for k in 0..4 {
            let m = icosphere(k, DVec3::new(1.0, 2.0, 3.0), 0.5);
            let r = m.check().unwrap();
            assert_eq!(r.triangles, icosphere_triangles(k));
            assert_eq!(r.euler_characteristic, 2);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                let d = *p - DVec3::new(1.0, 2.0, 3.0);
                assert!((d.length() - 0.5).abs() < 1e-15);
                assert!((d.normalize() - *n).length() < 1e-15);
            }
            // The inscribed polyhedron's volume approaches the sphere's from below.
            let v = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
            assert!(r.volume < v && r.volume > v * (1.0 - 0.7 / 4f64.powi(k as i32)));
        }
    }

    #[test]
    fn ellipsoids_are_closed_with_exact_normals() {
        let axes = [
            DVec3::new(0.3, 0.1, 0.0),
            DVec3::new(0.0, 0.1, 0.0),
            DVec3::Z * 0.05,
        ];
        let m = ellipsoid(3, DVec3::splat(0.5), axes);
        let r = m.check().unwrap();
        let exact = 4.0 / 3.0
            * std::f64::consts::PI
            * glam::DMat3::from_cols(axes[0], axes[1], axes[2]).determinant();
        assert!(
            r.volume < exact && r.volume > 0.98 * exact,
            "{} {exact}",
            r.volume
        );
        // The normal is the gradient of |M⁻¹(p − c)|², so it is perpendicular to the surface.
        let inv = glam::DMat3::from_cols(axes[0], axes[1], axes[2]).inverse();
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let q = inv * (*p - DVec3::splat(0.5));
            let g = (inv.transpose() * q).normalize();
            assert!((g - *n).length() < 1e-12);
        }
    }

    #[test]
    fn cuboids_are_closed_boxes() {
        let m = cuboid(DVec3::new(-1.0, 0.0, 2.0), DVec3::new(1.0, 0.5, 5.0));
        let r = m.check().unwrap();
        assert_eq!(r.euler_characteristic, 2);
        assert!((r.volume - 3.0).abs() < 1e-14);
    }
}
