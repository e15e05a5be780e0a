//! Sample solids that hug real data (issue 20, DESIGN.md §4 "Reach, empty pieces, the prism",
//! "One plane per cluster"): on every real set and both domains, at default options, the
//! samples are inside, every piece holds a sample or lies within the reach of one, and at
//! most 5 % of the volume is farther than the reach from every sample — each checked against
//! the exported mesh (exact winding numbers, brute-force distances), not the implicit test or
//! the quadrature being tested, which are compared with it.

use crate::common::real::{real_data_dir, real_sample_sets};
use crate::common::Rng;
use glam::DVec3;
use prismview::analysis::{winding_number, TriangleBvh};
use prismview::composition::prism::PRISM;
use prismview::composition::{read_samples_str, ReadOptions};
use prismview::solid::clip::{clip_mesh, ConvexPolyhedron};
use prismview::solid::samples::{Domain, SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;

fn nearest(points: &[DVec3], p: DVec3) -> f64 {
    points
        .iter()
        .map(|q| q.distance(p))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn real_sets_are_hugged_on_both_domains() {
    let Some(dir) = real_data_dir() else {
        return;
    };
    let mut rng = Rng(20);
    for (name, text) in real_sample_sets(&dir) {
        let table = read_samples_str(&name, &text, &ReadOptions::default()).expect("samples");
        let points: Vec<DVec3> = table.rows.iter().map(|r| r.prism).collect();
        for domain in [Domain::PrincipalAxes, Domain::Base] {
            let opts = SampleSolidOptions {
                domain,
                ..Default::default()
            };
            let solid = SampleSolid::build(&points, &opts).expect("a solid");
            let report = solid.report().clone();
            let reach = report.reach;
            assert!((0.02..=0.05).contains(&reach), "{name}: reach {reach}");
            let tess = solid.tessellate(2e-3);
            tess.mesh.check().expect("closed, outward, watertight");
            let bvh = TriangleBvh::new(&tess.mesh);
            let in_mesh = |p: DVec3| winding_number(&bvh, p).is_none_or(|w| w > 0);

            // Samples inside, by the mesh's winding number and by the implicit test.
            let by_mesh = points.iter().filter(|p| in_mesh(**p)).count();
            let by_implicit = points.iter().filter(|p| solid.contains(**p)).count();
            let share = by_mesh as f64 / points.len() as f64;
            assert!(
                share >= 0.99,
                "{name} {domain:?}: {by_mesh} of {} inside the mesh",
                points.len()
            );
            assert!(by_implicit as f64 >= 0.99 * points.len() as f64);
            // And strictly inside the clipped, capped mesh that is drawn and exported: a
            // sample on a face of the prism (Fe³⁺ = 0) must not lie on the cut, where a ray
            // parity test (Embree's, say) may go either way.
            let clipped = clip_mesh(&tess.mesh, &ConvexPolyhedron::clip_region());
            let clipped_bvh = TriangleBvh::new(&clipped);
            let strictly = points
                .iter()
                .filter(|p| winding_number(&clipped_bvh, **p).is_some_and(|w| w > 0))
                .count();
            assert!(
                strictly as f64 >= 0.99 * points.len() as f64,
                "{name} {domain:?}: {strictly} of {} strictly inside the clipped mesh",
                points.len()
            );

            // No empty piece: each mesh component holds a sample or comes within R of one.
            let pieces = tess.mesh.components();
            for piece in &pieces {
                let near = piece
                    .positions
                    .iter()
                    .map(|&v| nearest(&points, v))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    near <= reach,
                    "{name} {domain:?}: a piece {near} from every sample"
                );
            }

            // Far share by brute force: random points of the mesh's box inside the mesh and
            // the prism, against the fibre quadrature's clipped figure.
            let b = tess.mesh.bounds();
            let (mut inside, mut far, mut tries, mut outside_prism, mut in_any) = (0, 0, 0, 0, 0);
            while inside < 3000 && tries < 3_000_000 {
                tries += 1;
                let p = b.min + (b.max - b.min) * DVec3::new(rng.next(), rng.next(), rng.next());
                if !in_mesh(p) {
                    continue;
                }
                in_any += 1;
                if !PRISM.contains(p, 0.0) {
                    outside_prism += 1;
                    continue;
                }
                inside += 1;
                far += usize::from(nearest(&points, p) > reach);
            }
            let brute = far as f64 / inside as f64;
            let error = (brute * (1.0 - brute) / inside as f64).sqrt();
            let f = solid.figures(Some(&ConvexPolyhedron::prism()));
            println!(
                "{name} {domain:?}: R {reach:.4}, {} clusters, {} pieces ({} in the mesh, {} \
                 dropped), inside {share:.4} (implicit {by_implicit}), far {:.4} ± {:.4} \
                 (brute force {brute:.4} ± {error:.4}), outside the prism before clipping \
                 {:.4} (brute force {:.4}), volume {:.3e}",
                report.clusters,
                f.components,
                pieces.len(),
                f.dropped_pieces,
                f.clipped_far_share.value,
                f.clipped_far_share.error,
                f.clipped_share.value,
                outside_prism as f64 / in_any as f64,
                f.volume.value,
            );
            assert!(brute <= 0.05, "{name} {domain:?}: far share {brute}");
            assert!(f.clipped_far_share.value <= 0.05);
            // The quadrature agrees with the brute force within their errors.
            assert!(
                (f.clipped_far_share.value - brute).abs()
                    <= 4.0 * error + f.clipped_far_share.error + 0.005,
                "{name} {domain:?}: quadrature {} against brute force {brute}",
                f.clipped_far_share.value
            );
            // The quadrature's volume against the mesh's, which is within the chordal error
            // of the exact surface: they differ by at most its area times that error.
            let mesh_volume = tess.mesh.check().expect("closed").volume;
            let area: f64 = tess
                .mesh
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| tess.mesh.positions[i as usize]);
                    0.5 * (b - a).cross(c - a).length()
                })
                .sum();
            assert!(
                (f.volume.value - mesh_volume).abs()
                    <= area * tess.chordal_error + f.volume.error + 0.01 * f.volume.value,
                "{name} {domain:?}: volume {} by quadrature, {mesh_volume} by the mesh",
                f.volume.value
            );
            assert_eq!(f.samples_per_component.len(), f.components);
            assert!(f.inside >= 0.99);
        }
    }
}

