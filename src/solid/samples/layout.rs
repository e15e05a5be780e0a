//! The spline space of one cluster (DESIGN.md §4): its vertices at a spacing tied to the
//! reach, which basis functions are fitted, the quadrature lattice, and the support cells'
//! bounds.

use glam::DVec2;

use super::continuity::continuity_pairs;
use super::fit::FitParams;
use super::pieces::{DomainSamples, Lattice};
use super::system::FIXED;
use super::{CellBound, SampleSolidError};
use crate::spline::dms::DmsSpace;
use crate::spline::placement::{fill_gaps, fill_near, ghost_ring, thin_to_cap, PointGrid};

/// The knot spacing is the reach over this (at least).
pub const REACH_PER_SPACING: f64 = 2.0;

/// Rim knots: the fine fill reaches this many spacings beyond the reach.
const RIM_BAND: f64 = 1.0;

/// Holes farther than the rim band from every sample get fill vertices this many spacings
/// apart (their basis functions are fixed: only the triangles' shapes matter there).
const HOLE_SPACING: f64 = 2.5;

/// Ghost rings outside the fine vertices' hull: (offset, step along the ring, phase),
/// offsets and steps in knot spacings.
const GHOST_RINGS: [(f64, f64, f64); 2] = [(1.0, 2.0, 0.0), (4.0, 3.5, 0.5)];

/// Triangles whose clouds come within R + this many spacings of a sample are fitted.
pub(super) const FREE_BEYOND_REACH: f64 = 0.5;

/// Support-grid cells (and so tessellation roots) per knot spacing.
const CELLS_PER_SPACING: f64 = 2.0;

/// Smoothing quadrature nodes per knot spacing. The knot clouds are small (a quarter of an
/// edge at most), so the knot lines of a DMS basis come in narrow bundles along the
/// triangulation's edges where the Hessian is large; a coarse grid misses them and leaves
/// creases in c and W along the edges.
pub const NODES_PER_SPACING: f64 = 4.0;

/// The DMS space of a cluster: its vertices (thinned samples, rim knots, hole fill, ghost
/// rings), triangulated; with the counts of data knots and of the other vertices, and the
/// knot spacing used.
pub(super) fn layout(
    us: &[DVec2],
    reach: f64,
    p: &FitParams,
) -> Result<(DmsSpace, usize, usize, f64), SampleSolidError> {
    let (knots, h) = thin_to_cap(us, reach / REACH_PER_SPACING, p.max_knots);
    let mut vertices = knots.clone();
    vertices.extend(fill_near(us, &knots, h, reach + RIM_BAND * h));
    let rings: Vec<Vec<DVec2>> = GHOST_RINGS
        .iter()
        .map(|&(offset, step, phase)| ghost_ring(&vertices, offset * h, step * h, phase))
        .collect();
    vertices.extend(fill_gaps(&vertices, &rings[0], HOLE_SPACING * h));
    // Ring points within half a spacing of another vertex would make slivers.
    let mut taken = PointGrid::new(h);
    vertices.iter().for_each(|v| taken.insert(*v));
    for ring in rings {
        vertices.extend(
            ring.into_iter()
                .filter(|q| taken.nearest_within(*q, 0.5 * h).is_none()),
        );
    }
    let others = vertices.len() - knots.len();
    let count = knots.len();
    let space = DmsSpace::new(vertices, p.degree, Some(h / CELLS_PER_SPACING))?;
    Ok((space, count, others, h))
}

/// Whether some sample lies within `near` of triangle t's knot clouds (the triangle grown by
/// its largest cloud radius).
pub(super) fn triangle_is_near(
    space: &DmsSpace,
    t: usize,
    samples: &DomainSamples,
    near: f64,
) -> bool {
    let tri = space.triangles()[t].map(|i| i as usize);
    let v = tri.map(|i| space.vertices()[i]);
    let cloud = tri
        .iter()
        .flat_map(|&i| {
            let c = space.clouds().cloud(i);
            c.iter().map(move |k| k.distance(c[0]))
        })
        .fold(0.0, f64::max);
    let r = near + cloud;
    let (min, max) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
    samples.any_near_box(min, max, r, |k| {
        point_triangle_distance(samples.us[k], v) <= r
    })
}

