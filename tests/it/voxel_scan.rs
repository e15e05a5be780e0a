//! Voxelization through the scan converter (DESIGN.md §8): the columns of an orthographic view
//! down z agree with the exact surface, sphere volumes converge, the three volume estimates
//! agree, IoU is 1 for identical and 0 for disjoint solids, and the command writes NRRD.

use std::sync::Arc;

use crate::common::analytic::{exact_columns, Cuboid, Lcg, Sphere};
use glam::DVec3;
use prismview::analysis::voxel::{scene_bounds, scene_columns, voxelize_scene};
use prismview::analysis::ColumnGrid;
use prismview::commands::voxelize::{run, VoxelizeArgs};
use prismview::commands::UsageError;
use prismview::scene::{Scene, SceneSolid};
use prismview::solid::Surface;
use prismview::solid::{Level, SolidKind};

fn scene(solids: Vec<(SolidKind, Arc<dyn Surface>)>) -> Scene {
    Scene {
        solids: solids
            .into_iter()
            .enumerate()
            .map(|(k, (kind, s))| SceneSolid::new(format!("solid {k}"), kind, s))
            .collect(),
        samples: vec![],
        ..Scene::default()
    }
}

const SPHERE: Sphere = Sphere {
    centre: DVec3::new(0.48, 0.33, 0.51),
    radius: 0.21,
};

#[test]
fn scan_converted_columns_match_the_exact_surface() {
    let sc = scene(vec![(SolidKind::Pattern, Arc::new(SPHERE))]);
    let grid = ColumnGrid::around(scene_bounds(&sc), 64);
    let fine = vec![Level::for_error(1e-5); sc.solids.len()];
    let (scanned, volumes) = scene_columns(&sc, grid, &fine);
    let exact = exact_columns(grid, &[&SPHERE]);
    let mut worst: f64 = 0.0;
    let mut mismatched = 0;
    for j in 0..64 {
        for i in 0..64 {
            let (a, b) = (scanned.column(i, j), exact.column(i, j));
            if a.len() != b.len() {
                // Only a column grazing the silhouette may differ in having an interval.
                let c = grid.centre(i, j, 0);
                let r = (c.truncate() - SPHERE.centre.truncate()).length();
                assert!(
                    (r - SPHERE.radius).abs() < 1e-3,
                    "column ({i}, {j}) at r = {r}"
                );
                mismatched += 1;
                continue;
            }
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x.z0 - y.z0).abs()).max((x.z1 - y.z1).abs());
            }
        }
    }
    // Depths are f32 along a ray about 1.2 long; the mesh is within 1e-5 of the sphere, so
    // away from the silhouette (where depth changes fast with the mesh) they agree closely.
    assert!(mismatched <= 2, "{mismatched} silhouette columns differ");
    assert!(worst < 5e-3, "worst interval end difference {worst}");
    let rel = (scanned.union_volume(&[0]) / exact.union_volume(&[0]) - 1.0).abs();
    assert!(rel < 1e-4, "integrals differ by {rel}");
    assert!((volumes[0] / SPHERE.volume() - 1.0).abs() < 1e-4);
}

#[test]
fn sphere_volumes_converge_through_the_scan_converter() {
    let mut rng = Lcg(11);
    let placements: Vec<Sphere> = (0..6)
        .map(|_| Sphere {
            centre: SPHERE.centre + DVec3::new(rng.next(), rng.next(), rng.next()) * 0.05,
            ..SPHERE
        })
        .collect();
    let mut last = f64::INFINITY;
    for n in [16, 32, 64, 128] {
        let (mut ev, mut ei, mut em) = (0.0, 0.0, 0.0);
        for s in &placements {
            // Two small boxes pin the grid to the unit cube, so the sphere's place against
            // the cells changes with the placement.
            let corner = |lo: f64| Cuboid {
                min: DVec3::splat(lo),
                max: DVec3::splat(lo + 0.05),
            };
            let sc = scene(vec![
                (SolidKind::Pattern, Arc::new(*s)),
                (SolidKind::Samples, Arc::new(corner(0.0))),
                (SolidKind::Samples, Arc::new(corner(0.95))),
            ]);
            let v = voxelize_scene(&sc, n).unwrap();
            let exact = s.volume();
            let voxels = v.voxels.solid_voxels(0) as f64 * v.voxels.grid.cell_volume();
            ev += (voxels / exact - 1.0).powi(2);
            ei += (v.columns.union_volume(&[0]) / exact - 1.0).powi(2);
            em += (v.mesh_volumes[0] / exact - 1.0).powi(2);
        }
        let k = placements.len() as f64;
        let (ev, ei, em) = ((ev / k).sqrt(), (ei / k).sqrt(), (em / k).sqrt());
        println!("N = {n:4}: RMS relative error: voxels {ev:.2e}, thickness integral {ei:.2e}, mesh {em:.2e}");
        assert!(
            ev < last,
            "the voxel error falls: {ev} at N = {n}, {last} before"
        );
        last = ev;
        if n == 128 {
            assert!(ev < 1e-3 && ei < 1e-3 && em < 1e-3, "{ev} {ei} {em}");
        }
    }
}

