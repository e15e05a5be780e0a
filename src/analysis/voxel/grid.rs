//! The voxel grid that falls out of the scan converter (DESIGN.md §8): a voxel belongs to a
//! solid when its centre lies inside one of that solid's column intervals.
//!
//! Labels are stored per column as runs along z, so memory follows the solids' surface area
//! rather than the grid's volume (a 2048³ grid of a few solids fits in memory).

use rayon::prelude::*;

use crate::style::Group;

use super::columns::{ColumnGrid, Columns};

/// Solids a grid can tell apart: one bit each of a `u64` mask.
pub const MAX_SOLIDS: usize = 64;

/// NRRD label bit of the pattern group.
pub const LABEL_PATTERN: u8 = 1;
/// NRRD label bit of the samples group.
pub const LABEL_SAMPLES: u8 = 2;

/// A grid with more solids than [`MAX_SOLIDS`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the scene has {0} solids; a voxel grid holds at most {MAX_SOLIDS}")]
pub struct TooManySolids(pub usize);

/// From cell `k` up to the next run, the voxels hold the solids of `mask`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    k: u32,
    mask: u64,
}

/// Per-solid labels of every voxel of a [`ColumnGrid`].
///
/// # Guarantees
/// - voxel (i, j, k) holds bit s exactly when its centre z lies in a column interval
///   `[z0, z1)` of solid s in column (i, j);
/// - within a column, runs are sorted by k and consecutive runs differ in mask.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelGrid {
    pub grid: ColumnGrid,
    /// Group of each solid; bit s of a mask is solid s.
    groups: Vec<Group>,
    /// The mask bits of the pattern group's solids, and of the samples group's.
    pattern_bits: u64,
    samples_bits: u64,
    starts: Vec<usize>,
    runs: Vec<Run>,
}

impl VoxelGrid {
    /// Voxelizes `columns`; `groups[s]` is the group of solid s.
    pub fn from_columns(columns: &Columns, groups: Vec<Group>) -> Result<VoxelGrid, TooManySolids> {
        if columns.solids > MAX_SOLIDS || groups.len() > MAX_SOLIDS {
            return Err(TooManySolids(columns.solids.max(groups.len())));
        }
        let grid = columns.grid;
        let mut starts = Vec::with_capacity(grid.columns() + 1);
        let mut runs = Vec::new();
        let mut events: Vec<(usize, u64)> = Vec::new();
        starts.push(0);
        for col in columns.iter() {
            events.clear();
            for s in col {
                let (k0, k1) = (grid.first_at_or_above(s.z0), grid.first_at_or_above(s.z1));
                if k0 < k1 {
                    events.push((k0, 1 << s.solid));
                    events.push((k1, 1 << s.solid));
                }
            }
            events.sort_unstable();
            // A solid's cell ranges are disjoint, so toggling its bit at each end is exact;
            // all events at one k are applied before the run is emitted.
            let mut mask = 0u64;
            let mut e = 0;
            while e < events.len() {
                let k = events[e].0;
                while e < events.len() && events[e].0 == k {
                    mask ^= events[e].1;
                    e += 1;
                }
                let last = runs[*starts.last().unwrap_or(&0)..]
                    .last()
                    .map_or(0, |r: &Run| r.mask);
                if mask != last && k < grid.dims[2] {
                    runs.push(Run { k: k as u32, mask });
                }
            }
            starts.push(runs.len());
        }
        let bits = |group: Group| {
            groups
                .iter()
                .enumerate()
                .filter(|(_, &g)| g == group)
                .fold(0u64, |m, (s, _)| m | 1 << s)
        };
        Ok(VoxelGrid {
            grid,
            pattern_bits: bits(Group::Pattern),
            samples_bits: bits(Group::Samples),
            groups,
            starts,
            runs,
        })
    }

    fn column_runs(&self, i: usize, j: usize) -> &[Run] {
        let c = i + self.grid.dims[0] * j;
        &self.runs[self.starts[c]..self.starts[c + 1]]
    }

    /// The solids at voxel (i, j, k) as a bit mask (0 outside the grid).
    pub fn mask(&self, i: usize, j: usize, k: usize) -> u64 {
        let [nx, ny, nz] = self.grid.dims;
        if i >= nx || j >= ny || k >= nz {
            return 0;
        }
        let runs = self.column_runs(i, j);
        let n = runs.partition_point(|r| r.k as usize <= k);
        if n == 0 {
            0
        } else {
            runs[n - 1].mask
        }
    }

