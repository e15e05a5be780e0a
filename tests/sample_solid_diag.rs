//! Diagnostics (temporary).
mod common;
use common::hull::convex_hull_volume;
use glam::{DVec2, DVec3};
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::samples::{SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;
use std::time::Instant;

fn demo() -> Vec<DVec3> {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-samples.csv");
    read_samples(std::path::Path::new(p), &ReadOptions::default())
        .unwrap()
        .rows
        .iter()
        .map(|r| r.prism)
        .collect()
}

fn diag(name: &str, points: &[DVec3], errs: &[f64]) {
    let t0 = Instant::now();
    let solid = SampleSolid::build(points, &SampleSolidOptions::default()).unwrap();
    let rep = solid.report().clone();
    println!("{name}: build {:?} report {:?}", t0.elapsed(), rep);
    let hull = convex_hull_volume(points);
    let f = solid.frame();
    let us: Vec<(DVec2, f64)> = points.iter().map(|p| f.to_domain(*p)).collect();
    let (mut lo, mut hi) = (DVec2::splat(1e9), DVec2::splat(-1e9));
    for (u, _) in &us {
        lo = lo.min(*u);
        hi = hi.max(*u);
    }
    lo -= DVec2::splat(0.15);
    hi += DVec2::splat(0.15);
    println!("  map lo {lo} hi {hi}");
    {
        // tightness: max and mean distance from W>0 points on a fine grid to the nearest sample, in h
        let h = rep.spacing;
        let n = 300;
        let (mut worst, mut far, mut pos) = (0.0f64, 0usize, 0usize);
        for j in 0..n {
            for i in 0..n {
                let u = lo
                    + (hi - lo)
                        * DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let (_, w) = solid.centre_and_width(u);
                if w > 0.0 {
                    pos += 1;
                    let d = us
                        .iter()
                        .map(|(v, _)| v.distance(u))
                        .fold(f64::INFINITY, f64::min)
                        / h;
                    worst = worst.max(d);
                    if d > 1.0 {
                        far += 1;
                    }
                }
            }
        }
        println!("  W>0 area points {pos}, farther than h from samples {far} ({:.3}), worst {worst:.2} h", far as f64 / pos as f64);
    }
    for &e in errs {
        let t1 = Instant::now();
        let t = solid.tessellate(e);
        let el = t1.elapsed();
        let r = t.mesh.check().unwrap();
        println!(
            "  e {e:e}: {:?} {} tris err {:.2e} vol/hull {:.3}",
            el,
            r.triangles,
            t.chordal_error,
            r.volume / hull
        );
        // histogram by sqrt(W)/delta at centroid, by domain size
        let mut hw = [0usize; 8];
        let mut hs = [0usize; 10];
        let (nx, ny) = (120usize, 50usize);
        let mut dens = vec![0usize; nx * ny];
        for tri in &t.mesh.triangles {
            let p: Vec<(DVec2, f64)> = tri
                .iter()
                .map(|&i| f.to_domain(t.mesh.positions[i as usize]))
                .collect();
            let c = (p[0].0 + p[1].0 + p[2].0) / 3.0;
            let (_, w) = solid.centre_and_width(c);
            let k = if w <= 0.0 {
                0
            } else {
                (1 + (w.sqrt() / 0.01 * 2.0) as usize).min(7)
            };
            hw[k] += 1;
            let l = (p[0].0 - p[1].0)
                .length()
                .max((p[1].0 - p[2].0).length())
                .max((p[0].0 - p[2].0).length());
            let k = ((-(l.log2())) as usize).min(9);
            hs[k] += 1;
            let q = (c - lo) / (hi - lo);
            let (i, j) = ((q.x * nx as f64) as usize, (q.y * ny as f64) as usize);
            if i < nx && j < ny {
                dens[j * nx + i] += 1;
            }
        }
        println!("  by sqrtW/(δ/2) [<=0,0-1,1-2,..]: {hw:?}");
        println!("  by longest domain edge 2^-k: {hs:?}");
        if std::env::var("PV_MAP").is_ok() && e == errs[0] {
            for j in (0..ny).rev() {
                let mut line = String::new();
                for i in 0..nx {
                    let u = lo
                        + (hi - lo)
                            * DVec2::new(
                                (i as f64 + 0.5) / nx as f64,
                                (j as f64 + 0.5) / ny as f64,
                            );
                    let cell = (hi - lo) / DVec2::new(nx as f64, ny as f64);
                    let has = us
                        .iter()
                        .any(|(v, _)| ((*v - u) / cell).abs().max_element() <= 0.5);
                    let (_, w) = solid.centre_and_width(u);
                    let d = dens[j * nx + i];
                    line.push(if has {
                        'o'
                    } else if w > 0.0 {
                        if d > 50 {
                            '@'
                        } else if d > 10 {
                            '#'
                        } else {
                            '+'
                        }
                    } else {
                        '.'
                    });
                }
                println!("  {line}");
            }
        }
    }
}

#[test]
fn demo_diag() {
    let errs: Vec<f64> = std::env::var("PV_ERRS")
        .unwrap_or("1e-2".into())
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    diag("demo", &demo(), &errs);
    if std::env::var("PV_REAL").is_ok() {
        if let Some(p) = common::real::schoneveld_points() {
            diag("real", &p, &errs);
        }
    }
}
