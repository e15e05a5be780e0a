//! Classification of points against known solids: inside, outside and on the surface of a
//! sphere and a box, and a blob checked against its exact inside test on many random points.

use std::sync::Arc;

use crate::common::analytic::{Blob, Cuboid, Lcg, Sphere};
use glam::DVec3;
use prismview::analysis::classify::DecidedBy;
use prismview::analysis::{locate, Location, PatternIndex, TriangleBvh};
use prismview::solid::Surface;

fn index(name: &str, s: impl Surface + 'static, max_error: f64) -> PatternIndex {
    let tess = s.tessellate(max_error);
    PatternIndex::new(name, Arc::new(s), &tess)
}

fn directions(n: usize) -> Vec<DVec3> {
    // A Fibonacci spiral: well spread, none on the mesh's symmetry planes by construction.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / n as f64 * 2.0;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

#[test]
fn sphere_inside_outside_and_on_the_surface() {
    let sphere = Sphere {
        centre: DVec3::new(0.5, 0.3, 0.5),
        radius: 0.2,
    };
    let idx = index("sphere", sphere, 1e-4);
    let e = idx.chordal_error;
    assert!(e > 0.0 && e <= 1e-4, "chordal error {e}");
    let c = sphere.centre;
    let v = idx.classify(c);
    assert!(v.inside && v.decided_by == DecidedBy::Mesh);
    assert!((v.distance + 0.2).abs() <= e, "{}", v.distance);
    for u in directions(400) {
        for (r, inside) in [
            (0.0, true),
            (0.1, true),
            (0.199, true),
            (0.201, false),
            (0.5, false),
        ] {
            let p = c + u * r;
            let v = idx.classify(p);
            assert_eq!(v.inside, inside, "{p} at radius {r}");
            assert!(
                (v.distance - (r - 0.2)).abs() <= e + 1e-12,
                "{p}: {}",
                v.distance
            );
        }
        // On the surface: within the tolerance of the mesh, decided by the exact solid.
        let p = c + u * 0.2;
        let v = idx.classify(p);
        assert!(v.distance.abs() <= e + 1e-12, "{p}: {}", v.distance);
        assert_eq!(v.decided_by, DecidedBy::Surface);
        assert_eq!(v.inside, sphere.contains(p));
        assert_eq!(v.inside, v.distance <= 0.0);
    }
}

#[test]
fn box_points_exactly() {
    let cuboid = Cuboid {
        min: DVec3::new(0.1, 0.2, 0.3),
        max: DVec3::new(0.6, 0.5, 0.9),
    };
    let idx = index("box", cuboid, 1e-4);
    assert_eq!(idx.chordal_error, 0.0);
    let cases = [
        (DVec3::new(0.35, 0.35, 0.6), true, -0.15),
        (DVec3::new(0.2, 0.3, 0.8), true, -0.1),
        (DVec3::new(0.0, 0.35, 0.6), false, 0.1),
        (DVec3::new(0.35, 0.35, 1.3), false, 0.4),
        (DVec3::new(0.9, 0.9, 0.9), false, 0.5),
        // On faces, edges and corners (some parallel to the +x ray): inside, at distance 0.
        (DVec3::new(0.1, 0.35, 0.6), true, 0.0),
        (DVec3::new(0.6, 0.35, 0.6), true, 0.0),
        (DVec3::new(0.35, 0.5, 0.6), true, 0.0),
        (DVec3::new(0.35, 0.35, 0.9), true, 0.0),
        (DVec3::new(0.35, 0.2, 0.3), true, 0.0),
        (DVec3::new(0.1, 0.2, 0.3), true, 0.0),
        (DVec3::new(0.6, 0.5, 0.9), true, 0.0),
    ];
    for (p, inside, d) in cases {
        let v = idx.classify(p);
        assert_eq!(v.inside, inside, "{p}");
        assert!((v.distance - d).abs() < 1e-12, "{p}: {} vs {d}", v.distance);
        assert_eq!(v.decided_by, DecidedBy::Mesh);
    }
}

#[test]
fn a_blob_agrees_with_its_exact_inside_test() {
    let blob = Blob {
        centre: DVec3::new(0.45, 0.3, 0.55),
        r0: 0.2,
        a: 0.45,
    };
    let tess = blob.tessellate(2e-4);
    assert!(tess.mesh.check().is_ok());
    let bvh = TriangleBvh::new(&tess.mesh);
    let idx = PatternIndex::new("blob", Arc::new(blob), &tess);
    let mut rng = Lcg(7);
    let (mut by_mesh, mut by_surface) = (0, 0);
    let b = blob.bounds();
    for n in 0..20_000 {
        // Half the points in the bounds, half hugging the surface where the two tests could
        // disagree.
        let p = if n % 2 == 0 {
            rng.point_in(b)
        } else {
            let u = (rng.point_in(b) - blob.centre).normalize();
            blob.centre + u * blob.radius(u) * (1.0 + (rng.next() - 0.5) * 1e-2)
        };
        let truth = blob.contains(p);
        let v = idx.classify(p);
        assert_eq!(v.inside, truth, "{p}: distance {}", v.distance);
        assert_eq!(v.distance <= 0.0, truth, "{p}");
        match v.decided_by {
            DecidedBy::Mesh => {
                by_mesh += 1;
                // Outside the band the exact winding alone agrees with the true solid.
                let mesh_inside = locate(&bvh, p) != Location::Outside;
                assert_eq!(mesh_inside, truth, "{p}");
            }
            DecidedBy::Surface => by_surface += 1,
        }
    }
    assert!(
        by_mesh > 12_000 && by_surface > 1000,
        "{by_mesh} by the mesh, {by_surface} by the surface"
    );
}
