//! The voxel ray caster (DESIGN.md §8, the paper's future work): every pixel's ray walks the
//! voxel grid (a 3-D DDA), and the stretches of constant solid set go to the same per-ray
//! sinks as the scan converter's sweep — thickness channels and optics alike — so the two
//! engines differ only in where the stretches come from.
//!
//! A ray starts where the scan converter's does (the near plane, along the pixel's ray) and
//! distances are measured the same way (from the eye, or the eye's plane for orthographic
//! cameras). Voxels have no smooth normals, so the caster reports no surface entries and the
//! optics draw no highlights on it.

use std::time::Instant;

use rayon::prelude::*;

use super::voxel_dda::ray_segments;
use super::voxel_grid::VoxelGrid;
use crate::render::clip::ClipSpace;
use crate::render::sweep::RaySink;
use crate::render::thickness::ThicknessSink;
use crate::render::RenderStats;
use crate::scene::Camera;

/// Sends the voxel stretches of every pixel of `camera` to sinks from `make`, one sink per row
/// (rows in parallel), writing `per_pixel` values a pixel into `out` (row-major, row 0 at the
/// top). The output does not depend on the thread count.
pub fn cast_image<S, F>(
    grid: &VoxelGrid,
    camera: &Camera,
    out: &mut [S::Value],
    per_pixel: usize,
    make: F,
) where
    S: RaySink,
    F: Fn() -> S + Sync,
{
    let clip = ClipSpace::new(camera);
    let width = camera.width as usize;
    out.par_chunks_mut(per_pixel * width)
        .enumerate()
        .for_each(|(y, row)| {
            let mut sink = make();
            let mut inside: Vec<u32> = Vec::with_capacity(8);
            for (x, px) in row.chunks_mut(per_pixel).enumerate() {
                let (x, y) = (x as u32, y as u32);
                let (origin, direction) = camera.pixel_ray(x as f64, y as f64);
                let t_min = clip.near() * clip.ray_factor(x, y);
                sink.begin(x, y);
                for s in ray_segments(grid, origin, direction, t_min) {
                    inside.clear();
                    let mut m = s.mask;
                    while m != 0 {
                        inside.push(m.trailing_zeros());
                        m &= m - 1;
                    }
                    sink.segment(s.t0, s.t1, &inside);
                }
                sink.finish(px);
            }
        });
}

/// The thickness image of the grid's solids seen by `camera`, in the layout of
/// [`crate::render::thickness_image`]: (row, column, channel), channel k the length inside
/// solid k, the last the length inside two or more. Stats: width, height, `composite_s` and
/// `total_s` (the cast); no triangles or fragments.
pub fn voxel_thickness_image(grid: &VoxelGrid, camera: &Camera) -> (Vec<f32>, RenderStats) {
    let t0 = Instant::now();
    let solids = grid.groups().len();
    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut out = vec![0f32; w * h * (solids + 1)];
    cast_image(grid, camera, &mut out, solids + 1, || {
        ThicknessSink::new(solids)
    });
    let t = t0.elapsed().as_secs_f64();
    let stats = RenderStats {
        width: camera.width,
        height: camera.height,
        composite_s: t,
        total_s: t,
        ..RenderStats::default()
    };
    (out, stats)
}
