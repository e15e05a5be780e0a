//! Walking a ray through a voxel grid (Amanatides & Woo 1987, a 3-D DDA): the stretches of the
//! ray with a constant set of solids, which the voxel ray caster hands to the optics.

use glam::DVec3;

use super::grid::VoxelGrid;

/// A stretch `t0 < t1` (distance along the unit ray) inside the solids of `mask` (≠ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaskSegment {
    pub t0: f64,
    pub t1: f64,
    pub mask: u64,
}

/// The stretches of `origin + t·direction`, `t ≥ t_min`, through occupied voxels of `grid`,
/// sorted and merged where neighbouring voxels hold the same solids. `direction` should be a
/// unit vector for `t` to be a distance.
pub fn ray_segments(
    grid: &VoxelGrid,
    origin: DVec3,
    direction: DVec3,
    t_min: f64,
) -> Vec<MaskSegment> {
    let g = &grid.grid;
    let (lo, hi) = (g.min, g.max());
    // Slab test against the grid's box.
    let (mut t_enter, mut t_exit) = (t_min, f64::INFINITY);
    for a in 0..3 {
        if direction[a] == 0.0 {
            if origin[a] < lo[a] || origin[a] > hi[a] {
                return Vec::new();
            }
        } else {
            let (ta, tb) = (
                (lo[a] - origin[a]) / direction[a],
                (hi[a] - origin[a]) / direction[a],
            );
            t_enter = t_enter.max(ta.min(tb));
            t_exit = t_exit.min(ta.max(tb));
        }
    }
    if t_enter >= t_exit || t_enter.is_nan() || t_exit.is_nan() {
        return Vec::new();
    }
    let dims = g.dims.map(|n| n as i64);
    let start = origin + direction * t_enter;
    let mut cell = [0i64; 3];
    let mut step = [0i64; 3];
    let mut t_max = [f64::INFINITY; 3];
    let mut t_delta = [f64::INFINITY; 3];
    for a in 0..3 {
        let u = ((start[a] - lo[a]) / g.spacing[a]).floor();
        cell[a] = if u.is_nan() {
            0
        } else {
            (u as i64).clamp(0, dims[a] - 1)
        };
        if direction[a] != 0.0 {
            step[a] = if direction[a] > 0.0 { 1 } else { -1 };
            let boundary = lo[a] + (cell[a] + (step[a] > 0) as i64) as f64 * g.spacing[a];
            t_max[a] = (boundary - origin[a]) / direction[a];
            t_delta[a] = g.spacing[a] / direction[a].abs();
        }
    }
    let mut out: Vec<MaskSegment> = Vec::new();
    let mut t = t_enter;
    loop {
        let a = if t_max[0] <= t_max[1] && t_max[0] <= t_max[2] {
            0
        } else if t_max[1] <= t_max[2] {
            1
        } else {
            2
        };
        let t_next = t_max[a].min(t_exit);
        let mask = grid.mask(cell[0] as usize, cell[1] as usize, cell[2] as usize);
        if t_next > t && mask != 0 {
            match out.last_mut() {
                Some(last) if last.mask == mask && last.t1 >= t => last.t1 = t_next,
                _ => out.push(MaskSegment {
                    t0: t,
                    t1: t_next,
                    mask,
                }),
            }
        }
        t = t.max(t_next);
        if t_next >= t_exit {
            break;
        }
        cell[a] += step[a];
        if cell[a] < 0 || cell[a] >= dims[a] {
            break;
        }
        t_max[a] += t_delta[a];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::voxel::columns::{ColumnGrid, Columns, ZInterval};
    use crate::style::Group;

    /// A 4×4×4 grid over the unit cube with solid 0 in the cells whose centres have x < 0.5
    /// and solid 1 in the top half (z > 0.5).
    fn halves() -> VoxelGrid {
        let grid = ColumnGrid {
            min: DVec3::ZERO,
            spacing: DVec3::splat(0.25),
            dims: [4, 4, 4],
        };
        let cols = Columns::from_fn(grid, 2, |i, _| {
            let mut v = vec![ZInterval {
                solid: 1,
                z0: 0.5,
                z1: 1.0,
            }];
            if i < 2 {
                v.push(ZInterval {
                    solid: 0,
                    z0: 0.0,
                    z1: 1.0,
                });
            }
            v
        });
        VoxelGrid::from_columns(&cols, vec![Group::Pattern, Group::Samples]).unwrap()
    }

    #[test]
    fn axis_rays_see_whole_cells() {
        let g = halves();
        let s = ray_segments(&g, DVec3::new(-1.0, 0.3, 0.7), DVec3::X, 0.0);
        assert_eq!(
            s,
            [
                MaskSegment {
                    t0: 1.0,
                    t1: 1.5,
                    mask: 3
                },
                MaskSegment {
                    t0: 1.5,
                    t1: 2.0,
                    mask: 2
                },
            ]
        );
        // Starting inside the grid, the ray counts from t_min.
        let s = ray_segments(&g, DVec3::new(0.3, 0.3, 2.0), -DVec3::Z, 1.25);
        assert_eq!(
            s,
            [
                MaskSegment {
                    t0: 1.25,
                    t1: 1.5,
                    mask: 3
                },
                MaskSegment {
                    t0: 1.5,
                    t1: 2.0,
                    mask: 1
                },
            ]
        );
        assert!(ray_segments(&g, DVec3::new(-1.0, 2.0, 0.5), DVec3::X, 0.0).is_empty());
    }

    #[test]
    fn a_diagonal_ray_has_the_chord_length() {
        let g = halves();
        let d = DVec3::new(1.0, 0.7, 0.4).normalize();
        let o = DVec3::new(0.01, 0.02, 0.03) - d * 3.0;
        let segs = ray_segments(&g, o, d, 0.0);
        let total: f64 = segs.iter().map(|s| s.t1 - s.t0).sum();
        // The ray enters through x = 0 and leaves through x = 1 below z = 0.5 (z there is
        // 0.03 + 0.99·0.4 < 0.5), so it sees solids exactly while x < 0.5.
        let expected = 0.5 / d.x;
        assert!((total - expected).abs() < 1e-12, "{total} vs {expected}");
        for w in segs.windows(2) {
            assert!(w[0].t1 <= w[1].t0, "sorted, disjoint");
            assert!(w[0].t1 < w[1].t0 || w[0].mask != w[1].mask, "merged");
        }
    }
}
