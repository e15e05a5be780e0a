//! The exact reference engine against analytic answers: chords of exact spheres (two that
//! overlap, and a camera inside one), a degree-1 pattern whose surface is a known convex
//! polyhedron (Newton on S(u, v)), the same polyhedron as a mesh (exact ray–triangle tests),
//! and the sample solid's crossings bracketed by its implicit function.

use std::sync::Arc;

use crate::common::analytic::{in_prism, near_of, Sphere};
use glam::DVec3;
use prismview::analysis::reference::{reference_thickness, ReferenceSource};
use prismview::composition::prism::PRISM;
use prismview::render::pipeline::StretchSource;
use prismview::render::resolve::sweep::RaySink;
use prismview::scene::{load, Camera, OrbitView, Scene, SceneSolid, SceneSource};
use prismview::solid::samples::SampleSolid;
use prismview::solid::SolidKind;
use prismview::solid::{MeshSolid, PatternSolid, Surface, TriangleMesh};

/// The accuracy the reference promises, prism units.
const EXACT: f64 = 1e-9;

/// Per pixel: the f64 length inside each solid and inside two or more.
struct Lengths {
    lengths: Vec<f64>,
}

impl RaySink for Lengths {
    type Value = f64;
    fn begin(&mut self, _: u32, _: u32) {
        self.lengths.iter_mut().for_each(|l| *l = 0.0);
    }
    fn segment(&mut self, start: f64, end: f64, inside: &[u32]) {
        for &s in inside {
            self.lengths[s as usize] += end - start;
        }
        if inside.len() >= 2 {
            *self.lengths.last_mut().unwrap() += end - start;
        }
    }
    fn finish(&mut self, out: &mut [f64]) {
        out.copy_from_slice(&self.lengths);
    }
}

/// The reference's f64 lengths, (row, column, channel) with `solids + 1` channels.
fn exact_lengths(scene: &Scene, camera: &Camera) -> Vec<f64> {
    let n = scene.solids.len() + 1;
    let mut out = vec![0.0; (camera.width * camera.height) as usize * n];
    let source = ReferenceSource::new(scene, camera);
    let (_, counts) = source.drive(&mut out, n, |_, _| Lengths {
        lengths: vec![0.0; n],
    });
    assert_eq!((counts.unbalanced, counts.nan), (0, 0));
    out
}

fn scene_of(surfaces: Vec<Arc<dyn Surface>>) -> Scene {
    Scene {
        solids: surfaces
            .into_iter()
            .enumerate()
            .map(|(k, s)| SceneSolid::new(format!("solid {k}"), SolidKind::Mesh, s))
            .collect(),
        samples: vec![],
        ..Scene::default()
    }
}

/// The stretch of the ray inside a sphere, from the analytic chord.
fn sphere_interval(s: &Sphere, o: DVec3, d: DVec3, near: f64) -> Option<(f64, f64)> {
    let mid = (s.centre - o).dot(d);
    let off2 = (s.centre - o).length_squared() - mid * mid;
    let half2 = s.radius * s.radius - off2;
    if half2 <= 0.0 {
        return None;
    }
    let half = half2.sqrt();
    let (a, b) = ((mid - half).max(near), mid + half);
    (b > a).then_some((a, b))
}

fn length(i: Option<(f64, f64)>) -> f64 {
    i.map_or(0.0, |(a, b)| b - a)
}