/// Three identical rows make the same solid as one (issue 24, row 4): duplicates never
/// shrink a solid.
#[test]
fn duplicates_never_shrink_a_solid() {
    let p = DVec3::new(0.45, 0.3, 0.6);
    let one = SampleSolid::build(&[p], &SampleSolidOptions::default()).expect("a solid");
    let three = SampleSolid::build(&[p; 3], &SampleSolidOptions::default()).expect("a solid");
    let volume = |s: &SampleSolid| s.tessellate(1e-3).mesh.check().expect("closed").volume;
    let (v1, v3) = (volume(&one), volume(&three));
    println!("one row {v1:e}, three identical rows {v3:e}");
    assert!(v1 > 1e-7, "one row gives a blob: {v1:e}");
    assert!(v3 >= v1, "{v3:e} < {v1:e}");
    assert_eq!(three.report().distinct, 1);
    assert!(three.contains(p));
    // In a set, repeating a row changes nothing either.
    let mut rng = Rng(24);
    let set: Vec<DVec3> = (0..40)
        .map(|_| {
            DVec3::new(
                rng.range(0.3, 0.5),
                rng.range(0.2, 0.3),
                rng.range(0.4, 0.6),
            )
        })
        .collect();
    let mut repeated = set.clone();
    repeated.extend_from_slice(&set[..10]);
    let a = SampleSolid::build(&set, &SampleSolidOptions::default()).expect("a solid");
    let b = SampleSolid::build(&repeated, &SampleSolidOptions::default()).expect("a solid");
    assert!(volume(&b) >= volume(&a));
}

/// An isolated sample gets its own blob, within the reach, however far the others are.
#[test]
fn an_isolated_sample_gets_its_own_blob() {
    let mut rng = Rng(7);
    let mut points: Vec<DVec3> = (0..60)
        .map(|_| {
            DVec3::new(
                rng.range(0.4, 0.6),
                rng.range(0.2, 0.3),
                rng.range(0.5, 0.6),
            )
        })
        .collect();
    let lone = DVec3::new(0.2, 0.1, 0.2);
    points.push(lone);
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).expect("a solid");
    let reach = solid.report().reach;
    assert!(solid.report().clusters >= 2);
    assert!(solid.contains(lone));
    let mesh = solid.tessellate(1e-3).mesh;
    let blob: Vec<DVec3> = mesh
        .positions
        .iter()
        .copied()
        .filter(|v| v.distance(lone) < 0.15)
        .collect();
    assert!(!blob.is_empty());
    let extent = blob.iter().map(|v| v.distance(lone)).fold(0.0, f64::max);
    println!("the lone sample's blob reaches {extent:.4} (R {reach:.4})");
    assert!(extent <= reach, "{extent} > {reach}");
    assert!(extent >= 0.1 * reach, "a blob, not a sliver: {extent}");
}
