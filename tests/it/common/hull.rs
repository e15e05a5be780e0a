//! Volume of the 3-D convex hull of points (incremental hull; fine for a few thousand points).

use glam::DVec3;

/// Volume of the convex hull of `points` (0 for fewer than four non-coplanar points).
pub fn convex_hull_volume(points: &[DVec3]) -> f64 {
    let n = points.len();
    if n < 4 {
        return 0.0;
    }
    // A starting tetrahedron from extreme points.
    let a = 0;
    let b = (0..n)
        .max_by(|&i, &j| {
            points[i]
                .distance(points[a])
                .total_cmp(&points[j].distance(points[a]))
        })
        .unwrap();
    let line = |i: usize| {
        (points[i] - points[a])
            .cross(points[b] - points[a])
            .length()
    };
    let c = (0..n).max_by(|&i, &j| line(i).total_cmp(&line(j))).unwrap();
    let plane = |i: usize| {
        (points[b] - points[a])
            .cross(points[c] - points[a])
            .dot(points[i] - points[a])
    };
    let d = (0..n)
        .max_by(|&i, &j| plane(i).abs().total_cmp(&plane(j).abs()))
        .unwrap();
    if plane(d).abs() < 1e-14 {
        return 0.0;
    }
    let mut faces: Vec<[usize; 3]> = if plane(d) < 0.0 {
        vec![[a, b, c], [a, d, b], [b, d, c], [c, d, a]]
    } else {
        vec![[a, c, b], [a, b, d], [b, c, d], [c, a, d]]
    };
    let above = |f: &[usize; 3], p: DVec3| {
        let [x, y, z] = f.map(|i| points[i]);
        (y - x).cross(z - x).dot(p - x) > 1e-15
    };
    for (p, &point) in points.iter().enumerate() {
        let visible: Vec<bool> = faces.iter().map(|f| above(f, point)).collect();
        if !visible.iter().any(|&v| v) {
            continue;
        }
        // Horizon: directed edges of visible faces whose reverse is not on a visible face.
        let mut edges = Vec::new();
        for (f, _) in faces.iter().zip(&visible).filter(|(_, &v)| v) {
            for k in 0..3 {
                edges.push((f[k], f[(k + 1) % 3]));
            }
        }
        let horizon: Vec<(usize, usize)> = edges
            .iter()
            .filter(|(x, y)| !edges.contains(&(*y, *x)))
            .copied()
            .collect();
        let mut kept: Vec<[usize; 3]> = faces
            .iter()
            .zip(&visible)
            .filter(|(_, &v)| !v)
            .map(|(f, _)| *f)
            .collect();
        kept.extend(horizon.into_iter().map(|(x, y)| [x, y, p]));
        faces = kept;
    }
    let o = points[a];
    faces
        .iter()
        .map(|f| {
            let [x, y, z] = f.map(|i| points[i] - o);
            x.dot(y.cross(z))
        })
        .sum::<f64>()
        / 6.0
}