#[test]
fn identical_solids_overlap_fully_and_disjoint_ones_not_at_all() {
    let other = Sphere {
        centre: SPHERE.centre + DVec3::new(0.0, 0.0, 0.45),
        ..SPHERE
    };
    let sc = scene(vec![
        (SolidKind::Pattern, Arc::new(SPHERE)),
        (SolidKind::Samples, Arc::new(SPHERE)),
        (SolidKind::Samples, Arc::new(other)),
    ]);
    let grid = ColumnGrid::around(scene_bounds(&sc), 128);
    let levels = vec![Level::for_error(1e-4); sc.solids.len()];
    let (cols, _) = scene_columns(&sc, grid, &levels);
    let v = |s: usize| cols.union_volume(&[s]);
    let iou = prismview::analysis::summary::iou;
    assert_eq!(iou(v(0), v(1), cols.overlap_volume(&[0], &[1])), 1.0);
    assert_eq!(iou(v(0), v(2), cols.overlap_volume(&[0], &[2])), 0.0);
    let vox = voxelize_scene(&sc, 64).unwrap();
    let counts = vox.voxels.label_counts();
    assert_eq!(counts[1], 0, "no voxel is in the pattern alone");
    assert_eq!(counts[3], vox.voxels.solid_voxels(0));
}

#[test]
fn the_command_writes_nrrd_and_checks_its_resolution() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scene(vec![
        (SolidKind::Pattern, Arc::new(SPHERE)),
        (
            SolidKind::Samples,
            Arc::new(Cuboid {
                min: DVec3::new(0.3, 0.2, 0.2),
                max: DVec3::new(0.6, 0.4, 0.5),
            }),
        ),
    ]);
    for res in [0, 2049] {
        let out = dir.path().join(format!("bad{res}.nrrd"));
        let e = run(
            &VoxelizeArgs {
                res,
                out: out.clone(),
            },
            &sc,
        )
        .unwrap_err();
        assert!(e.downcast_ref::<UsageError>().is_some(), "{e}");
        assert!(e.to_string().contains("--res"), "{e}");
        assert!(!out.exists());
    }
    let out = dir.path().join("scene.nrrd");
    run(
        &VoxelizeArgs {
            res: 40,
            out: out.clone(),
        },
        &sc,
    )
    .unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"NRRD0004\n"));
    let text = String::from_utf8_lossy(&bytes[..400]);
    assert!(
        text.contains("sizes: 40 40 40\n") && text.contains("encoding: gzip\n"),
        "{text}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "only the NRRD is left");
    // Into a folder that does not exist: an error naming the file, and nothing written.
    let bad = dir.path().join("no/such/dir/x.nrrd");
    let e = run(&VoxelizeArgs { res: 8, out: bad }, &sc).unwrap_err();
    assert!(format!("{e:#}").contains("x.nrrd"), "{e:#}");
}

#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let sc = scene(vec![
        (SolidKind::Pattern, Arc::new(SPHERE)),
        (
            SolidKind::Samples,
            Arc::new(Cuboid {
                min: DVec3::new(0.3, 0.2, 0.2),
                max: DVec3::new(0.6, 0.4, 0.5),
            }),
        ),
    ]);
    let dir = tempfile::tempdir().unwrap();
    let bytes: Vec<Vec<u8>> = [1, 3]
        .iter()
        .map(|&threads| {
            let out = dir.path().join(format!("t{threads}.nrrd"));
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                run(
                    &VoxelizeArgs {
                        res: 48,
                        out: out.clone(),
                    },
                    &sc,
                )
            })
            .unwrap();
            std::fs::read(out).unwrap()
        })
        .collect();
    assert_eq!(bytes[0], bytes[1]);
}
