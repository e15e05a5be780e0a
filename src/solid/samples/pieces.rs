//! The pieces of one cluster's solid (DESIGN.md §4, "no empty pieces"): connected components
//! of {W > 0} in its domain, found on the lattice of the fit's quadrature nodes; the solid
//! over a component is one 3-D piece. A piece whose fibres all stay farther than the reach
//! from every sample is dropped: its cells are masked ([`PieceMask`]).
//!
//! Components are 8-connected sets of lattice nodes with W > 0 (a saddle between diagonal
//! nodes counts as joined, so a piece is never split in two by the lattice). Features
//! smaller than the lattice spacing are not seen: a positive bubble between nodes belongs
//! to no component, and is masked unless it lies next to a kept piece.

use std::collections::HashMap;

use glam::DVec2;

use super::cluster::PieceMask;

/// The lattice of domain nodes origin + (i, j)·cell, i < nx, j < ny.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    pub origin: DVec2,
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Lattice {
    pub fn node(&self, i: usize, j: usize) -> DVec2 {
        self.origin + DVec2::new(i as f64, j as f64) * self.cell
    }
}

/// No kept piece at this node (W ≤ 0, or a dropped piece).
pub const NO_PIECE: u32 = u32::MAX;

/// The kept pieces of one cluster's solid.
#[derive(Debug, Clone, PartialEq)]
pub struct Pieces {
    pub lattice: Lattice,
    /// Per node (row-major): the kept piece it belongs to (0..kept), or [`NO_PIECE`].
    pub labels: Vec<u32>,
    pub kept: usize,
    pub dropped: usize,
    /// The cells masked: those of dropped pieces and any others away from the kept ones.
    pub mask: PieceMask,
}

impl Pieces {
    /// The kept piece around domain point u: the label of a corner of its lattice cell, or
    /// failing that of the nearest labelled node within two cells.
    pub fn piece_at(&self, u: DVec2) -> Option<u32> {
        let l = &self.lattice;
        let q = ((u - l.origin) / l.cell).floor();
        let (ci, cj) = (q.x as i64, q.y as i64);
        let mut best: Option<(f64, u32)> = None;
        for ring in 0..=2i64 {
            for j in cj - ring..=cj + 1 + ring {
                for i in ci - ring..=ci + 1 + ring {
                    if i < 0 || j < 0 || i as usize >= l.nx || j as usize >= l.ny {
                        continue;
                    }
                    let label = self.labels[j as usize * l.nx + i as usize];
                    if label != NO_PIECE {
                        let d = l.node(i as usize, j as usize).distance(u);
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, label));
                        }
                    }
                }
            }
            if let Some((_, label)) = best {
                return Some(label);
            }
        }
        None
    }
}

/// One node's fibre: W and c there (W ≤ 0: no fibre).
#[derive(Debug, Clone, Copy)]
pub struct NodeField {
    pub w: f64,
    pub c: f64,
}

/// A cluster's samples in domain coordinates (u, s), bucketed by u in squares of a side
/// `cell`, for "every sample within r" queries.
pub struct DomainSamples {
    pub us: Vec<DVec2>,
    pub ss: Vec<f64>,
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<u32>, foldhash::fast::FixedState>,
}

impl DomainSamples {
    pub fn new(us: Vec<DVec2>, ss: Vec<f64>, cell: f64) -> DomainSamples {
        let mut d = DomainSamples {
            us,
            ss,
            cell,
            buckets: HashMap::default(),
        };
        for (k, u) in d.us.iter().enumerate() {
            let key = d.key(*u);
            d.buckets.entry(key).or_default().push(k as u32);
        }
        d
    }

    fn key(&self, u: DVec2) -> (i64, i64) {
        let q = (u / self.cell).floor();
        (q.x as i64, q.y as i64)
    }

    /// Whether `f(k)` holds for some sample k whose u lies within `r` of the box [min, max]
    /// (a superset is tried: `f` decides).
    pub fn any_near_box(
        &self,
        min: DVec2,
        max: DVec2,
        r: f64,
        mut f: impl FnMut(usize) -> bool,
    ) -> bool {
        let ((i0, j0), (i1, j1)) = (
            self.key(min - DVec2::splat(r)),
            self.key(max + DVec2::splat(r)),
        );
        if (i1 - i0 + 1).saturating_mul(j1 - j0 + 1) > self.buckets.len() as i64 {
            return self.buckets.values().flatten().any(|&k| f(k as usize));
        }
        (j0..=j1).any(|j| {
            (i0..=i1).any(|i| {
                self.buckets
                    .get(&(i, j))
                    .is_some_and(|b| b.iter().any(|&k| f(k as usize)))
            })
        })
    }
}

