//! Closed meshes clipped to the prism and capped (`solid::clip`): closed and outward after the
//! cut, nothing outside, and the volume and area of the analytic clipped solids — also when
//! vertices lie exactly on a face and when a solid's face lies in the prism's.

use std::f64::consts::PI;

use glam::{DMat3, DQuat, DVec3};
use prismview::composition::prism::PRISM;
use prismview::solid::clip::{clip_mesh, clip_to_prism, ConvexPolyhedron, HalfSpace};
use prismview::solid::shapes::{cuboid, ellipsoid, icosphere};
use prismview::solid::{MeshSolid, Surface, TriangleMesh};

use crate::common::Rng;

/// Checks what every clipped mesh must be: closed, oriented and outward (or empty), inside the
/// prism to rounding. Returns its volume (0 when empty).
fn closed_inside(m: &TriangleMesh, what: &str) -> f64 {
    if m.triangles.is_empty() {
        return 0.0;
    }
    let r = m.check().unwrap_or_else(|e| panic!("{what}: {e}"));
    for p in &m.positions {
        assert!(
            PRISM.contains(*p, 1e-12),
            "{what}: {p} is outside the prism"
        );
    }
    r.volume
}

/// The volume of `mesh` ∩ prism by columns along x, an estimate independent of the mesh clip:
/// each column's exact crossings with the mesh, cut to the prism's x range at its (y, z)
/// (exactly: both slanted faces cross it), over `n` × `n` columns on the part of the mesh's
/// bounds with 0 ≤ y ≤ √3⁄2 and 0 ≤ z ≤ 1 (the midpoint rule, whose cells' edges lie on the
/// prism's other faces).
fn column_volume(mesh: &TriangleMesh, n: usize) -> f64 {
    let solid = MeshSolid::new(mesh.clone()).expect("closed input");
    let b = mesh.bounds();
    let s3 = 3f64.sqrt();
    let (y0, y1) = (b.min.y.max(0.0), b.max.y.min(s3 / 2.0));
    let (z0, z1) = (b.min.z.max(0.0), b.max.z.min(1.0));
    if y1 <= y0 || z1 <= z0 {
        return 0.0;
    }
    let (dy, dz) = ((y1 - y0) / n as f64, (z1 - z0) / n as f64);
    let mut volume = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (y, z) = (y0 + (i as f64 + 0.5) * dy, z0 + (j as f64 + 0.5) * dz);
            let (xa, xb) = (y / s3, 1.0 - y / s3);
            let origin = DVec3::new(b.min.x - 1.0, y, z);
            let mut from = None;
            for (t, entering) in solid.crossings(origin, DVec3::X) {
                let x = origin.x + t;
                match (entering, from) {
                    (true, None) => from = Some(x),
                    (false, Some(x0)) => {
                        volume += (x.min(xb) - f64::max(x0, xa)).max(0.0) * dy * dz;
                        from = None;
                    }
                    _ => panic!("unbalanced crossings at (y, z) = ({y}, {z})"),
                }
            }
        }
    }
    volume
}

/// A star-shaped blob: the icosphere's directions d at radius r·(1 + a bumpy function of d),
/// rotated; closed and outward, never intersecting itself.
fn blob(rng: &mut Rng, centre: DVec3, radius: f64) -> TriangleMesh {
    let mut m = icosphere(3, DVec3::ZERO, 1.0);
    let (k, phase) = (
        DVec3::new(
            rng.range(1.0, 4.0),
            rng.range(1.0, 4.0),
            rng.range(1.0, 4.0),
        ),
        rng.range(0.0, 6.0),
    );
    let rot = DQuat::from_euler(
        glam::EulerRot::XYZ,
        rng.range(0.0, 6.3),
        rng.range(0.0, 6.3),
        rng.range(0.0, 6.3),
    );
    for p in &mut m.positions {
        let d = *p;
        let bump = 1.0 + 0.3 * (k.dot(d) * 3.0 + phase).sin();
        *p = centre + rot * (d * radius * bump);
    }
    m.normals.clear();
    m
}

