use glam::DVec3;
use prismview::scene::{Camera, Projection};
use prismview::solid::shapes::icosphere;
use std::time::Instant;
fn main() {
    let meshes: Vec<_> = [(-0.45, 1.0), (0.45, 0.8)]
        .iter()
        .map(|&(x, r)| icosphere(6, DVec3::new(x, 0.0, 0.0), r))
        .collect();
    let camera = Camera {
        eye: DVec3::new(0.0, -5.0, 0.0),
        target: DVec3::ZERO,
        up: DVec3::Z,
        fov_y_deg: 35.0,
        width: 1920,
        height: 1080,
        projection: Projection::Perspective,
        ortho_height: 2.0,
    };
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for _ in 0..n {
        let t = Instant::now();
        let refs: Vec<_> = meshes.iter().collect();
        let (_img, s) = prismview::render::thickness_image(&refs, &camera);
        println!(
            "thickness_image {:.4} raster_s {:.4} composite_s {:.4}",
            t.elapsed().as_secs_f64(),
            s.raster_s,
            s.composite_s
        );
    }
}