/// Labels the components of {W > 0} on `lattice` (`fields` row-major, one per node), keeps
/// those with a fibre within `reach` (3-D, prism units) of a sample, and masks the others.
pub fn find(lattice: Lattice, fields: &[NodeField], samples: &DomainSamples, reach: f64) -> Pieces {
    let (nx, ny) = (lattice.nx, lattice.ny);
    let positive = |k: usize| fields[k].w > 0.0;
    // Components by flood fill, in node order.
    let mut component = vec![NO_PIECE; nx * ny];
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut stack = Vec::new();
    for start in 0..nx * ny {
        if !positive(start) || component[start] != NO_PIECE {
            continue;
        }
        let id = members.len() as u32;
        let mut list = Vec::new();
        component[start] = id;
        stack.push(start);
        while let Some(k) = stack.pop() {
            list.push(k);
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            for (di, dj) in NEIGHBOURS {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a as usize >= nx || b as usize >= ny {
                    continue;
                }
                let n = b as usize * nx + a as usize;
                if positive(n) && component[n] == NO_PIECE {
                    component[n] = id;
                    stack.push(n);
                }
            }
        }
        members.push(list);
    }
    let keep: Vec<bool> = members
        .iter()
        .map(|list| {
            list.iter()
                .any(|&k| fibre_near(lattice.node(k % nx, k / nx), fields[k], samples, reach))
        })
        .collect();
    let mut new_id = vec![NO_PIECE; members.len()];
    let mut kept = 0;
    for (c, &k) in keep.iter().enumerate() {
        if k {
            new_id[c] = kept;
            kept += 1;
        }
    }
    let labels: Vec<u32> = component
        .iter()
        .map(|&c| {
            if c == NO_PIECE {
                NO_PIECE
            } else {
                new_id[c as usize]
            }
        })
        .collect();
    let dropped = members.len() - kept as usize;
    let mask = mask_of(lattice, &component, &keep);
    Pieces {
        lattice,
        labels,
        kept: kept as usize,
        dropped,
        mask,
    }
}

const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Whether the fibre {u} × [c − √W, c + √W] comes within `reach` of a sample.
fn fibre_near(u: DVec2, f: NodeField, samples: &DomainSamples, reach: f64) -> bool {
    let half = f.w.max(0.0).sqrt();
    let (lo, hi) = (f.c - half, f.c + half);
    samples.any_near_box(u, u, reach, |k| {
        let s = samples.ss[k];
        let vertical = (s - hi).max(lo - s).max(0.0);
        samples.us[k].distance_squared(u) + vertical * vertical <= reach * reach
    })
}

/// Cells (between lattice nodes) with no corner in a kept piece, nor any of the eight cells
/// around them: the dropped pieces, and any positive bubble too small for the lattice to see
/// away from the kept ones.
fn mask_of(lattice: Lattice, component: &[u32], keep: &[bool]) -> PieceMask {
    let (nx, ny) = (lattice.nx, lattice.ny);
    let (cx, cy) = (nx.saturating_sub(1).max(1), ny.saturating_sub(1).max(1));
    let kept_node = |i: usize, j: usize| {
        i < nx && j < ny && {
            let c = component[j * nx + i];
            c != NO_PIECE && keep[c as usize]
        }
    };
    let mut has_kept = vec![false; cx * cy];
    for j in 0..cy {
        for i in 0..cx {
            has_kept[j * cx + i] = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
                .iter()
                .any(|&(a, b)| kept_node(a, b));
        }
    }
    let mut dropped = vec![false; cx * cy];
    for j in 0..cy {
        for i in 0..cx {
            let near_kept = (j.saturating_sub(1)..=(j + 1).min(cy - 1))
                .any(|b| (i.saturating_sub(1)..=(i + 1).min(cx - 1)).any(|a| has_kept[b * cx + a]));
            dropped[j * cx + i] = !near_kept;
        }
    }
    PieceMask {
        origin: lattice.origin,
        cell: lattice.cell,
        nx: cx,
        ny: cy,
        dropped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_piece_without_a_sample_near_is_dropped_and_masked() {
        // Two positive discs on a 40×20 lattice at 0.01: one around a sample, one 0.25 away.
        let lattice = Lattice {
            origin: DVec2::ZERO,
            cell: 0.01,
            nx: 40,
            ny: 20,
        };
        let (a, b) = (DVec2::new(0.08, 0.1), DVec2::new(0.33, 0.1));
        let fields: Vec<NodeField> = (0..40 * 20)
            .map(|k| {
                let u = lattice.node(k % 40, k / 40);
                let w = (0.05f64.powi(2) - u.distance_squared(a))
                    .max(0.05f64.powi(2) - u.distance_squared(b))
                    .min(1e-4);
                NodeField { w, c: 0.0 }
            })
            .collect();
        let samples = DomainSamples::new(vec![a], vec![0.0], 0.05);
        let pieces = find(lattice, &fields, &samples, 0.03);
        assert_eq!((pieces.kept, pieces.dropped), (1, 1));
        assert_eq!(pieces.piece_at(a), Some(0));
        assert_eq!(pieces.piece_at(b), None);
        assert!(pieces.mask.drops(b) && !pieces.mask.drops(a));
        // The kept disc's rim, just past its outermost positive nodes, is not masked.
        assert!(!pieces.mask.drops(a + DVec2::new(0.055, 0.0)));
    }
}
