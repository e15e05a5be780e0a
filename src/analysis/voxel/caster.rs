//! The voxel ray caster (DESIGN.md §8, the paper's future work): every pixel's ray walks the
//! voxel grid (a 3-D DDA), and the stretches of constant solid set go to the renderer's own
//! compositor ([`crate::render::pipeline::compose`]) — the same optics, modes, overlay and legend as
//! the thickness renderer — so the two engines differ only in where the stretches come from.
//!
//! A ray starts where the scan converter's does (the near plane, along the pixel's ray), is
//! cut to the scene's clip region by the same [`RayWindow`], and distances are measured the
//! same way (from the eye, or the eye's plane for orthographic cameras). Voxels have no smooth normals, so the caster reports no surface entries and
//! draws no highlights (`opts.specular` is ignored).

use std::time::Instant;

use super::dda::ray_segments;
use super::grid::VoxelGrid;
use crate::render::pipeline::{cast_each_pixel, compose, invalid_frame, StretchSource};
use crate::render::raster::clip::ClipSpace;
use crate::render::resolve::sweep::{PixelStatus, RaySink, RayWindow, SweepCounts};
use crate::render::{Frame, RenderOptions};
use crate::scene::{Camera, Scene};
use crate::solid::clip::ConvexPolyhedron;

/// The stretches of a camera's pixel rays through a voxel grid.
struct VoxelSource<'a> {
    grid: &'a VoxelGrid,
    camera: &'a Camera,
    clip: ClipSpace,
    /// The region the rays are clipped to.
    region: Option<&'a ConvexPolyhedron>,
    /// Solids drawn: the bits of the visible ones.
    visible: u64,
}

impl VoxelSource<'_> {
    /// Sends pixel (x, y)'s stretches to `sink`.
    fn cast<S: RaySink>(&self, x: u32, y: u32, sink: &mut S, inside: &mut Vec<u32>) {
        let (origin, direction) = self.camera.pixel_ray(x as f64, y as f64);
        let factor = self.clip.ray_factor(x, y);
        let window = RayWindow::of_pixel(&self.clip, self.region, x, y, factor);
        // Neighbouring stretches that differ only in hidden solids join into one.
        let mut pending: Option<(f64, f64, u64)> = None;
        let mut emit = |sink: &mut S, (t0, t1, mask): (f64, f64, u64)| {
            inside.clear();
            let mut m = mask;
            while m != 0 {
                inside.push(m.trailing_zeros());
                m &= m - 1;
            }
            sink.segment(t0, t1, inside);
        };
        for s in ray_segments(self.grid, origin, direction, window.start) {
            let mask = s.mask & self.visible;
            let (t0, t1) = (window.clamp(s.t0), window.clamp(s.t1));
            if mask == 0 || t1 <= t0 {
                continue;
            }
            pending = match pending {
                Some((from, to, m)) if m == mask && to >= t0 => Some((from, t1, m)),
                Some(p) => {
                    emit(sink, p);
                    Some((t0, t1, mask))
                }
                None => Some((t0, t1, mask)),
            };
        }
        if let Some(p) = pending {
            emit(sink, p);
        }
    }
}

impl StretchSource for VoxelSource<'_> {
    fn drive<S, F>(&self, out: &mut [S::Value], per_pixel: usize, make: F) -> (Vec<S>, SweepCounts)
    where
        S: RaySink + Send,
        F: Fn(u32, u32) -> S + Sync,
    {
        // Voxel stretches are balanced by construction and their distances finite.
        let balanced = PixelStatus {
            balanced: true,
            nan: false,
        };
        cast_each_pixel(
            self.camera.width,
            out,
            per_pixel,
            make,
            || Vec::with_capacity(8),
            |x, y, inside, sink| {
                self.cast(x, y, sink, inside);
                balanced
            },
        )
    }
}

