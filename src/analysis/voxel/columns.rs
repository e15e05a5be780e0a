//! Columns down the prism's z axis: the orthographic view of DESIGN.md §8, whose pixels are the
//! columns of the voxel grid, and per column the z intervals inside each solid. Volumes,
//! overlaps and the voxel grid are all read from here.

use glam::DVec3;
use rayon::prelude::*;

use crate::scene::{Camera, Projection};
use crate::solid::Aabb;

/// The box the columns (and voxels) cover: `dims[0] × dims[1]` columns of `spacing.x ×
/// spacing.y`, each cut into `dims[2]` cells of height `spacing.z`.
///
/// # Guarantees
/// - `spacing.x == spacing.y > 0`, `spacing.z > 0`, every dimension ≥ 1;
/// - cell (i, j, k) has its centre at `min + (i + ½, j + ½, k + ½) · spacing` (j grows with y);
/// - the column of cell (i, j) is the ray through pixel (i, `dims[1]` − 1 − j) of
///   [`ColumnGrid::camera`] (pixel rows grow downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnGrid {
    /// Corner of the first cell (not its centre).
    pub min: DVec3,
    pub spacing: DVec3,
    pub dims: [usize; 3],
}

impl ColumnGrid {
    /// `n × n × n` cells over `bounds`: square columns over the larger of its x and y extents,
    /// centred on it, and `n` cells over its z extent. A flat or empty extent gets a small
    /// positive one so the grid stays valid. `n` is at least 1.
    pub fn around(bounds: Aabb, n: usize) -> ColumnGrid {
        let n = n.max(1);
        let (lo, hi) = if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
            (DVec3::ZERO, DVec3::ONE)
        } else {
            (bounds.min, bounds.max)
        };
        let extent = hi - lo;
        let tiny = 1e-9 * extent.max_element().max(1.0);
        let side = extent.x.max(extent.y).max(tiny);
        let height = extent.z.max(tiny);
        let centre = (lo + hi) * 0.5;
        let min = DVec3::new(
            centre.x - side * 0.5,
            centre.y - side * 0.5,
            centre.z - height * 0.5,
        );
        let nf = n as f64;
        ColumnGrid {
            min,
            spacing: DVec3::new(side / nf, side / nf, height / nf),
            dims: [n, n, n],
        }
    }

    pub fn columns(&self) -> usize {
        self.dims[0] * self.dims[1]
    }

    pub fn cells(&self) -> usize {
        self.columns() * self.dims[2]
    }

    /// The far corner of the last cell.
    pub fn max(&self) -> DVec3 {
        self.min
            + self.spacing
                * DVec3::new(
                    self.dims[0] as f64,
                    self.dims[1] as f64,
                    self.dims[2] as f64,
                )
    }

    /// Centre of cell (i, j, k).
    pub fn centre(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.min + self.spacing * (DVec3::new(i as f64, j as f64, k as f64) + 0.5)
    }

    /// Area of one column's cross-section.
    pub fn column_area(&self) -> f64 {
        self.spacing.x * self.spacing.y
    }

    pub fn cell_volume(&self) -> f64 {
        self.spacing.x * self.spacing.y * self.spacing.z
    }

    /// Height of the eye plane above the grid: clear of the top by half the grid's size, so a
    /// near plane close to the eye clips nothing.
    pub fn eye_z(&self) -> f64 {
        let size = (self.max() - self.min).max_element();
        self.max().z + 0.5 * size
    }

    /// The orthographic camera looking down −z whose pixel centres are the column centres.
    pub fn camera(&self) -> Camera {
        let top = self.max();
        let centre = (self.min + top) * 0.5;
        let eye = DVec3::new(centre.x, centre.y, self.eye_z());
        Camera {
            eye,
            target: DVec3::new(centre.x, centre.y, self.min.z),
            up: DVec3::Y,
            fov_y_deg: 35.0,
            width: self.dims[0] as u32,
            height: self.dims[1] as u32,
            projection: Projection::Orthographic,
            ortho_height: self.spacing.y * self.dims[1] as f64,
        }
    }

    /// The smallest cell index k whose centre z is at or above `z`, clamped to `0..=dims[2]`:
    /// the cells `first_at_or_above(z0)..first_at_or_above(z1)` are those whose
    /// centres lie in [z0, z1).
    pub fn first_at_or_above(&self, z: f64) -> usize {
        // Centre k is at min.z + (k + ½)·spacing.z; the smallest k with centre ≥ z.
        let k = ((z - self.min.z) / self.spacing.z - 0.5).ceil();
        if k.is_nan() || k <= 0.0 {
            0
        } else {
            (k as usize).min(self.dims[2])
        }
    }
}

