//! The sample solid of the Norilsk–Talnakh spinels (Schoneveld et al. 2020): closed, outward,
//! watertight, containing every sample, tight against the samples' convex hull; and exact
//! ray crossings.

use crate::common;

use crate::common::hull::convex_hull_volume;
use crate::common::real::schoneveld_points;
use glam::DVec3;
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::samples::{SampleSolid, SampleSolidOptions};
use prismview::solid::{Surface, TriangleMesh};

/// Vertices, edges and faces of one component.
/// Euler characteristic of each connected component (by shared vertices).
fn component_euler(mesh: &TriangleMesh) -> Vec<i64> {
    mesh.components()
        .iter()
        .map(|c| {
            let edges: std::collections::HashSet<(u32, u32)> = c
                .triangles
                .iter()
                .flat_map(|t| {
                    (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])))
                })
                .collect();
            c.positions.len() as i64 - edges.len() as i64 + c.triangles.len() as i64
        })
        .collect()
}

#[test]
fn schoneveld_gives_a_closed_tight_solid() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    let t0 = std::time::Instant::now();
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    let build = t0.elapsed();
    let report = solid.report().clone();
    let t1 = std::time::Instant::now();
    let tess = solid.tessellate(0.02);
    let r = tess.mesh.check().expect("closed, outward, watertight");
    let chis = component_euler(&tess.mesh);
    let hull = convex_hull_volume(&points);
    println!(
        "{} samples: {} knots + {} ghosts, h = {}, {} rounds, build {build:?}; \
         tessellation {:?}: {} triangles, error {:.2e}, χ = {}, components' χ {chis:?}; \
         volume {:.5} = {:.3} of the hull ({hull:.5}); warnings {:?}",
        points.len(),
        report.knots,
        report.ghost_knots,
        report.spacing,
        report.rounds,
        t1.elapsed(),
        r.triangles,
        tess.chordal_error,
        r.euler_characteristic,
        r.volume,
        r.volume / hull,
        report.warnings
    );
    assert_eq!(report.inside, points.len());
    let outside: Vec<_> = points.iter().filter(|p| !solid.contains(**p)).collect();
    assert!(outside.is_empty(), "{} samples outside", outside.len());
    assert!(tess.chordal_error <= 0.02);
    // Each component is a closed orientable surface: χ = 2 − 2·genus.
    assert!(chis.iter().all(|&c| c <= 2 && c % 2 == 0), "{chis:?}");
    // Tight, not a balloon: well under the samples' convex hull.
    assert!(
        r.volume < 0.5 * hull,
        "volume {} against hull {hull}",
        r.volume
    );
}

/// Where W is exactly 0 over a region (past the support of every basis function), the rim
/// roots of all the lattice edges ending at such a point lie on it: they must be one vertex,
/// not several at one position joined by zero-area faces (the real data has such points).
#[test]
fn no_two_vertices_coincide_and_no_face_is_flat() {
    // Through the composition reader, as `--samples` reads the file.
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/Schoneveld2020.csv"
    ));
    if !path.is_file() {
        eprintln!("{}: absent, test skipped", path.display());
        return;
    }
    let table = read_samples(path, &ReadOptions::default()).unwrap();
    let points: Vec<DVec3> = table.rows.iter().map(|r| r.prism).collect();
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    let tess = solid.tessellate(1e-3);
    let mesh = &tess.mesh;
    mesh.check().expect("closed, outward, watertight");
    let mut positions: Vec<[u64; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.to_array().map(f64::to_bits))
        .collect();
    positions.sort_unstable();
    let shared = positions.windows(2).filter(|w| w[0] == w[1]).count();
    assert_eq!(shared, 0, "{shared} vertices share a position with another");
    let flat = mesh
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            (b - a).cross(c - a).length() == 0.0
        })
        .count();
    assert_eq!(
        flat,
        0,
        "{flat} of {} faces have zero area",
        mesh.triangles.len()
    );
}

#[test]
fn coverage_below_one_stops_early() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    let opts = SampleSolidOptions {
        coverage: 0.9,
        ..Default::default()
    };
    let solid = SampleSolid::build(&points, &opts).unwrap();
    let inside = points.iter().filter(|p| solid.contains(**p)).count();
    assert_eq!(inside, solid.report().inside);
    assert!(inside as f64 >= 0.9 * points.len() as f64, "{inside}");
    assert!(
        solid.report().rounds
            <= SampleSolid::build(&points, &SampleSolidOptions::default())
                .unwrap()
                .report()
                .rounds
    );
}

#[test]
fn ray_crossings_are_exact_and_consistent() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    let mut rng = common::Rng(8);
    let mut crossings = 0;
    for k in 0..200 {
        // Rays through a sample from random directions, starting outside the prism.
        let target = points[(k * 7) % points.len()];
        let dir = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        )
        .normalize();
        let origin = target - dir * 2.0;
        let xs = solid.crossings(origin, dir);
        assert!(
            !xs.is_empty(),
            "the ray through sample {k} misses the solid"
        );
        assert!(xs.len() % 2 == 0, "odd crossings from outside: {xs:?}");
        for (i, &(t, entering)) in xs.iter().enumerate() {
            // Entering and leaving alternate, starting with an entry.
            assert_eq!(entering, i % 2 == 0, "{xs:?}");
            // The implicit function changes sign within 1e-9 of the root.
            let before = solid.implicit(origin + dir * (t - 1e-9));
            let after = solid.implicit(origin + dir * (t + 1e-9));
            assert!(
                (before <= 0.0) == entering && (after >= 0.0) == entering,
                "t {t}: {before:e} {after:e}"
            );
        }
        // The sample lies in an entered stretch.
        let ts = 2.0;
        let depth = xs.iter().filter(|(t, _)| *t < ts).count();
        assert!(
            depth % 2 == 1 || xs.iter().any(|(t, _)| (t - ts).abs() < 1e-9),
            "{xs:?}"
        );
        crossings += xs.len();
    }
    println!("{crossings} crossings on 200 rays");
}
