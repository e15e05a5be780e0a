//! Pattern solids: watertight tessellation at a measured chordal error, normals across the
//! seam and at the poles, degree-1 reproduction, ray crossings and the inside test.

use std::f64::consts::TAU;

use glam::DVec3;
use prismview::solid::{PatternSolid, Surface, TriangleMesh};

const CENTRE: DVec3 = DVec3::new(0.5, 0.3, 0.5);

/// A smooth egg: rings of an ellipsoid, with cap rings in the pole planes so the poles are
/// tangent-plane continuous. Degree [p, q].
fn egg(p: usize, q: usize, around: usize) -> PatternSolid {
    let radii = DVec3::new(0.2, 0.12, 0.3);
    let zs = [-1.0, -1.0, -0.7, -0.2, 0.3, 0.8, 1.0, 1.0];
    let widths = [0.0, 0.5, 0.9, 1.1, 1.05, 0.8, 0.45, 0.0];
    let rings: Vec<Vec<DVec3>> = zs
        .iter()
        .zip(widths)
        .map(|(&z, w)| {
            if w == 0.0 {
                return vec![CENTRE + DVec3::new(0.0, 0.0, z * radii.z)];
            }
            (0..around)
                .map(|i| {
                    let a = TAU * i as f64 / around as f64;
                    CENTRE + DVec3::new(a.cos() * radii.x * w, a.sin() * radii.y * w, z * radii.z)
                })
                .collect()
        })
        .collect();
    PatternSolid::new([p, q], &rings).unwrap()
}

/// A degree-1 box [0.2, 0.6] × [0.1, 0.4] × [0.3, 0.9]: flat caps (the pole rings lie in the
/// end faces), planar sides, so the surface is exactly the box.
fn box_pattern() -> PatternSolid {
    let (lo, hi) = (DVec3::new(0.2, 0.1, 0.3), DVec3::new(0.6, 0.4, 0.9));
    let square = |z: f64| {
        vec![
            DVec3::new(lo.x, lo.y, z),
            DVec3::new(hi.x, lo.y, z),
            DVec3::new(hi.x, hi.y, z),
            DVec3::new(lo.x, hi.y, z),
        ]
    };
    let c = (lo + hi) * 0.5;
    let rings = vec![
        vec![DVec3::new(c.x, c.y, lo.z)],
        square(lo.z),
        square(hi.z),
        vec![DVec3::new(c.x, c.y, hi.z)],
    ];
    PatternSolid::new([1, 1], &rings).unwrap()
}

fn assert_closed(mesh: &TriangleMesh) -> f64 {
    let r = mesh.check().expect("closed, outward mesh");
    assert_eq!(r.euler_characteristic, 2);
    assert!(r.volume > 0.0);
    assert_eq!(mesh.normals.len(), mesh.positions.len());
    for n in &mesh.normals {
        assert!((n.length() - 1.0).abs() < 1e-9);
    }
    r.volume
}

#[test]
fn levels_are_watertight_and_meet_their_error() {
    for solid in [egg(3, 3, 8), egg(2, 3, 5), egg(5, 4, 9), egg(1, 1, 6)] {
        for e in [0.02, 0.005, 1e-3, 2.5e-4] {
            let t = solid.tessellate(e);
            assert!(t.chordal_error <= e, "{} > {e}", t.chordal_error);
            assert!(t.chordal_error > 0.0);
            assert_closed(&t.mesh);
        }
    }
}