    /// The NRRD label of a mask: [`LABEL_PATTERN`] if it holds a pattern solid, plus
    /// [`LABEL_SAMPLES`] if it holds a samples solid.
    pub fn label(&self, mask: u64) -> u8 {
        let has = |bits: u64| (mask & bits != 0) as u8;
        has(self.pattern_bits) * LABEL_PATTERN + has(self.samples_bits) * LABEL_SAMPLES
    }

    /// Group of each solid; bit s of a mask is solid s.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// The labels of z-slice `k`, x fastest: `out[i + dims[0]·j]`. `out` must hold
    /// `dims[0]·dims[1]` bytes.
    pub fn fill_z_slice(&self, k: usize, out: &mut [u8]) {
        let nx = self.grid.dims[0];
        let n = out.len().min(self.grid.columns());
        // Rows in parallel: each byte depends only on its own column.
        out[..n]
            .par_chunks_mut(nx)
            .enumerate()
            .for_each(|(j, row)| {
                for (i, v) in row.iter_mut().enumerate() {
                    let runs = self.column_runs(i, j);
                    *v = match runs.partition_point(|r| r.k as usize <= k) {
                        0 => 0,
                        r => self.label(runs[r - 1].mask),
                    };
                }
            });
    }

    /// For each column, each stretch of equal mask: (mask, number of cells).
    fn for_each_stretch(&self, mut f: impl FnMut(u64, usize)) {
        let nz = self.grid.dims[2];
        for w in self.starts.windows(2) {
            let runs = &self.runs[w[0]..w[1]];
            for (n, r) in runs.iter().enumerate() {
                let end = runs.get(n + 1).map_or(nz, |next| next.k as usize);
                f(r.mask, end - r.k as usize);
            }
        }
    }

    /// Voxels holding solid `s`.
    pub fn solid_voxels(&self, s: usize) -> u64 {
        let mut n = 0u64;
        if s < MAX_SOLIDS {
            self.for_each_stretch(|m, len| {
                if m & (1 << s) != 0 {
                    n += len as u64;
                }
            });
        }
        n
    }

    /// Voxels per NRRD label value 0..=3.
    pub fn label_counts(&self) -> [u64; 4] {
        let mut counts = [0u64; 4];
        let mut set = 0u64;
        self.for_each_stretch(|m, len| {
            counts[self.label(m) as usize] += len as u64;
            set += len as u64;
        });
        counts[0] += self.grid.cells() as u64 - set;
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::voxel::columns::ZInterval;
    use glam::DVec3;

    fn grid() -> ColumnGrid {
        ColumnGrid {
            min: DVec3::ZERO,
            spacing: DVec3::new(1.0, 1.0, 0.1),
            dims: [2, 1, 10],
        }
    }

    #[test]
    fn centres_in_intervals_are_set() {
        let iv = |solid, z0, z1| ZInterval { solid, z0, z1 };
        let cols = Columns::from_fn(grid(), 2, |i, _| {
            if i == 0 {
                // Solid 0 covers centres 0.15 … 0.45; solid 1 centres 0.35 … 0.95 (the top
                // interval ends above the grid).
                vec![iv(0, 0.12, 0.5), iv(1, 0.35, 2.0)]
            } else {
                // No centre lies in [0.16, 0.24): nothing is set.
                vec![iv(0, 0.16, 0.24)]
            }
        });
        let v = VoxelGrid::from_columns(&cols, vec![Group::Pattern, Group::Samples]).unwrap();
        let masks: Vec<u64> = (0..10).map(|k| v.mask(0, 0, k)).collect();
        assert_eq!(masks, [0, 1, 1, 3, 3, 2, 2, 2, 2, 2]);
        assert!((0..10).all(|k| v.mask(1, 0, k) == 0));
        assert_eq!(v.solid_voxels(0), 4);
        assert_eq!(v.solid_voxels(1), 7);
        assert_eq!(v.label_counts(), [11, 2, 5, 2]);
        let mut slice = [9u8; 2];
        v.fill_z_slice(3, &mut slice);
        assert_eq!(slice, [LABEL_PATTERN | LABEL_SAMPLES, 0]);
        assert_eq!(v.mask(0, 0, 10), 0);
    }

    #[test]
    fn too_many_solids_is_an_error() {
        let cols = Columns::from_fn(grid(), 65, |_, _| vec![]);
        assert_eq!(
            VoxelGrid::from_columns(&cols, vec![Group::Pattern; 65]),
            Err(TooManySolids(65))
        );
    }
}