/// Distance from `p` to the closed triangle `v` (either orientation).
pub(super) fn point_triangle_distance(p: DVec2, v: [DVec2; 3]) -> f64 {
    let side = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
    let s = [side(v[0], v[1]), side(v[1], v[2]), side(v[2], v[0])];
    if s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0) {
        return 0.0;
    }
    (0..3)
        .map(|e| {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            a.lerp(b, t).distance(p)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The lattice at spacing `g` over the free triangles' supports, and its nodes inside some
/// free triangle's support box as (row-major index, position).
pub(super) fn node_lattice(
    space: &DmsSpace,
    free: &[bool],
    g: f64,
) -> (Lattice, Vec<(usize, DVec2)>) {
    let boxes: Vec<(DVec2, DVec2)> = (0..free.len())
        .filter(|&t| free[t])
        .map(|t| space.support_bounds(t))
        .collect();
    let (min, max) = boxes.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), (lo, hi)| (a.min(*lo), b.max(*hi)),
    );
    if boxes.is_empty() {
        let lattice = Lattice {
            origin: DVec2::ZERO,
            cell: g,
            nx: 1,
            ny: 1,
        };
        return (lattice, vec![]);
    }
    let n = ((max - min) / g).ceil();
    let lattice = Lattice {
        origin: min,
        cell: g,
        nx: n.x as usize + 1,
        ny: n.y as usize + 1,
    };
    let mut marked = vec![false; lattice.nx * lattice.ny];
    for (lo, hi) in boxes {
        let a = ((lo - min) / g).floor().max(DVec2::ZERO);
        let b = ((hi - min) / g).ceil();
        for j in a.y as usize..=(b.y as usize).min(lattice.ny - 1) {
            for i in a.x as usize..=(b.x as usize).min(lattice.nx - 1) {
                marked[j * lattice.nx + i] = true;
            }
        }
    }
    let nodes = (0..marked.len())
        .filter(|&k| marked[k])
        .map(|k| (k, lattice.node(k % lattice.nx, k / lattice.nx)))
        .collect();
    (lattice, nodes)
}

/// Per basis function, its unknown, or [`FIXED`]: functions with equal blossom arguments
/// ([`continuity_pairs`]) share one unknown (every polynomial has equal coefficients there,
/// so the space still holds them all), and such a group is fixed when any of its triangles
/// is (so a fixed triangle's functions are all fixed).
pub(super) fn unknowns_of(space: &DmsSpace, free_triangles: &[bool]) -> Vec<u32> {
    let m = space.len();
    let mut parent: Vec<u32> = (0..m as u32).collect();
    pub(super) fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for (k, l) in continuity_pairs(space) {
        let (a, b) = (find(&mut parent, k), find(&mut parent, l));
        parent[a.max(b) as usize] = a.min(b);
    }
    let per = space.per_triangle();
    let mut fixed = vec![false; m];
    for k in 0..m {
        if !free_triangles[k / per] {
            let r = find(&mut parent, k as u32);
            fixed[r as usize] = true;
        }
    }
    let mut index = vec![FIXED; m];
    let mut next = 0u32;
    (0..m)
        .map(|k| {
            let r = find(&mut parent, k as u32) as usize;
            if fixed[r] {
                return FIXED;
            }
            if index[r] == FIXED {
                index[r] = next;
                next += 1;
            }
            index[r]
        })
        .collect()
}

/// Per support cell: W ≤ max of W's coefficients over the basis touching it (N ≥ 0, ΣN ≤ 1);
/// and c within [c_min, c_max] of its coefficients there, or within [min(0, c_min),
/// max(0, c_max)] near the triangulation's boundary, where ΣN may fall below 1 — so the
/// solid's s lies in the bounds.
pub(super) fn cell_bounds(space: &DmsSpace, centre: &[f64], width: &[f64]) -> Vec<CellBound> {
    let g = space.grid();
    let b = space.per_triangle();
    let rim = near_boundary(space);
    let mut out = Vec::with_capacity(g.nx * g.ny);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let (mut w_max, mut c_min, mut c_max) =
                (f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            let mut partial = false;
            for &t in g.triangles(i, j) {
                partial |= rim[t as usize];
                for k in t as usize * b..(t as usize + 1) * b {
                    w_max = w_max.max(width[k]);
                    c_min = c_min.min(centre[k]);
                    c_max = c_max.max(centre[k]);
                }
            }
            if partial || !c_min.is_finite() {
                (c_min, c_max) = (c_min.min(0.0), c_max.max(0.0));
            }
            // Rounding in the sums of a DMS function stays well inside this slack.
            let w_max = if w_max > 0.0 {
                w_max * (1.0 + 1e-9)
            } else {
                w_max
            };
            let r = w_max.max(0.0).sqrt();
            let slack = 1e-12 + 1e-9 * c_min.abs().max(c_max.abs());
            out.push(CellBound {
                w_max,
                s_min: c_min - r - slack,
                s_max: c_max + r + slack,
            });
        }
    }
    out
}

/// Triangles within two vertex rings of the triangulation's boundary: the only ones whose
/// supports may reach where the basis sums to less than one (the ghost rings keep that far
/// from the samples).
pub(super) fn near_boundary(space: &DmsSpace) -> Vec<bool> {
    let tris = space.triangles();
    let mut uses: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    for t in tris {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut marked = vec![false; space.vertices().len()];
    for (&(a, b), &n) in &uses {
        if n == 1 {
            marked[a as usize] = true;
            marked[b as usize] = true;
        }
    }
    // One more ring: every vertex of a triangle at the boundary.
    let touching: Vec<bool> = tris
        .iter()
        .map(|t| t.iter().any(|&v| marked[v as usize]))
        .collect();
    for (t, &touch) in tris.iter().zip(&touching) {
        if touch {
            t.iter().for_each(|&v| marked[v as usize] = true);
        }
    }
    tris.iter()
        .map(|t| t.iter().any(|&v| marked[v as usize]))
        .collect()
}
