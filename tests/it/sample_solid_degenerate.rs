//! Degenerate sample sets are named states: an error or a valid small closed solid, never a
//! panic or NaN (DESIGN.md §13).

use crate::common;

use glam::DVec3;
use prismview::solid::samples::{Domain, SampleSolid, SampleSolidError, SampleSolidOptions};
use prismview::solid::Surface;

/// Builds, tessellates and checks: closed, outward, finite, every sample inside.
fn closed_solid_around(points: &[DVec3], opts: &SampleSolidOptions) -> SampleSolid {
    let solid = SampleSolid::build(points, opts).expect("a solid");
    let t = solid.tessellate(0.01);
    let r = t.mesh.check().expect("closed, outward mesh");
    assert!(t.mesh.positions.iter().all(|p| p.is_finite()));
    assert!(t
        .mesh
        .normals
        .iter()
        .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-9));
    assert!(t.chordal_error.is_finite() && t.chordal_error <= 0.01);
    for p in points {
        assert!(
            solid.contains(*p),
            "{p} outside; report {:?}",
            solid.report()
        );
    }
    println!(
        "{} samples: {} triangles, χ = {}, volume {:.3e}, rounds {}",
        points.len(),
        r.triangles,
        r.euler_characteristic,
        r.volume,
        solid.report().rounds
    );
    solid
}

#[test]
fn zero_samples_is_an_error() {
    let e = SampleSolid::build(&[], &SampleSolidOptions::default()).err();
    assert_eq!(e, Some(SampleSolidError::NoSamples));
}

#[test]
fn non_finite_samples_are_named() {
    let pts = [DVec3::splat(0.3), DVec3::new(0.2, f64::NAN, 0.1)];
    let e = SampleSolid::build(&pts, &SampleSolidOptions::default()).err();
    assert_eq!(e, Some(SampleSolidError::NonFinite { index: 1 }));
}

#[test]
fn bad_options_are_named() {
    let p = [DVec3::splat(0.3)];
    for (opts, want) in [
        (
            SampleSolidOptions {
                margin: Some(0.0),
                ..Default::default()
            },
            SampleSolidError::Margin(0.0),
        ),
        (
            SampleSolidOptions {
                reach: Some(-0.01),
                ..Default::default()
            },
            SampleSolidError::Reach(-0.01),
        ),
        (
            SampleSolidOptions {
                reach: Some(f64::INFINITY),
                ..Default::default()
            },
            SampleSolidError::Reach(f64::INFINITY),
        ),
        (
            SampleSolidOptions {
                coverage: 1.5,
                ..Default::default()
            },
            SampleSolidError::Coverage(1.5),
        ),
        (
            SampleSolidOptions {
                degree: 1,
                ..Default::default()
            },
            SampleSolidError::Degree(1),
        ),
        (
            SampleSolidOptions {
                max_knots: 0,
                ..Default::default()
            },
            SampleSolidError::MaxKnots,
        ),
    ] {
        assert_eq!(SampleSolid::build(&p, &opts).err(), Some(want));
    }
}

#[test]
fn one_sample_gives_a_small_lens() {
    let p = DVec3::new(0.4, 0.3, 0.5);
    let solid = closed_solid_around(&[p], &SampleSolidOptions::default());
    let t = solid.tessellate(0.01);
    // Thickness about 2δ at the sample, extent about a knot spacing.
    let b = t.mesh.bounds();
    assert!(b.diagonal() < 0.5, "{:?}", b);
    assert!(t.mesh.check().unwrap().euler_characteristic == 2);
}

#[test]
fn two_samples() {
    closed_solid_around(
        &[DVec3::new(0.3, 0.2, 0.4), DVec3::new(0.6, 0.3, 0.5)],
        &SampleSolidOptions::default(),
    );
}

#[test]
fn three_samples() {
    closed_solid_around(
        &[
            DVec3::new(0.3, 0.2, 0.4),
            DVec3::new(0.6, 0.3, 0.5),
            DVec3::new(0.4, 0.5, 0.6),
        ],
        &SampleSolidOptions::default(),
    );
}

#[test]
fn collinear_samples() {
    let pts: Vec<DVec3> = (0..20)
        .map(|i| DVec3::new(0.2, 0.1, 0.2) + DVec3::new(0.02, 0.01, 0.015) * i as f64)
        .collect();
    closed_solid_around(&pts, &SampleSolidOptions::default());
}

#[test]
fn coplanar_samples() {
    let pts: Vec<DVec3> = (0..60)
        .map(|i| {
            let (a, b) = ((i % 8) as f64 / 8.0, (i / 8) as f64 / 8.0);
            DVec3::new(
                0.2 + 0.3 * a + 0.1 * b,
                0.1 + 0.3 * b,
                0.3 + 0.2 * a - 0.1 * b,
            )
        })
        .collect();
    closed_solid_around(&pts, &SampleSolidOptions::default());
}

#[test]
fn duplicate_samples() {
    let mut pts = vec![DVec3::new(0.3, 0.2, 0.4); 5];
    pts.extend(vec![DVec3::new(0.5, 0.3, 0.45); 7]);
    closed_solid_around(&pts, &SampleSolidOptions::default());
}

#[test]
fn samples_on_the_prism_faces() {
    // On the Mg face (z = 0), the Fe²⁺ face (z = 1) and the Al–Cr side face (y = 0), with the
    // base as domain for the first two.
    let mut rng = common::Rng(4);
    let base: Vec<DVec3> = (0..40)
        .map(|_| DVec3::new(rng.range(0.2, 0.6), rng.range(0.05, 0.3), 0.0))
        .collect();
    let opts = SampleSolidOptions {
        domain: Domain::Base,
        ..Default::default()
    };
    closed_solid_around(&base, &opts);
    let top: Vec<DVec3> = base.iter().map(|p| DVec3::new(p.x, p.y, 1.0)).collect();
    closed_solid_around(&top, &SampleSolidOptions::default());
    let side: Vec<DVec3> = (0..40)
        .map(|_| DVec3::new(rng.range(0.1, 0.9), 0.0, rng.range(0.1, 0.9)))
        .collect();
    closed_solid_around(&side, &SampleSolidOptions::default());
}

#[test]
fn two_clusters_far_apart_make_a_solid() {
    // Three magnetites near Fe₃O₄ and six Al-spinels near MgAl₂O₄ (the shape of the
    // ObesoKelemen2019 file): the ghost rings run straight along the two long hull edges,
    // whose points, collinear up to rounding, once forced a hull sliver no knot cloud fits in.
    let ratios = [
        (0.4, 0.98, 0.99),
        (0.1, 0.99, 0.998),
        (0.06, 0.99, 0.999),
        (0.005, 0.06, 0.75),
        (0.007, 0.062, 0.78),
        (0.008, 0.068, 0.81),
        (0.001, 0.05, 0.81),
        (0.0013, 0.058, 0.818),
        (0.0009, 0.068, 0.82),
    ];
    let points: Vec<DVec3> = ratios
        .iter()
        .map(|&(cr_num, fe3_num, fe2_num)| {
            prismview::composition::Ratios {
                cr_num,
                fe3_num,
                fe2_num,
            }
            .to_prism()
        })
        .collect();
    for domain in [Domain::PrincipalAxes, Domain::Base] {
        let opts = SampleSolidOptions {
            domain,
            ..Default::default()
        };
        closed_solid_around(&points, &opts);
    }
}