/// A stretch of one column inside one solid: `z0 < z1`, prism units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZInterval {
    pub solid: u32,
    pub z0: f64,
    pub z1: f64,
}

/// Per column, the z intervals inside each solid.
///
/// # Guarantees
/// - the intervals of one solid in one column are disjoint and sorted by z;
/// - columns are indexed `i + dims[0] · j` with j growing with y (see [`ColumnGrid`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub grid: ColumnGrid,
    /// Number of solids (interval `solid` values are below it).
    pub solids: usize,
    offsets: Vec<usize>,
    intervals: Vec<ZInterval>,
}

impl Columns {
    /// Builds the columns from `column(i, j)`, the inside intervals of column (i, j) in any
    /// order; intervals of one solid that overlap or touch are merged, empty ones dropped.
    /// Columns are computed in parallel; the result does not depend on the thread count.
    pub fn from_fn(
        grid: ColumnGrid,
        solids: usize,
        column: impl Fn(usize, usize) -> Vec<ZInterval> + Sync,
    ) -> Columns {
        let [nx, ny, _] = grid.dims;
        let rows: Vec<Vec<Vec<ZInterval>>> = (0..ny)
            .into_par_iter()
            .map(|j| (0..nx).map(|i| normalize(column(i, j), solids)).collect())
            .collect();
        let mut offsets = Vec::with_capacity(nx * ny + 1);
        let mut intervals = Vec::new();
        offsets.push(0);
        for col in rows.into_iter().flatten() {
            intervals.extend(col);
            offsets.push(intervals.len());
        }
        Columns {
            grid,
            solids,
            offsets,
            intervals,
        }
    }

    /// The intervals of column (i, j), sorted by solid then z.
    pub fn column(&self, i: usize, j: usize) -> &[ZInterval] {
        let c = i + self.grid.dims[0] * j;
        &self.intervals[self.offsets[c]..self.offsets[c + 1]]
    }

    /// Every column's intervals, in column order.
    pub fn iter(&self) -> impl Iterator<Item = &[ZInterval]> + '_ {
        self.offsets
            .windows(2)
            .map(move |w| &self.intervals[w[0]..w[1]])
    }

    /// The thickness integral of the union of `solids`: Σ over columns of the length inside
    /// any of them × the column's area (prism units³).
    pub fn union_volume(&self, solids: &[usize]) -> f64 {
        self.iter()
            .map(|col| length(&union_of(col, solids)))
            .sum::<f64>()
            * self.grid.column_area()
    }

    /// The thickness integral of the intersection of the union of `a` with the union of `b`.
    pub fn overlap_volume(&self, a: &[usize], b: &[usize]) -> f64 {
        self.iter()
            .map(|col| overlap_length(&union_of(col, a), &union_of(col, b)))
            .sum::<f64>()
            * self.grid.column_area()
    }
}

/// Sorts by (solid, z0), merges overlapping or touching intervals of a solid, drops empty,
/// non-finite and out-of-range ones.
fn normalize(mut v: Vec<ZInterval>, solids: usize) -> Vec<ZInterval> {
    v.retain(|s| {
        (s.solid as usize) < solids && s.z0.is_finite() && s.z1.is_finite() && s.z0 < s.z1
    });
    v.sort_by(|a, b| a.solid.cmp(&b.solid).then(a.z0.total_cmp(&b.z0)));
    let mut out: Vec<ZInterval> = Vec::with_capacity(v.len());
    for s in v {
        match out.last_mut() {
            Some(last) if last.solid == s.solid && s.z0 <= last.z1 => last.z1 = last.z1.max(s.z1),
            _ => out.push(s),
        }
    }
    out
}

