//! One cluster's part of a sample solid: the solid {(u, s) : (s − c(u))² ≤ W̃(u), W̃(u) > 0}
//! over the cluster's own domain plane (DESIGN.md §4, one plane per cluster).
//!
//! W̃ is the fitted W with its dropped pieces masked ([`PieceMask`], [`super::pieces`]): W̃ = −W on them, so W̃
//! is continuous (W = 0 on a piece's rim) and negative there, and every query — inside,
//! crossings, tessellation, bounds — sees the same solid.

use std::cell::RefCell;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::pieces::Pieces;
use super::reach::Grid3;
use super::{CellBound, DomainFrame, Field};
use crate::spline::dms::{DmsScratch, DmsSpace};

thread_local! {
    static SCRATCH: RefCell<DmsScratch> = RefCell::new(DmsScratch::default());
}

/// Where W's dropped pieces lie: cells of the domain lattice (the fit's quadrature nodes
/// are their corners) whose W is negated.
///
/// # Guarantees
/// A cell is dropped only if no corner of it or of the eight cells around it belongs to a
/// kept piece ([`super::pieces`]); outside the lattice nothing is dropped (W < 0 there for
/// certain, see [`super::fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PieceMask {
    pub origin: DVec2,
    /// Lattice spacing, domain units.
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
    /// Row-major, nx × ny.
    pub dropped: Vec<bool>,
}

impl PieceMask {
    /// Whether domain point u lies in a dropped cell.
    pub fn drops(&self, u: DVec2) -> bool {
        let q = ((u - self.origin) / self.cell).floor();
        q.x >= 0.0
            && q.y >= 0.0
            && (q.x as usize) < self.nx
            && (q.y as usize) < self.ny
            && self.dropped[q.y as usize * self.nx + q.x as usize]
    }
}

/// A closed solid over one cluster's domain plane; a [`super::SampleSolid`] is the union
/// of these.
pub struct ClusterSolid {
    pub(super) frame: DomainFrame,
    pub(super) space: DmsSpace,
    /// DMS coefficients of c and W (every basis function; those far from the samples are
    /// fixed, see [`super::fit`]).
    pub(super) centre: Vec<f64>,
    pub(super) width: Vec<f64>,
    /// The kept pieces, and the mask of the dropped ones.
    pub(super) pieces: Pieces,
    pub(super) cells: Vec<CellBound>,
    /// Domain points of the samples inside the solid: the tessellation finds the solid
    /// around each, however small.
    pub(super) seeds: Vec<DVec2>,
    /// Indices of the cluster's samples in the solid's distinct points.
    pub(super) members: Vec<usize>,
}

impl ClusterSolid {
    pub fn frame(&self) -> &DomainFrame {
        &self.frame
    }

    pub fn space(&self) -> &DmsSpace {
        &self.space
    }

    /// Indices of this cluster's samples among [`super::SampleSolid::distinct_points`].
    pub fn members(&self) -> &[usize] {
        &self.members
    }

    /// The kept pieces of this cluster's solid.
    pub fn pieces(&self) -> &Pieces {
        &self.pieces
    }

    fn masked(&self, u: DVec2, field: Field) -> Field {
        if field.w > 0.0 && self.pieces.mask.drops(u) {
            Field {
                w: -field.w,
                grad_w: -field.grad_w,
                ..field
            }
        } else {
            field
        }
    }

    /// c and W̃ at domain point u (values and gradients).
    pub(crate) fn field(&self, u: DVec2) -> Field {
        let field = SCRATCH.with(|s| {
            let [(c, grad_c), (w, grad_w)] =
                self.space
                    .evaluate(u, [&self.centre, &self.width], &mut s.borrow_mut());
            Field {
                w,
                grad_w,
                c,
                grad_c,
            }
        });
        self.masked(u, field)
    }

    /// Fields at many domain points (the batch evaluator).
    pub(crate) fn fields(&self, points: &[DVec2]) -> Vec<Field> {
        self.space
            .evaluate_many(points, [&self.centre, &self.width])
            .into_iter()
            .zip(points)
            .map(|([(c, grad_c), (w, grad_w)], u)| {
                self.masked(
                    *u,
                    Field {
                        w,
                        grad_w,
                        c,
                        grad_c,
                    },
                )
            })
            .collect()
    }

    /// Centre c(u) and squared half-width W̃(u) at domain point u.
    pub fn centre_and_width(&self, u: DVec2) -> (f64, f64) {
        let f = self.field(u);
        (f.c, f.w)
    }

    /// F(p) = W̃(u) − (s − c(u))² at a prism point (positive inside).
    pub fn implicit(&self, p: DVec3) -> f64 {
        let (u, s) = self.frame.to_domain(p);
        self.field(u).f(s)
    }

    /// Whether prism point `p` is inside: W̃ > 0 and F ≥ 0.
    pub fn contains(&self, p: DVec3) -> bool {
        let (u, s) = self.frame.to_domain(p);
        let f = self.field(u);
        f.w > 0.0 && f.f(s) >= 0.0
    }

    /// The bound of support cell (i, j), or `None` outside the grid.
    pub(crate) fn cell_bound(&self, i: usize, j: usize) -> Option<&CellBound> {
        let g = self.space.grid();
        (i < g.nx && j < g.ny).then(|| &self.cells[j * g.nx + i])
    }
}