#[test]
fn random_blobs_across_faces_edges_and_corners_stay_closed_and_keep_their_volume() {
    let mut rng = Rng(20);
    // Centres near each face, edge and corner of the prism and inside it.
    let mut centres: Vec<DVec3> = PRISM.corners.iter().map(|c| c.position).collect();
    for &(a, b) in &PRISM.edges {
        centres.push((PRISM.corners[a].position + PRISM.corners[b].position) * 0.5);
    }
    centres.push(DVec3::new(0.5, 0.29, 0.5));
    centres.push(DVec3::new(0.5, 0.0, 0.5));
    centres.push(DVec3::new(0.75, 0.43, 0.5));
    for (k, &c) in centres.iter().enumerate() {
        let jitter = DVec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0);
        let radius = rng.range(0.08, 0.2);
        let m = blob(&mut rng, c + jitter, radius);
        let clipped = clip_to_prism(&m);
        let v = closed_inside(&clipped, &format!("blob {k} at {c}"));
        // At 100 columns a side the columns agree with the clip to about 1e-4 on these blobs
        // (at 800 to 1e-6: they converge to it).
        let expected = column_volume(&m, 100);
        assert!(
            (v - expected).abs() <= 1e-3 * expected + 1e-9,
            "blob {k} at {c}: clipped volume {v}, columns {expected}"
        );
        assert!(v <= m.volume() * (1.0 + 1e-12));
    }
}

#[test]
fn a_sphere_cut_by_a_face_has_the_analytic_volume_and_area() {
    // Centre 0.06 below the Fe²⁺ face, radius 0.15: the face cuts a cap of height 0.09.
    let (r, h) = (0.15, 0.06);
    let centre = DVec3::new(0.5, 0.3, 1.0 - h);
    let sphere = icosphere(6, centre, r);
    // The faceted sphere is smaller than the true one; its own errors bound the clip's.
    let volume_error = 1.0 - sphere.volume() / (4.0 / 3.0 * PI * r.powi(3));
    let area_error = 1.0 - sphere.area() / (4.0 * PI * r * r);
    let clipped = clip_to_prism(&sphere);
    let v = closed_inside(&clipped, "sphere");
    let a = r - h; // the cap's height
    let v_true = 4.0 / 3.0 * PI * r.powi(3) - PI * a * a * (3.0 * r - a) / 3.0;
    let area_true = 2.0 * PI * r * (r + h) + PI * (r * r - h * h);
    assert!(
        (v / v_true - 1.0).abs() <= 2.0 * volume_error,
        "volume {v} against {v_true} (faceting {volume_error:e})"
    );
    assert!(
        (clipped.area() / area_true - 1.0).abs() <= 2.0 * area_error,
        "area {} against {area_true} (faceting {area_error:e})",
        clipped.area()
    );
}

#[test]
fn vertices_exactly_on_a_face_split_the_sphere_in_halves() {
    // The icosphere's vertices with z = 0 about the centre lie exactly on z = 1, and the
    // sphere is symmetric about that plane: the clip keeps exactly half of it.
    let sphere = icosphere(4, DVec3::new(0.5, 0.3, 1.0), 0.12);
    let on = sphere.positions.iter().filter(|p| p.z == 1.0).count();
    assert!(on > 50, "{on} vertices on the face");
    let clipped = clip_to_prism(&sphere);
    let v = closed_inside(&clipped, "half sphere");
    assert!((v - 0.5 * sphere.volume()).abs() < 1e-14, "{v}");
    // The same through the exact plane y = 0 (Fe³⁺ = 0), whose normal is the sphere's y.
    let sphere = icosphere(4, DVec3::new(0.5, 0.0, 0.5), 0.12);
    let rotated = TriangleMesh {
        positions: sphere
            .positions
            .iter()
            .map(|p| DVec3::new(p.x, 0.0, 0.5) + DVec3::new(0.0, p.z - 0.5, -p.y))
            .collect(),
        normals: vec![],
        triangles: sphere.triangles.clone(),
    };
    assert!(rotated.positions.iter().filter(|p| p.y == 0.0).count() > 50);
    let v = closed_inside(&clip_to_prism(&rotated), "half sphere on y = 0");
    assert!((v - 0.5 * sphere.volume()).abs() < 1e-14, "{v}");
}

