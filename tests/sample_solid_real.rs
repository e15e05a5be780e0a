//! The sample solid of the Norilsk–Talnakh spinels (Schoneveld et al. 2020).

mod common;

use common::real::schoneveld_points;
use prismview::solid::samples::{SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;

#[test]
fn schoneveld_gives_a_closed_tight_solid() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    let t = std::time::Instant::now();
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    println!("build {:?}: {:#?}", t.elapsed(), solid.report());
    let t = std::time::Instant::now();
    let tess = solid.tessellate(2e-2);
    println!("tessellate {:?} error {}", t.elapsed(), tess.chordal_error);
    let r = tess.mesh.check().unwrap();
    println!("{r:?}");
    let inside = points.iter().filter(|p| solid.contains(**p)).count();
    println!("inside {inside} of {}", points.len());
}

#[test]
fn debug_knots() {
    use prismview::solid::samples::{Domain, DomainFrame};
    use prismview::spline::dms::*;
    use prismview::spline::knots::*;
    use prismview::spline::placement::*;
    let Some(points) = schoneveld_points() else {
        return;
    };
    let frame = DomainFrame::new(&points, Domain::PrincipalAxes);
    let us: Vec<_> = points.iter().map(|p| frame.to_domain(*p).0).collect();
    let (knots, h) = thin_to_cap(&us, 0.05, 400);
    let mut v = knots.clone();
    v.extend(ghost_ring(&knots, 2.0 * h, 2.0 * h, 0.0));
    v.extend(ghost_ring(&knots, 5.0 * h, 3.5 * h, 0.5));
    let t = delaunay(&v).unwrap();
    let c = KnotClouds::golden(&v, &t, 2);
    println!(
        "knots {} h {h} verts {} tris {}",
        knots.len(),
        v.len(),
        t.len()
    );
    println!("v80 {:?} cloud {:?}", v[80], c.cloud(80));
    for tri in &t {
        if tri.contains(&80) {
            println!("{tri:?} {:?}", tri.map(|i| v[i as usize]));
        }
    }
}

#[test]
fn debug_levels() {
    let Some(points) = schoneveld_points() else {
        return;
    };
    let solid = SampleSolid::build(&points, &SampleSolidOptions::default()).unwrap();
    for e in [0.02, 0.005] {
        let t = std::time::Instant::now();
        let tess = solid.tessellate(e);
        let r = tess.mesh.check().unwrap();
        let hull = common::hull::convex_hull_volume(&points);
        println!("hull {hull:.5} ratio {:.3}", r.volume / hull);
        println!(
            "req {e} got {:.2e} tris {} chi {} vol {:.5} in {:?}",
            tess.chordal_error,
            r.triangles,
            r.euler_characteristic,
            r.volume,
            t.elapsed()
        );
    }
}