/// A box in the prism: centre, orthonormal axes and half extents along them.
#[derive(Debug, Clone, Copy)]
struct CellBox {
    centre: DVec3,
    axes: [DVec3; 3],
    half: DVec3,
}

impl CellBox {
    /// Radius of the sphere around it.
    fn radius(&self) -> f64 {
        self.half.length()
    }

    /// Whether two boxes overlap (closed), by the separating-axis test on their face normals
    /// and the cross products of their edges.
    fn overlaps(&self, o: &CellBox) -> bool {
        let d = o.centre - self.centre;
        let extent = |b: &CellBox, axis: DVec3| {
            (0..3)
                .map(|k| b.half[k] * b.axes[k].dot(axis).abs())
                .sum::<f64>()
        };
        let separated = |axis: DVec3| {
            let l = axis.length();
            l > 1e-12 && d.dot(axis).abs() > extent(self, axis) + extent(o, axis) + 1e-12 * l
        };
        let mut axes: Vec<DVec3> = self.axes.iter().chain(&o.axes).copied().collect();
        for a in self.axes {
            for b in o.axes {
                axes.push(a.cross(b));
            }
        }
        !axes.into_iter().any(separated)
    }
}

/// Points per box side (u₁, u₂, s) where two clusters' boxes overlap.
const BOX_SAMPLES: [usize; 3] = [5, 5, 9];

/// Whether a point of lattice [`BOX_SAMPLES`] in `cell` (a box of `own`) is inside both
/// `own` and `other`.
fn shared_point(cell: &CellBox, own: &ClusterSolid, other: &ClusterSolid) -> bool {
    let at = |k: usize, n: usize| -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
    let [nx, ny, ns] = BOX_SAMPLES;
    (0..nx * ny * ns).any(|q| {
        let (i, j, l) = (q % nx, (q / nx) % ny, q / (nx * ny));
        let p = cell.centre
            + cell.axes[0] * (cell.half.x * at(i, nx))
            + cell.axes[1] * (cell.half.y * at(j, ny))
            + cell.axes[2] * (cell.half.z * at(l, ns));
        own.contains(p) && other.contains(p)
    })
}

impl ClusterSolid {
    /// The boxes that certainly hold this solid: each active support cell's domain square
    /// times its certified s-range ([`CellBound`]).
    fn cell_boxes(&self) -> Vec<CellBox> {
        let g = self.space.grid();
        let mut out = Vec::new();
        for j in 0..g.ny {
            for i in 0..g.nx {
                let b = &self.cells[j * g.nx + i];
                if b.active() {
                    let centre = g.cell_min(i, j) + DVec2::splat(0.5 * g.cell);
                    out.push(CellBox {
                        centre: self.frame.to_prism(centre, 0.5 * (b.s_min + b.s_max)),
                        axes: self.frame.axes,
                        half: DVec3::new(0.5 * g.cell, 0.5 * g.cell, 0.5 * (b.s_max - b.s_min)),
                    });
                }
            }
        }
        out
    }
}

/// Groups of clusters whose solids meet, joined transitively: where two clusters' certified
/// cell boxes ([`CellBound`]) overlap, each box is sampled on a [`BOX_SAMPLES`] lattice and
/// the clusters meet if a point is inside both solids. (A meeting thinner than that lattice
/// is missed; its only effect would be a winding number of 2 there, which the renderer and
/// every inside test read as inside.) Each group lists
/// cluster indices in ascending order; groups are ordered by their first cluster, and a
/// cluster alone is a group of one.
pub(super) fn meeting(clusters: &[&ClusterSolid]) -> Vec<Vec<usize>> {
    let per: Vec<Vec<CellBox>> = clusters.par_iter().map(|c| c.cell_boxes()).collect();
    let (mut boxes, mut owner) = (Vec::new(), Vec::new());
    for (c, list) in per.into_iter().enumerate() {
        owner.extend(std::iter::repeat_n(c, list.len()));
        boxes.extend(list);
    }
    let mut parent: Vec<usize> = (0..clusters.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let widest = boxes.iter().map(CellBox::radius).fold(0.0f64, f64::max);
    if clusters.len() > 1 && widest > 0.0 {
        let centres: Vec<DVec3> = boxes.iter().map(|b| b.centre).collect();
        let grid = Grid3::new(&centres, 2.0 * widest);
        for (k, bk) in boxes.iter().enumerate() {
            grid.for_each_near(bk.centre, |j| {
                let (a, b) = (owner[k], owner[j]);
                if a < b
                    && bk.centre.distance(boxes[j].centre) <= bk.radius() + boxes[j].radius()
                    && bk.overlaps(&boxes[j])
                    && (shared_point(bk, clusters[a], clusters[b])
                        || shared_point(&boxes[j], clusters[b], clusters[a]))
                {
                    let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                    if ra != rb {
                        parent[ra.max(rb)] = ra.min(rb);
                    }
                }
            });
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![usize::MAX; clusters.len()];
    for c in 0..clusters.len() {
        let r = find(&mut parent, c);
        if slot[r] == usize::MAX {
            slot[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[slot[r]].push(c);
    }
    groups
}
