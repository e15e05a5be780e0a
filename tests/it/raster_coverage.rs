//! Scan-conversion hard cases (DESIGN.md §13): exact coverage counts and winding balance.
//!
//! Orthographic cameras looking down −z put pixel centre (i + ½, j + ½) at world
//! (i + ½, H − j − ½), so meshes with vertices at half-integers put edges and vertices exactly
//! on pixel centres.

use glam::DVec3;
use prismview::render::raster::{scan, MeshRef};
use prismview::render::{segments, thickness_image};
use prismview::scene::{Camera, Projection};
use prismview::solid::shapes::{cuboid, icosphere};
use prismview::solid::TriangleMesh;

/// An orthographic camera over [0, w] × [0, h] looking down −z.
fn top_view(w: u32, h: u32) -> Camera {
    Camera {
        eye: DVec3::new(w as f64 / 2.0, h as f64 / 2.0, 50.0),
        target: DVec3::new(w as f64 / 2.0, h as f64 / 2.0, 0.0),
        up: DVec3::Y,
        fov_y_deg: 35.0,
        width: w,
        height: h,
        projection: Projection::Orthographic,
        ortho_height: h as f64,
    }
}

/// Entering and leaving fragments at each pixel.
fn counts(meshes: &[&TriangleMesh], cam: &Camera) -> Vec<(u32, u32)> {
    let refs = MeshRef::numbered(meshes);
    let s = scan(&refs, cam);
    let mut out = Vec::new();
    for y in 0..cam.height {
        for x in 0..cam.width {
            let f = s.lists.at(x, y);
            let e = f.iter().filter(|f| f.entering()).count() as u32;
            out.push((e, f.len() as u32 - e));
        }
    }
    out
}

/// A double cone around the z axis at (cx, cy): a ring of `ring` (xy) points at z = 0, apexes at
/// z = ±1 over the centre. Closed and outward when the ring is counter-clockwise.
fn bipyramid(c: (f64, f64), ring: &[(f64, f64)]) -> TriangleMesh {
    let n = ring.len() as u32;
    let mut positions: Vec<DVec3> = ring.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)).collect();
    positions.push(DVec3::new(c.0, c.1, 1.0));
    positions.push(DVec3::new(c.0, c.1, -1.0));
    let mut triangles = Vec::new();
    for k in 0..n {
        let j = (k + 1) % n;
        triangles.push([k, j, n]);
        triangles.push([j, k, n + 1]);
    }
    let m = TriangleMesh {
        positions,
        normals: vec![],
        triangles,
    };
    m.check().expect("bipyramid is closed");
    m
}

/// Whether the centre (px, py) is strictly inside the convex counter-clockwise polygon.
fn strictly_inside(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
    (0..poly.len()).all(|k| {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0) > 0.0
    })
}

/// Every pixel balanced (one entry per exit, at most one of each) and every centre strictly
/// inside `poly` covered exactly once each way.
fn assert_exact_cover(m: &TriangleMesh, poly: &[(f64, f64)], w: u32, h: u32) {
    let cam = top_view(w, h);
    let c = counts(&[m], &cam);
    for j in 0..h {
        for i in 0..w {
            let (e, l) = c[(j * w + i) as usize];
            assert!(e == l && e <= 1, "pixel {i},{j}: {e} in, {l} out");
            let centre = (i as f64 + 0.5, h as f64 - j as f64 - 0.5);
            if strictly_inside(poly, centre) {
                assert_eq!((e, l), (1, 1), "pixel {i},{j} inside");
            }
        }
    }
}

#[test]
fn shared_edges_through_centres_horizontal_vertical_diagonal() {
    // A box on centres: its top and bottom squares are split along a diagonal through centres;
    // their sides are horizontal and vertical lines of centres.
    let m = cuboid(DVec3::new(1.5, 1.5, -1.0), DVec3::new(6.5, 5.5, 1.0));
    let sq = [(1.5, 1.5), (6.5, 1.5), (6.5, 5.5), (1.5, 5.5)];
    assert_exact_cover(&m, &sq, 8, 7);
}