/// Renders the voxel grid's solids as `camera` sees them, with the optics, mode, overlay and
/// legend of `opts` — the frame [`crate::render::render`] would give if the solids were their voxels,
/// but for one medium per solid: the grid cannot tell a sample solid's pieces apart, which the
/// scan converter gives a medium each.
/// Bit s of the grid is `scene.solids[s]`; hidden solids are not drawn (their thickness
/// channels stay 0). Stats: width, height, NaN pixels, `composite_s` (cast and compositing)
/// and `total_s`; no triangles or fragments. An invalid camera gives the renderer's
/// background frame of NaN pixels.
pub fn render_voxels(
    grid: &VoxelGrid,
    scene: &Scene,
    camera: &Camera,
    opts: &RenderOptions,
) -> Frame {
    let t0 = Instant::now();
    if camera.validate().is_err() {
        return invalid_frame(scene, camera, opts, t0);
    }
    let visible = scene
        .solids
        .iter()
        .take(grid.groups().len())
        .enumerate()
        .filter(|(_, s)| s.visible)
        .fold(0u64, |m, (k, _)| m | 1 << k);
    let source = VoxelSource {
        grid,
        camera,
        clip: ClipSpace::new(camera),
        region: scene.clip.as_ref(),
        visible,
    };
    let mut frame = compose(scene, camera, opts, &source.clip, None, &source);
    frame.stats.total_s = t0.elapsed().as_secs_f64();
    frame
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::voxel::columns::{ColumnGrid, Columns, ZInterval};
    use crate::render::raster::BAND_ROWS;
    use crate::scene::{OrbitView, SceneSolid};
    use crate::solid::MeshSolid;
    use crate::solid::SolidKind;
    use crate::style::Group;
    use glam::DVec3;
    use std::sync::Arc;

    /// Records every stretch.
    #[derive(Default)]
    struct Log(Vec<(u32, u32, f64, f64, Vec<u32>)>, (u32, u32));

    impl RaySink for Log {
        type Value = u8;
        fn begin(&mut self, x: u32, y: u32) {
            self.1 = (x, y);
        }
        fn segment(&mut self, a: f64, b: f64, inside: &[u32]) {
            self.0.push((self.1 .0, self.1 .1, a, b, inside.to_vec()));
        }
        fn finish(&mut self, out: &mut [u8]) {
            out[0] = 1;
        }
    }

    #[test]
    fn hidden_solids_join_their_neighbours_and_every_pixel_finishes() {
        // Solid 0 fills the lower half of the unit cube, solid 1 all of it.
        let g = ColumnGrid {
            min: DVec3::ZERO,
            spacing: DVec3::splat(0.25),
            dims: [4, 4, 4],
        };
        let cols = Columns::from_fn(g, 2, |_, _| {
            vec![
                ZInterval {
                    solid: 0,
                    z0: 0.0,
                    z1: 0.5,
                },
                ZInterval {
                    solid: 1,
                    z0: 0.0,
                    z1: 1.0,
                },
            ]
        });
        let grid = VoxelGrid::from_columns(&cols, vec![Group::Pattern, Group::Samples]).unwrap();
        // Two bands of rows: the second four rows deep.
        let rows = BAND_ROWS + 4;
        let mut camera = OrbitView::default().camera(9, rows);
        camera.eye = DVec3::new(0.5, 0.5, 3.0);
        camera.target = DVec3::new(0.5, 0.5, 0.0);
        camera.up = DVec3::Y;
        let run = |visible: u64| {
            let src = VoxelSource {
                grid: &grid,
                camera: &camera,
                clip: ClipSpace::new(&camera),
                region: None,
                visible,
            };
            let mut out = vec![0u8; 9 * rows as usize];
            let (logs, _) = src.drive(&mut out, 1, |_, _| Log::default());
            assert!(out.iter().all(|&v| v == 1), "every pixel finished");
            assert_eq!(logs.len(), 2, "{rows} rows in bands of {BAND_ROWS}");
            logs.into_iter().flat_map(|l| l.0).collect::<Vec<_>>()
        };
        let centre = |log: &[(u32, u32, f64, f64, Vec<u32>)]| -> Vec<Vec<u32>> {
            log.iter()
                .filter(|s| (s.0, s.1) == (4, rows / 2))
                .map(|s| s.4.clone())
                .collect()
        };
        assert_eq!(centre(&run(0b11)), [vec![1], vec![0, 1]]);
        // With solid 0 hidden the two stretches are one.
        let only1 = run(0b10);
        assert_eq!(centre(&only1), [vec![1]]);
        let s = only1.iter().find(|s| (s.0, s.1) == (4, rows / 2)).unwrap();
        // The ray is within a degree of vertical: the whole unit height, to 1e-3.
        assert!((s.3 - s.2 - 1.0).abs() < 1e-3, "{s:?}");
    }

    #[test]
    fn an_invalid_camera_gives_the_renderers_nan_frame() {
        let mesh = crate::solid::shapes::cuboid(DVec3::ZERO, DVec3::ONE);
        let scene = Scene {
            solids: vec![SceneSolid::new(
                "box",
                SolidKind::Mesh,
                Arc::new(MeshSolid::new(mesh).unwrap()),
            )],
            samples: vec![],
            ..Scene::default()
        };
        let grid = crate::analysis::voxel::voxelize_scene(&scene, 8).unwrap();
        let mut camera = OrbitView::default().camera(8, 8);
        camera.target = camera.eye;
        let f = render_voxels(&grid.voxels, &scene, &camera, &RenderOptions::default());
        assert_eq!(f.stats.nan_pixels, 64);
        assert!(f.thickness.iter().all(|t| t.is_nan()));
        assert_eq!(
            f.rgba,
            crate::render::render(&scene, &camera, &RenderOptions::default()).rgba
        );
    }
}