fn overlap(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> f64 {
    match (a, b) {
        (Some(a), Some(b)) => (a.1.min(b.1) - a.0.max(b.0)).max(0.0),
        _ => 0.0,
    }
}

/// Checks every pixel of `camera` against the analytic chords of `spheres`, whole and clipped
/// to the prism (the scene's default); returns the number of pixels that see two of them
/// whole and clipped.
fn check_spheres(spheres: &[Sphere; 2], camera: &Camera) -> [usize; 2] {
    [false, true].map(|clipped| {
        let mut scene = scene_of(
            spheres
                .iter()
                .map(|s| Arc::new(*s) as Arc<dyn Surface>)
                .collect(),
        );
        if !clipped {
            scene.clip = None;
        }
        check_sphere_scene(&scene, spheres, camera, clipped)
    })
}

fn check_sphere_scene(
    scene: &Scene,
    spheres: &[Sphere; 2],
    camera: &Camera,
    clipped: bool,
) -> usize {
    let got = exact_lengths(scene, camera);
    let mut both = 0;
    for y in 0..camera.height {
        for x in 0..camera.width {
            let (o, d) = camera.pixel_ray(f64::from(x), f64::from(y));
            let near = near_of(camera, d);
            let [a, b] = spheres.map(|s| {
                let whole = sphere_interval(&s, o, d, near);
                if clipped {
                    in_prism(whole, o, d)
                } else {
                    whole
                }
            });
            let want = [length(a), length(b), overlap(a, b)];
            let p = (y * camera.width + x) as usize * 3;
            for k in 0..3 {
                let err = (got[p + k] - want[k]).abs();
                assert!(
                    err <= EXACT,
                    "pixel ({x}, {y}) channel {k}, clipped {clipped}: {} against {} ({err:e})",
                    got[p + k],
                    want[k]
                );
            }
            both += usize::from(want[2] > 0.0);
        }
    }
    both
}

#[test]
fn two_overlapping_spheres_match_their_chords() {
    let spheres = [
        Sphere {
            centre: DVec3::new(0.45, 0.3, 0.5),
            radius: 0.25,
        },
        Sphere {
            centre: DVec3::new(0.6, 0.35, 0.55),
            radius: 0.2,
        },
    ];
    for orthographic in [false, true] {
        let camera = OrbitView {
            yaw_deg: 40.0,
            pitch_deg: 25.0,
            zoom: 1.4,
            orthographic,
            ..OrbitView::default()
        }
        .camera(96, 64);
        let both = check_spheres(&spheres, &camera);
        assert!(
            both[0] > 150 && both[1] > 150,
            "only {both:?} pixels see the overlap"
        );
    }
}

#[test]
fn a_camera_inside_a_sphere_counts_from_the_near_plane() {
    let outer = Sphere {
        centre: DVec3::new(0.5, 0.3, 0.5),
        radius: 3.5,
    };
    let inner = Sphere {
        centre: DVec3::new(0.5, 0.3, 0.5),
        radius: 0.45,
    };
    let camera = OrbitView::default().camera(48, 32);
    assert!(outer.contains(camera.eye));
    // Outside the prism: clipped, the outer sphere counts only inside it.
    assert!(!PRISM.contains(camera.eye, 0.0));
    let both = check_spheres(&[outer, inner], &camera);
    assert!(both[0] > 100 && both[1] > 100, "{both:?}");
}

/// A lat-long polyhedron inscribed in a sphere: its rings (poles first and last) and its faces
/// as outward planes (normal, offset) and triangles.
struct Polyhedron {
    rings: Vec<Vec<DVec3>>,
    planes: Vec<(DVec3, f64)>,
    mesh: TriangleMesh,
}

fn polyhedron(centre: DVec3, radius: f64, around: usize, bands: usize) -> Polyhedron {
    let point = |j: usize, i: usize| {
        let lat = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * j as f64 / bands as f64;
        let lon = std::f64::consts::TAU * (i as f64 + 0.3) / around as f64;
        centre + radius * DVec3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin())
    };
    let mut rings = vec![vec![point(0, 0)]];
    rings.extend((1..bands).map(|j| (0..around).map(|i| point(j, i)).collect::<Vec<_>>()));
    rings.push(vec![point(bands, 0)]);
    let mut positions = vec![];
    let mut triangles = vec![];
    let mut planes = vec![];
    let mut add = |tri: [DVec3; 3]| {
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        // Outward: away from the centre.
        let tri = if n.dot(tri[0] - centre) < 0.0 {
            [tri[0], tri[2], tri[1]]
        } else {
            tri
        };
        let k = positions.len() as u32;
        positions.extend_from_slice(&tri);
        triangles.push([k, k + 1, k + 2]);
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
        planes.push((n, n.dot(tri[0])));
    };
    for j in 0..bands {
        for i in 0..around {
            let q = |jj: usize, ii: usize| {
                if jj == 0 || jj == bands {
                    point(jj, 0)
                } else {
                    point(jj, ii % around)
                }
            };
            let (a, b, c, d) = (q(j, i), q(j, i + 1), q(j + 1, i + 1), q(j + 1, i));
            if j > 0 {
                add([a, b, c]);
            }
            if j + 1 < bands {
                add([a, c, d]);
            }
        }
    }
    // Weld coincident corners so the mesh is closed.
    let mut welded: Vec<DVec3> = vec![];
    let index: Vec<u32> = positions
        .iter()
        .map(|p| {
            welded
                .iter()
                .position(|q| (*q - *p).length() < 1e-12)
                .unwrap_or_else(|| {
                    welded.push(*p);
                    welded.len() - 1
                }) as u32
        })
        .collect();
    let mesh = TriangleMesh {
        positions: welded,
        normals: vec![],
        triangles: triangles
            .iter()
            .map(|t| t.map(|k| index[k as usize]))
            .collect(),
    };
    Polyhedron {
        rings,
        planes,
        mesh,
    }
}

/// The ray's chord through the convex polyhedron (Cyrus–Beck clipping by its face planes).
fn convex_chord(planes: &[(DVec3, f64)], o: DVec3, d: DVec3, near: f64) -> f64 {
    let (mut lo, mut hi) = (near, f64::INFINITY);
    for &(n, h) in planes {
        let (nd, gap) = (n.dot(d), h - n.dot(o));
        if nd == 0.0 {
            if gap < 0.0 {
                return 0.0;
            }
        } else if nd < 0.0 {
            lo = lo.max(gap / nd);
        } else {
            hi = hi.min(gap / nd);
        }
    }
    (hi - lo).max(0.0)
}