#[test]
fn fans_with_vertices_on_centres() {
    // Eight ring vertices on centres: apex edges run horizontally, vertically and diagonally
    // through centres, and the apex itself is a centre shared by eight triangles.
    let ring = [
        (1.5, 1.5),
        (4.5, 1.5),
        (7.5, 1.5),
        (7.5, 4.5),
        (7.5, 7.5),
        (4.5, 7.5),
        (1.5, 7.5),
        (1.5, 4.5),
    ];
    let m = bipyramid((4.5, 4.5), &ring);
    let sq = [(1.5, 1.5), (7.5, 1.5), (7.5, 7.5), (1.5, 7.5)];
    assert_exact_cover(&m, &sq, 9, 9);
    // An odd, irregular fan with the apex off-centre of the ring but on a pixel centre.
    let ring = [(2.5, 0.5), (8.5, 2.5), (6.5, 8.5), (1.5, 7.5), (0.5, 3.5)];
    assert_exact_cover(&bipyramid((3.5, 4.5), &ring), &ring, 10, 10);
}

#[test]
fn silhouettes_and_slivers() {
    // A sliver thinner than a sub-pixel step in x, and a needle through centres.
    let ring = [(2.5, 1.5), (2.5 + 1e-4, 1.5), (2.5 + 1e-4, 6.5), (2.5, 6.5)];
    let c = counts(&[&bipyramid((2.5, 4.0), &ring)], &top_view(6, 8));
    assert!(c.iter().all(|&(e, l)| e == l && e <= 1));
    let ring = [(0.5, 0.5), (5.5, 6.5), (5.5, 6.5 + 1.0 / 512.0)];
    let c = counts(&[&bipyramid((3.0, 3.6), &ring)], &top_view(6, 8));
    assert!(c.iter().all(|&(e, l)| e == l && e <= 1));
}

/// Faces two solids share, triangulated the same way (same vertices, same diagonals), give
/// bit-identical fragments, so the solids meet without overlap or gap. (Coincident faces
/// triangulated differently are snapped differently and may overlap by a rounding sliver.)
#[test]
fn coincident_faces_of_two_solids_give_no_overlap() {
    let a = cuboid(DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 1.0));
    let b = cuboid(DVec3::new(1.0, 0.0, 0.0), DVec3::new(2.0, 1.0, 1.0));
    let c = cuboid(DVec3::new(0.0, 0.0, 1.0), DVec3::new(1.0, 1.0, 1.6));
    for eye in [
        DVec3::new(-2.0, 0.3, 0.4),
        DVec3::new(5.0, -3.0, 2.0),
        DVec3::new(1.0, 4.0, 0.5),
        DVec3::new(3.5, 0.5, 0.5),
    ] {
        let cam = Camera {
            eye,
            target: DVec3::new(1.0, 0.8, 0.5),
            up: DVec3::Z,
            fov_y_deg: 50.0,
            width: 61,
            height: 47,
            projection: Projection::Perspective,
            ortho_height: 1.0,
        };
        let (t, stats) = thickness_image(&[&a, &b, &c], &cam);
        assert_eq!(stats.unbalanced_pixels, 0);
        assert!(
            t.chunks(4).all(|p| p[3] == 0.0),
            "overlap where faces coincide"
        );
        assert!(
            t.chunks(4)
                .filter(|p| p[0] > 0.0 && (p[1] > 0.0 || p[2] > 0.0))
                .count()
                > 0
        );
    }
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    fn dir(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            if v.length() > 0.1 && v.length() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// A star-shaped closed mesh: an icosphere with each vertex at a random radius.
fn random_star(rng: &mut Rng, centre: DVec3) -> TriangleMesh {
    let mut m = icosphere(1, DVec3::ZERO, 1.0);
    for p in &mut m.positions {
        *p = centre + *p * rng.range(0.4, 1.5);
    }
    m.normals.clear();
    m
}

/// A box whose faces are grids of quads with random diagonals, vertices on the lattice `step`.
fn random_grid_box(rng: &mut Rng, n: [u32; 3], step: f64, origin: DVec3) -> TriangleMesh {
    let mut index = std::collections::HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |p: [u32; 3]| -> u32 {
        *index.entry(p).or_insert_with(|| {
            positions.push(origin + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * step);
            positions.len() as u32 - 1
        })
    };
    let mut triangles = Vec::new();
    // For each axis, the two faces; (u, v) span the face so that u × v points along +axis.
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0, n[axis]] {
            for i in 0..n[u] {
                for j in 0..n[v] {
                    let at = |di: u32, dj: u32| {
                        let mut p = [0; 3];
                        p[axis] = side;
                        p[u] = i + di;
                        p[v] = j + dj;
                        p
                    };
                    let q = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)].map(&mut vertex);
                    let mut tris = if rng.next() & 1 == 0 {
                        [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                    } else {
                        [[q[0], q[1], q[3]], [q[1], q[2], q[3]]]
                    };
                    if side == 0 {
                        tris.iter_mut().for_each(|t| t.swap(1, 2));
                    }
                    triangles.extend(tris);
                }
            }
        }
    }
    let m = TriangleMesh {
        positions,
        normals: vec![],
        triangles,
    };
    m.check().expect("grid box is closed");
    m
}

