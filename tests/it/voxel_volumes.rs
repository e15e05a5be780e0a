//! Voxel volumes of known solids converge to their exact volumes as the grid is refined; the
//! overlap integrals give IoU 1 for identical solids and 0 for disjoint ones.

use crate::common::analytic::{exact_columns, Cuboid, Lcg, Sphere};
use glam::DVec3;
use prismview::analysis::summary::iou;
use prismview::analysis::{ColumnGrid, VoxelGrid};
use prismview::solid::Surface;
use prismview::style::Group;

const SPHERE: Sphere = Sphere {
    centre: DVec3::new(0.52, 0.31, 0.47),
    radius: 0.23,
};

/// Root-mean-square relative errors of the voxel volume and of the thickness integral of spheres placed
/// at a few offsets against the grid (one placement's lattice count wobbles; the mean much less).
fn sphere_errors(n: usize) -> (f64, f64) {
    let mut rng = Lcg(3);
    let k = 16;
    let (mut ev, mut ei) = (0.0, 0.0);
    for _ in 0..k {
        let o = DVec3::new(rng.next(), rng.next(), rng.next()) * 0.06;
        let s = Sphere {
            centre: SPHERE.centre + o,
            ..SPHERE
        };
        // A grid over a fixed box, so the sphere's position against the cells changes.
        let grid = ColumnGrid::around(SPHERE.bounds().grow(SPHERE.centre + 0.3), n);
        let cols = exact_columns(grid, &[&s]);
        let vox = VoxelGrid::from_columns(&cols, vec![Group::Pattern]).unwrap();
        let voxel_volume = vox.solid_voxels(0) as f64 * grid.cell_volume();
        ev += (voxel_volume / s.volume() - 1.0).powi(2);
        ei += (cols.union_volume(&[0]) / s.volume() - 1.0).powi(2);
    }
    ((ev / k as f64).sqrt(), (ei / k as f64).sqrt())
}

#[test]
fn sphere_voxel_volume_converges() {
    let mut errors = Vec::new();
    for n in [16, 32, 64, 128] {
        let (ev, ei) = sphere_errors(n);
        println!("N = {n:4}: voxels {ev:.2e}, thickness integral {ei:.2e}");
        if let Some(&(last, _)) = errors.last() {
            assert!(
                ev < last,
                "the voxel error falls: {ev} at N = {n}, {last} before"
            );
        }
        errors.push((ev, ei));
    }
    let (coarse, fine) = (errors[0], errors[3]);
    assert!(fine.0 < 5e-4, "voxel volume error {} at N = 128", fine.0);
    // The midpoint rule's error wobbles with the rim's position; over N = 16 … 128 it falls
    // by far more than 10×.
    assert!(
        fine.1 < 2e-4 && fine.1 < coarse.1 / 10.0,
        "thickness integral {:?}",
        errors
    );
}

#[test]
fn a_box_on_the_cell_boundaries_is_exact() {
    // Faces halfway between cell centres: every voxel is all in or all out.
    let grid = ColumnGrid {
        min: DVec3::ZERO,
        spacing: DVec3::splat(0.1),
        dims: [10, 10, 10],
    };
    let b = Cuboid {
        min: DVec3::new(0.2, 0.3, 0.1),
        max: DVec3::new(0.7, 0.6, 0.9),
    };
    let cols = exact_columns(grid, &[&b]);
    let vox = VoxelGrid::from_columns(&cols, vec![Group::Samples]).unwrap();
    assert_eq!(vox.solid_voxels(0), 5 * 3 * 8);
    assert_eq!(vox.label_counts(), [1000 - 120, 0, 120, 0]);
    assert!((cols.union_volume(&[0]) - 0.5 * 0.3 * 0.8).abs() < 1e-12);
}

#[test]
fn iou_of_identical_and_disjoint_solids() {
    let other = Sphere {
        centre: SPHERE.centre + DVec3::X * 0.5,
        ..SPHERE
    };
    let both = SPHERE.bounds().union(other.bounds());
    let grid = ColumnGrid::around(both, 96);
    let cols = exact_columns(grid, &[&SPHERE, &SPHERE, &other]);
    let v = |s: usize| cols.union_volume(&[s]);
    assert_eq!(iou(v(0), v(1), cols.overlap_volume(&[0], &[1])), 1.0);
    assert_eq!(iou(v(0), v(2), cols.overlap_volume(&[0], &[2])), 0.0);
    assert_eq!(cols.overlap_volume(&[0], &[2]), 0.0);
    assert!(v(0) > 0.9 * SPHERE.volume());
}