#[test]
fn solids_with_a_face_in_the_prisms_face_are_cut_elsewhere_and_keep_it() {
    // A box lying on the Fe³⁺-free face (y = 0) and reaching past the Fe³⁺–Al face (x = y/√3).
    let (x0, x1, y1, z0, z1) = (-0.1, 0.3, 0.1, 0.2, 0.4);
    let m = cuboid(DVec3::new(x0, 0.0, z0), DVec3::new(x1, y1, z1));
    let v = closed_inside(&clip_to_prism(&m), "box on y = 0");
    // ∫₀^y1 (x1 − y/√3) dy · (z1 − z0)
    let v_true = (x1 * y1 - y1 * y1 / (2.0 * 3f64.sqrt())) * (z1 - z0);
    assert!((v - v_true).abs() < 1e-15, "{v} against {v_true}");
    // A box whose top is the Fe²⁺ face and which pokes out through the Cr–Fe³⁺ face.
    let m = cuboid(DVec3::new(0.6, 0.1, 0.7), DVec3::new(1.1, 0.3, 1.0));
    let v = closed_inside(&clip_to_prism(&m), "box under z = 1");
    let s3 = 3f64.sqrt();
    // Inside: x ≤ 1 − y/√3; ∫_{0.1}^{0.3} (1 − y/√3 − 0.6) dy · 0.3
    let v_true = (0.4 * 0.2 - (0.09 - 0.01) / (2.0 * s3)) * 0.3;
    assert!((v - v_true).abs() < 1e-15, "{v} against {v_true}");
    // The whole prism as a mesh: clipped, it is itself.
    let prism = prism_mesh();
    let v = closed_inside(&clip_to_prism(&prism), "the prism");
    assert!((v - 0.75f64.sqrt() / 2.0).abs() < 1e-15);
}

/// The prism as a closed mesh (two triangles and three quadrilaterals).
fn prism_mesh() -> TriangleMesh {
    TriangleMesh {
        positions: PRISM.corners.iter().map(|c| c.position).collect(),
        normals: vec![],
        triangles: vec![
            [0, 2, 1],
            [3, 4, 5],
            [0, 1, 4],
            [0, 4, 3],
            [1, 2, 5],
            [1, 5, 4],
            [2, 0, 3],
            [2, 3, 5],
        ],
    }
}

#[test]
fn outside_is_nothing_and_overlapping_solids_keep_their_own_caps() {
    assert!(
        clip_to_prism(&icosphere(3, DVec3::new(0.5, -0.3, 0.5), 0.2))
            .triangles
            .is_empty()
    );
    // Touching the prism at a face from outside: nothing of positive volume is inside.
    let beyond = cuboid(DVec3::new(0.2, -0.2, 0.2), DVec3::new(0.4, 0.0, 0.4));
    assert!(clip_to_prism(&beyond).triangles.is_empty());
    // Two spheres that overlap, in one mesh, both cut by the Mg face: each closed on its own.
    let mut two = icosphere(4, DVec3::new(0.45, 0.3, 0.05), 0.12);
    two.append(&icosphere(4, DVec3::new(0.55, 0.3, 0.05), 0.12));
    let v = closed_inside(&clip_to_prism(&two), "two spheres");
    let one = clip_to_prism(&icosphere(4, DVec3::new(0.45, 0.3, 0.05), 0.12)).volume();
    assert!((v - 2.0 * one).abs() < 1e-12, "{v} against {}", 2.0 * one);
}

#[test]
fn any_convex_region_clips_like_the_prism_does() {
    // A tilted slab cut from an ellipsoid: a general region, its planes in any direction.
    let n = DVec3::new(0.3, -0.4, 0.8).normalize();
    let slab = ConvexPolyhedron::new(vec![
        HalfSpace::new(n, 0.05).unwrap(),
        HalfSpace::new(-n, 0.05).unwrap(),
    ])
    .unwrap();
    let rot = DMat3::from_quat(DQuat::from_rotation_z(0.4));
    let m_axes = DMat3::from_cols(rot.x_axis * 0.3, rot.y_axis * 0.2, rot.z_axis * 0.25);
    let m = ellipsoid(
        5,
        DVec3::ZERO,
        [m_axes.x_axis, m_axes.y_axis, m_axes.z_axis],
    );
    let c = clip_mesh(&m, &slab);
    let r = c.check().unwrap();
    assert!(c.positions.iter().all(|p| slab.contains(*p, 1e-12)));
    // The ellipsoid is M·(unit ball), so the slab |n·x| ≤ d is the ball's slab of half-width
    // s = d / |Mᵀn|, of volume π(2s − 2s³/3), times det M.
    let s = 0.05 / (m_axes.transpose() * n).length();
    let v_true = m_axes.determinant() * PI * (2.0 * s - 2.0 * s.powi(3) / 3.0);
    let faceting = 1.0 - m.volume() / (m_axes.determinant() * 4.0 / 3.0 * PI);
    assert!(
        (r.volume / v_true - 1.0).abs() <= 2.0 * faceting,
        "{} against {v_true} (faceting {faceting:e})",
        r.volume
    );
    // Normals stay unit and outward where the sides keep them.
    assert_eq!(c.normals.len(), c.positions.len());
    assert!(c.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-12));
}