fn random_camera(rng: &mut Rng, target: DVec3, reach: f64) -> Camera {
    let ortho = rng.unit() < 0.25;
    // Some eyes inside the solid, some far away.
    let eye = target + rng.dir() * rng.range(0.05, 4.0) * reach;
    let mut up = rng.dir();
    if up.cross(target - eye).length() < 1e-3 {
        up = DVec3::Z;
    }
    Camera {
        eye,
        target: target + rng.dir() * rng.range(0.0, 0.5) * reach,
        up,
        fov_y_deg: rng.range(15.0, 120.0),
        width: 1 + (rng.next() % 20) as u32,
        height: 1 + (rng.next() % 20) as u32,
        projection: if ortho {
            Projection::Orthographic
        } else {
            Projection::Perspective
        },
        ortho_height: rng.range(0.5, 4.0) * reach,
    }
}

#[test]
fn ten_thousand_random_closed_meshes_and_cameras_balance() {
    let mut rng = Rng(2024);
    let mut pixels = 0u64;
    let mut covered = 0u64;
    for case in 0..10_000 {
        let centre = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let meshes = if case % 3 == 2 {
            // Lattice boxes seen straight down an axis put vertices and edges on centres.
            vec![random_grid_box(&mut rng, [3, 2, 4], 0.5, centre)]
        } else {
            let second = centre + rng.dir() * 0.7;
            vec![random_star(&mut rng, centre), random_star(&mut rng, second)]
        };
        let mut cam = random_camera(&mut rng, centre, 1.5);
        if case % 3 == 2 && case % 2 == 0 {
            // Straight down z, with pixel centres on the lattice's half steps.
            cam = Camera {
                eye: centre + DVec3::new(0.75, 0.5, 10.0),
                target: centre + DVec3::new(0.75, 0.5, 0.0),
                up: DVec3::Y,
                width: 6,
                height: 4,
                projection: Projection::Orthographic,
                ortho_height: 2.0,
                ..cam
            };
        }
        cam.validate().expect("valid camera");
        let refs: Vec<&TriangleMesh> = meshes.iter().collect();
        let (iv, stats) = segments(&refs, &cam, None);
        assert_eq!(stats.unbalanced_pixels, 0, "case {case}: {cam:?}");
        assert_eq!(stats.nan_pixels, 0, "case {case}");
        pixels += (cam.width * cam.height) as u64;
        covered += iv.all().len() as u64;
    }
    // The cases are not vacuous: most pixels see a solid.
    assert!(
        covered * 2 > pixels,
        "{covered} intervals over {pixels} pixels"
    );
}