#[test]
fn volume_converges_as_the_error_shrinks() {
    let solid = egg(3, 3, 8);
    let reference = solid.tessellate(1e-5).mesh.volume();
    let mut last = f64::INFINITY;
    let mut rows = Vec::new();
    for e in [0.01, 2.5e-3, 6.25e-4, 1.56e-4] {
        let t = solid.tessellate(e);
        let dv = (reference - t.mesh.volume()).abs();
        rows.push((e, t.mesh.triangles.len(), t.chordal_error, dv));
        assert!(dv < last, "volume error {dv} did not fall below {last}");
        // The volume error is bounded by the error times the area (< 1 here).
        assert!(dv <= t.chordal_error, "{dv} vs {}", t.chordal_error);
        last = dv;
    }
    for (e, tris, err, dv) in &rows {
        println!("asked {e:.2e}: {tris} triangles, measured {err:.3e}, |V - V_ref| {dv:.3e}");
    }
    // Least-squares slope of log |dV| against log(measured error): about 1 (both fall as
    // the square of the grid spacing).
    let xs: Vec<f64> = rows.iter().map(|r| r.2.ln()).collect();
    let ys: Vec<f64> = rows.iter().map(|r| r.3.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>();
    println!("observed rate: |dV| ~ error^{slope:.2}");
    assert!((0.8..1.3).contains(&slope), "rate {slope}");
}

#[test]
fn measured_error_bounds_the_distance_to_the_surface() {
    let solid = egg(3, 3, 7);
    let t = solid.tessellate(0.004);
    let m = &t.mesh;
    let mut worst: f64 = 0.0;
    for tri in &m.triangles {
        let [a, b, c] = tri.map(|k| m.positions[k as usize]);
        let n = (b - a).cross(c - a).normalize();
        for (x, y) in [
            (1, 1),
            (4, 1),
            (1, 4),
            (2, 2),
            (3, 1),
            (1, 3),
            (2, 1),
            (1, 2),
        ] {
            let p = a + (b - a) * (x as f64 / 6.0) + (c - a) * (y as f64 / 6.0);
            let o = p - n * 0.05;
            let d = solid
                .crossings(o, n)
                .iter()
                .map(|&(s, _)| (s - 0.05).abs())
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    println!(
        "lattice-measured {:.4e}, dense along normals {:.4e}",
        t.chordal_error, worst
    );
    assert!(
        worst <= t.chordal_error * 1.05,
        "{worst} > {}",
        t.chordal_error
    );
}

#[test]
fn seam_is_continuous() {
    for solid in [egg(3, 3, 8), egg(4, 2, 6)] {
        for k in 1..20 {
            let v = k as f64 / 20.0;
            let s = solid.surface();
            let (a, b) = (s.eval(1.0 - 1e-12, v), s.eval(0.0, v));
            assert!((a - b).length() < 1e-10);
            let (na, nb) = (solid.normal(1.0 - 1e-9, v), solid.normal(0.0, v));
            assert!(na.angle_between(nb) < 1e-6);
        }
    }
}

#[test]
fn normals_at_the_poles_are_the_limit() {
    let solid = egg(3, 3, 8);
    let t = solid.tessellate(1e-3);
    for (k, v0) in [(0usize, 0.0), (1, 1.0)] {
        let pole = solid.poles()[k];
        let vi = t.mesh.positions.iter().position(|p| *p == pole).unwrap();
        let n_pole = t.mesh.normals[vi];
        // The egg's caps are flat-tangent: the limit normal is ∓z.
        let expect = if k == 0 { -DVec3::Z } else { DVec3::Z };
        assert!(n_pole.angle_between(expect) < 1e-9);
        let mut last = f64::INFINITY;
        for eps in [1e-2, 1e-3, 1e-4, 1e-5] {
            let v = if k == 0 { v0 + eps } else { v0 - eps };
            let worst = (0..32)
                .map(|i| solid.normal(i as f64 / 32.0, v).angle_between(n_pole))
                .fold(0.0, f64::max);
            assert!(worst < last);
            last = worst;
        }
        assert!(
            last < 1e-3,
            "normal near the pole {last} rad from its limit"
        );
    }
}

#[test]
fn degree_one_reproduces_its_net() {
    let solid = egg(1, 1, 6);
    let s = solid.surface();
    let m = s.u_basis().count();
    let n = s.v_basis().count();
    for j in 0..n {
        for i in 0..m {
            let p = s.eval(i as f64 / m as f64, j as f64 / (n - 1) as f64);
            assert!((p - s.net()[j * m + i]).length() < 1e-15);
        }
    }
    // A degree-1 box is a polyhedron: its mesh has the box's volume exactly, whatever the
    // (parametric, hence conservative) measured error.
    let b = box_pattern();
    let t = b.tessellate(0.02);
    assert!((assert_closed(&t.mesh) - 0.4 * 0.3 * 0.6).abs() < 1e-14);
    for p in &t.mesh.positions {
        let on_face = [
            p.x - 0.2,
            0.6 - p.x,
            p.y - 0.1,
            0.4 - p.y,
            p.z - 0.3,
            0.9 - p.z,
        ]
        .iter()
        .any(|d| d.abs() < 1e-15);
        assert!(on_face, "{p}");
    }
}

fn box_crossings(o: DVec3, d: DVec3) -> Vec<(f64, bool)> {
    let (lo, hi) = (DVec3::new(0.2, 0.1, 0.3), DVec3::new(0.6, 0.4, 0.9));
    let t1 = (lo - o) / d;
    let t2 = (hi - o) / d;
    let near = t1.min(t2).max_element();
    let far = t1.max(t2).min_element();
    let mut out = Vec::new();
    if near < far {
        if near > 0.0 {
            out.push((near, true));
        }
        if far > 0.0 {
            out.push((far, false));
        }
    }
    out
}

/// A tiny deterministic generator for test rays.
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn crossings_of_a_box_are_exact() {
    let b = box_pattern();
    let mut s = 7u64;
    let mut hit = 0;
    for _ in 0..2000 {
        let o = DVec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) * 1.4 - 0.2;
        let d = DVec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) * 2.0 - 1.0;
        let got = b.crossings(o, d);
        let want = box_crossings(o, d);
        assert_eq!(got.len(), want.len(), "{o} {d}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g.0 - w.0).abs() * d.length() < 1e-9, "{g:?} vs {w:?}");
            assert_eq!(g.1, w.1);
        }
        hit += want.len();
        let inside =
            o.cmpgt(DVec3::new(0.2, 0.1, 0.3)).all() && o.cmplt(DVec3::new(0.6, 0.4, 0.9)).all();
        assert_eq!(b.contains(o), inside, "{o}");
    }
    println!("{hit} crossings");
    assert!(hit > 200);
}

/// On a smooth surface, exact crossings agree with the crossings of a fine mesh to within
/// its chordal error (over the cosine of the incidence), and lie on the surface.
#[test]
fn crossings_of_an_egg_agree_with_a_fine_mesh() {
    let solid = egg(3, 3, 8);
    let fine = solid.tessellate(2e-5);
    let m = &fine.mesh;
    let mut s = 11u64;
    let mut inside_count = 0;
    for _ in 0..100 {
        let o = CENTRE + (DVec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) - 0.5) * 0.3;
        let d = (DVec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) - 0.5).normalize();
        let exact = solid.crossings(o, d);
        let mut mesh_hits: Vec<f64> = m
            .triangles
            .iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|k| m.positions[k as usize]);
                let (e1, e2) = (b - a, c - a);
                let p = d.cross(e2);
                let det = e1.dot(p);
                let q = (o - a).cross(e1);
                let (u, v, tt) = ((o - a).dot(p) / det, d.dot(q) / det, e2.dot(q) / det);
                (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && tt > 0.0).then_some(tt)
            })
            .collect();
        mesh_hits.sort_by(f64::total_cmp);
        mesh_hits.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        assert_eq!(exact.len(), mesh_hits.len(), "{o} {d}");
        let inside = solid.contains(o);
        assert_eq!(exact.len() % 2 == 1, inside, "{o} {d}");
        inside_count += inside as usize;
        for (i, (e, h)) in exact.iter().zip(&mesh_hits).enumerate() {
            assert!((e.0 - h).abs() < 1e-4, "{e:?} vs {h}");
            // Alternating: leaving first from inside, entering first from outside.
            assert_eq!(e.1, (i % 2 == 1) == inside, "{exact:?}");
        }
    }
    assert!(inside_count > 50, "{inside_count}");
}

