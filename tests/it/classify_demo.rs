//! The demo pattern (a B-spline solid fitted to real analyses) classified two independent
//! ways: the exact winding number of its fine mesh (the exact surface deciding within the
//! chordal-error band) against the spline's own inside test, on many random points; and near
//! the surface, the mesh's verdict against the crossings of the exact surface along the normal.

use std::sync::Arc;

use glam::DVec3;
use prismview::analysis::classify::{DecidedBy, CLASSIFY_MAX_ERROR};
use prismview::analysis::PatternIndex;
use prismview::solid::{PatternSolid, Surface, Tessellation};

const DEMO: &str = include_str!("../../data/demo-pattern.toml");

fn demo() -> (Arc<dyn Surface>, Tessellation, PatternIndex) {
    let (solid, meta, _) = PatternSolid::from_toml_str("demo-pattern.toml", DEMO).unwrap();
    let solid: Arc<dyn Surface> = Arc::new(solid);
    let tess = solid.tessellate(CLASSIFY_MAX_ERROR);
    assert!(
        tess.chordal_error <= CLASSIFY_MAX_ERROR,
        "{}",
        tess.chordal_error
    );
    let idx = PatternIndex::new(&meta.name, solid.clone(), &tess);
    (solid, tess, idx)
}

/// xorshift64: a fixed stream of numbers in [0, 1).
fn stream(mut s: u64) -> impl FnMut() -> f64 {
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn random_points_agree_with_the_spline_inside_test() {
    let (solid, _, idx) = demo();
    let b = solid.bounds();
    let mut next = stream(0x2545_f491_4f6c_dd1d);
    let n = 5000;
    let mut inside = 0;
    for _ in 0..n {
        let p = b.min + (b.max - b.min) * DVec3::new(next(), next(), next());
        let truth = solid.contains(p);
        let v = idx.classify(p);
        assert_eq!(v.inside, truth, "{p}: distance {}", v.distance);
        assert_eq!(v.distance <= 0.0, truth, "{p}");
        inside += truth as usize;
    }
    assert!(
        inside > n / 10 && inside < n * 9 / 10,
        "{inside} of {n} inside"
    );
}

#[test]
fn near_the_surface_the_mesh_agrees_with_the_exact_crossings() {
    let (solid, tess, idx) = demo();
    let mesh = &tess.mesh;
    let mut next = stream(0x9e37_79b9_7f4a_7c15);
    let mut by_mesh = 0;
    for _ in 0..4000 {
        // A mesh vertex pushed along its (exact) normal by up to ±5e-4: the exact surface
        // crosses that short ray once, leaving when the point is inside.
        let k = (next() * mesh.positions.len() as f64) as usize;
        let n = mesh.normals[k];
        let p = mesh.positions[k] + n * (next() - 0.5) * 1e-3;
        let exits = |d: DVec3| -> i32 {
            solid
                .crossings(p, d)
                .iter()
                .map(|&(_, entering)| if entering { -1 } else { 1 })
                .sum()
        };
        let (w_out, w_in) = (exits(n), exits(-n));
        assert_eq!(w_out, w_in, "{p}: the two rays disagree");
        let v = idx.classify(p);
        if v.decided_by == DecidedBy::Mesh {
            by_mesh += 1;
            assert_eq!(v.inside, w_out == 1, "{p}: distance {}", v.distance);
        }
    }
    assert!(by_mesh > 1000, "{by_mesh} decided by the mesh");
}