#[test]
fn a_degree_one_pattern_and_its_mesh_give_the_polyhedron_chords() {
    let centre = DVec3::new(0.5, 0.3, 0.5);
    let poly = polyhedron(centre, 0.3, 7, 5);
    // Precondition: the faces are planar and the polyhedron convex (every vertex behind every
    // face plane), so Cyrus–Beck gives its exact chords.
    for &(n, h) in &poly.planes {
        for p in &poly.mesh.positions {
            assert!(n.dot(*p) - h <= 1e-12);
        }
    }
    let pattern = PatternSolid::new([1, 1], &poly.rings).unwrap();
    let mesh = MeshSolid::new(poly.mesh.clone()).unwrap();
    let scene = scene_of(vec![Arc::new(pattern), Arc::new(mesh)]);
    let camera = OrbitView {
        yaw_deg: 17.0,
        pitch_deg: 31.0,
        zoom: 1.6,
        orthographic: false,
        ..OrbitView::default()
    }
    .camera(80, 60);
    let got = exact_lengths(&scene, &camera);
    let mut hit = 0;
    for y in 0..camera.height {
        for x in 0..camera.width {
            let (o, d) = camera.pixel_ray(f64::from(x), f64::from(y));
            let want = convex_chord(&poly.planes, o, d, near_of(&camera, d));
            let p = (y * camera.width + x) as usize * 3;
            for (k, name) in [(0, "pattern"), (1, "mesh"), (2, "overlap")] {
                let err = (got[p + k] - want).abs();
                assert!(
                    err <= EXACT,
                    "{name} at ({x}, {y}): {} against {want} ({err:e})",
                    got[p + k]
                );
            }
            hit += usize::from(want > 0.0);
        }
    }
    assert!(hit > 500, "only {hit} pixels see the polyhedron");
}

/// F along a ray, from the sample solid's implicit function (positive inside).
fn implicit_along(solid: &SampleSolid, o: DVec3, d: DVec3) -> impl Fn(f64) -> f64 + '_ {
    move |t| solid.implicit(o + d * t)
}

#[test]
fn sample_solid_crossings_are_bracketed_and_none_is_missed() {
    let loaded = load(&SceneSource::default()).unwrap();
    let points: Vec<DVec3> = loaded.scene.samples.iter().map(|m| m.position).collect();
    let solid = SampleSolid::build(&points, &Default::default()).unwrap();
    // 60×36 rays: the reach-limited demo solid covers fewer pixels than the old one did at
    // 40×24 (28 sign changes there), and the test wants at least 30.
    let camera = OrbitView::default().camera(60, 36);
    let (mut checked, mut crossings) = (0, 0);
    for y in 0..camera.height {
        for x in 0..camera.width {
            let (o, d) = camera.pixel_ray(f64::from(x), f64::from(y));
            let found = solid.crossings(o, d);
            let f = implicit_along(&solid, o, d);
            for &(t, entering) in &found {
                let (before, after) = (f(t - EXACT), f(t + EXACT));
                // A crossing is bracketed when F changes sign the right way within 1e-9.
                assert!(
                    (before < 0.0) == entering && (after > 0.0) == entering,
                    "({x}, {y}) t {t}: F {before:e} → {after:e}, entering {entering}"
                );
            }
            crossings += found.len();
            // Every sign change of F on a fine sampling of the ray is a reported crossing.
            let (t0, t1, n) = (1.0, 4.5, 3500);
            let mut last = f(t0);
            for k in 1..=n {
                let t = t0 + (t1 - t0) * k as f64 / n as f64;
                let v = f(t);
                if (v > 0.0) != (last > 0.0) {
                    let step = (t1 - t0) / n as f64;
                    assert!(
                        found.iter().any(|c| c.0 >= t - step && c.0 <= t),
                        "({x}, {y}): F changes sign in [{}, {t}] but no crossing is reported: {found:?}",
                        t - step
                    );
                    checked += 1;
                }
                last = v;
            }
        }
    }
    assert!(
        checked >= 30 && crossings >= checked,
        "{checked} sign changes, {crossings} crossings"
    );
}

#[test]
fn the_reference_does_not_depend_on_the_thread_count() {
    let spheres: Vec<Arc<dyn Surface>> = vec![
        Arc::new(Sphere {
            centre: DVec3::new(0.45, 0.3, 0.5),
            radius: 0.25,
        }),
        Arc::new(Sphere {
            centre: DVec3::new(0.6, 0.35, 0.55),
            radius: 0.2,
        }),
    ];
    let scene = scene_of(spheres);
    let camera = OrbitView::default().camera(64, 40);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| reference_thickness(&scene, &camera).0)
    };
    let one = run(1);
    assert!(one.iter().any(|&v| v > 0.0));
    assert_eq!(one, run(3));
}