/// The union of the intervals of `solids` in one column, as sorted disjoint (z0, z1) pairs.
fn union_of(col: &[ZInterval], solids: &[usize]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = col
        .iter()
        .filter(|s| solids.contains(&(s.solid as usize)))
        .map(|s| (s.z0, s.z1))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (z0, z1) in v {
        match out.last_mut() {
            Some(last) if z0 <= last.1 => last.1 = last.1.max(z1),
            _ => out.push((z0, z1)),
        }
    }
    out
}

fn length(v: &[(f64, f64)]) -> f64 {
    v.iter().map(|(a, b)| b - a).sum()
}

/// Total length of the intersection of two sorted disjoint interval lists. Where an interval
/// of `a` equals one of `b`, the overlap adds exactly the same number as [`length`].
fn overlap_length(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let (mut i, mut j, mut sum) = (0, 0, 0.0);
    while i < a.len() && j < b.len() {
        let lo = a[i].0.max(b[j].0);
        let hi = a[i].1.min(b[j].1);
        if hi > lo {
            sum += hi - lo;
        }
        if a[i].1 < b[j].1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_looks_through_the_column_centres() {
        let b = Aabb {
            min: DVec3::new(0.1, 0.2, 0.3),
            max: DVec3::new(0.9, 0.5, 0.4),
        };
        let g = ColumnGrid::around(b, 7);
        assert_eq!(g.spacing.x, g.spacing.y);
        assert!((g.max() - g.min - DVec3::new(0.8, 0.8, 0.1)).length() < 1e-12);
        let cam = g.camera();
        assert!(cam.validate().is_ok());
        for (i, j) in [(0, 0), (6, 0), (3, 5), (6, 6)] {
            let (o, d) = cam.pixel_ray(i as f64, (6 - j) as f64);
            let c = g.centre(i, j, 0);
            assert!(
                (o.x - c.x).abs() < 1e-12 && (o.y - c.y).abs() < 1e-12,
                "{i} {j}"
            );
            assert_eq!(d, -DVec3::Z);
        }
    }

    #[test]
    fn cells_in_a_half_open_interval() {
        let g = ColumnGrid {
            min: DVec3::ZERO,
            spacing: DVec3::splat(0.25),
            dims: [1, 1, 4],
        };
        // Centres at 0.125, 0.375, 0.625, 0.875.
        assert_eq!(g.first_at_or_above(-1.0), 0);
        assert_eq!(g.first_at_or_above(0.125), 0);
        assert_eq!(g.first_at_or_above(0.13), 1);
        assert_eq!(g.first_at_or_above(0.875), 3);
        assert_eq!(g.first_at_or_above(0.9), 4);
        assert_eq!(g.first_at_or_above(f64::NAN), 0);
    }

    #[test]
    fn union_and_overlap() {
        let g = ColumnGrid {
            min: DVec3::ZERO,
            spacing: DVec3::new(0.5, 0.5, 0.1),
            dims: [1, 1, 10],
        };
        let iv = |solid, z0, z1| ZInterval { solid, z0, z1 };
        let c = Columns::from_fn(g, 3, |_, _| {
            vec![
                iv(0, 0.5, 0.9),
                iv(0, 0.1, 0.3),
                iv(1, 0.2, 0.6),
                iv(2, 0.1, 0.3),
                iv(0, 0.3, 0.4),
                iv(7, 0.0, 1.0),
            ]
        });
        assert_eq!(
            c.column(0, 0).len(),
            4,
            "solid 0 merged to two, the bad solid dropped"
        );
        let area = 0.25;
        assert!((c.union_volume(&[0]) - 0.7 * area).abs() < 1e-15);
        assert!((c.union_volume(&[0, 1]) - 0.8 * area).abs() < 1e-15);
        assert!((c.overlap_volume(&[0], &[1]) - 0.3 * area).abs() < 1e-15);
        assert_eq!(c.overlap_volume(&[2], &[0]), c.union_volume(&[2]));
        assert_eq!(c.overlap_volume(&[1], &[]), 0.0);
    }
}