#[test]
fn bounds_contain_the_surface() {
    let solid = egg(3, 3, 8);
    let b = solid.bounds();
    let t = solid.tessellate(1e-4);
    for p in &t.mesh.positions {
        assert!(p.cmpge(b.min - 1e-12).all() && p.cmple(b.max + 1e-12).all());
    }
    let tb = t.mesh.bounds();
    assert!((tb.min - b.min).length() < 2e-3 && (tb.max - b.max).length() < 2e-3);
}

#[test]
fn flat_nets_are_rejected() {
    let flat: Vec<Vec<DVec3>> = (0..5)
        .map(|j| {
            let n = if j == 0 || j == 4 { 1 } else { 6 };
            (0..n)
                .map(|i| DVec3::new(i as f64 * 0.1, j as f64 * 0.1, 0.5))
                .collect()
        })
        .collect();
    assert!(matches!(
        PatternSolid::new([3, 3], &flat),
        Err(prismview::solid::pattern::PatternGeometryError::NoVolume { .. })
    ));
}

/// Vertex normals vary smoothly over the mesh: across the seam (shared by index) and around
/// the poles as elsewhere, the largest angle between the normals at an edge's ends shrinks
/// with the grid spacing.
#[test]
fn mesh_normals_are_continuous_everywhere() {
    let solid = egg(3, 3, 8);
    let mut last = f64::INFINITY;
    for e in [1e-3, 2.5e-4, 6.25e-5] {
        let m = solid.tessellate(e).mesh;
        let worst = m
            .triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| m.normals[a as usize].angle_between(m.normals[b as usize]))
            .fold(0.0, f64::max);
        println!("error {e:.2e}: largest normal jump along an edge {worst:.4} rad");
        assert!(worst < last * 0.75, "{worst} vs {last}");
        last = worst;
    }
    assert!(last < 0.05);
}

#[test]
fn cached_levels_meet_their_errors() {
    let levels = prismview::solid::TessellationLevels::new(std::sync::Arc::new(egg(3, 3, 8)));
    for k in [0, 3, 6].map(prismview::solid::Level::new) {
        let t = levels.get(k);
        assert!(t.chordal_error <= k.error());
        assert!(std::sync::Arc::ptr_eq(&t, &levels.get(k)), "cached");
    }
}
