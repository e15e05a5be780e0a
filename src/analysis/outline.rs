//! The outline of a solid in a 2-D diagram: the boundary of the set of all its points mapped
//! into the diagram (for the binary diagrams Cr# against Mg# and Fe3# against Mg#, whose maps
//! from the prism are not linear).
//!
//! The image of a closed solid is the image of its surface, so the triangles of a tessellation
//! mapped vertex by vertex cover it. A mapped triangle is drawn with straight edges, which is
//! within about a cell of the true (curved) image once it spans at most
//! [`MAX_MAPPED_CELLS`] cells; larger ones are split in four in the prism until they do (near
//! the Fe³⁺ corner, where Cr# divides by 1 − Fe3#, a small triangle spans much of the
//! diagram). They are rasterized into a grid of cells over the unit square (a cell is in when
//! its centre lies in some mapped triangle), and the grid's boundary is traced by marching
//! squares at half height between cell centres: closed polylines in the diagram's
//! coordinates, accurate to about a cell.
//!
//! No composition lies outside the prism: a diagram outlines the solid clipped to it. Each
//! triangle is clipped to the prism's five faces before it is mapped, and the caps the faces
//! put on the clipped solid are added where their images are more than the diagram's edges:
//! the face Fe3# = 0 in Cr# against Mg#, the faces Cr# = 0 and Cr# = 1 in Fe3# against Mg#
//! (where a solid wraps the Fe³⁺ corner, from one face to the other, no surface is there to
//! map). And the Fe³⁺ corner's edge (Fe3# = 1) is a line of the prism but every Cr# of the
//! diagram, so where a solid holds it, the whole Cr# range at that Mg# is its image. The caps
//! and the edge are decided at the cells' centres by the solid's exact inside test.

use std::collections::HashMap;

use glam::{DVec2, DVec3};

use crate::composition::Ratios;
use crate::solid::clip::ConvexPolyhedron;
use crate::solid::{Aabb, TriangleMesh};

/// How far inside the prism (as a ratio) its faces are tested for lying in a solid: off the
/// prism's boundary, well below any solid's size.
const CAP_INSET: f64 = 1e-7;
/// How far beyond a mesh's bounds (prism units) the solid may reach (its chordal error, with
/// room to spare).
const CAP_SLACK: f64 = 0.01;
/// The most cells a mapped triangle may span (its bounding box's longer side) before it is
/// split.
pub const MAX_MAPPED_CELLS: f64 = 2.0;
/// How often a triangle may be split in four (4⁸ pieces at most).
const MAX_SPLITS: u32 = 8;

/// Cells a side of the grid the outlines are traced on (a diagram in a terminal shows about
/// 100 braille dots across).
pub const OUTLINE_RES: usize = 256;

/// The diagrams' axes, each a fraction in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiagramAxes {
    /// x = Mg# = 1 − Fe2#, y = Cr#.
    CrMg,
    /// x = Mg#, y = Fe3#.
    Fe3Mg,
}

impl DiagramAxes {
    /// The point of the diagram a composition falls on.
    pub fn of_ratios(self, r: Ratios) -> DVec2 {
        let mg = 1.0 - r.fe2_num;
        match self {
            DiagramAxes::CrMg => DVec2::new(mg, r.cr_num),
            DiagramAxes::Fe3Mg => DVec2::new(mg, r.fe3_num),
        }
    }

    /// The axis names (x, y).
    pub fn names(self) -> (&'static str, &'static str) {
        match self {
            DiagramAxes::CrMg => ("Mg#", "Cr#"),
            DiagramAxes::Fe3Mg => ("Mg#", "Fe3#"),
        }
    }

    /// The cells of a `res`-a-side grid of this diagram that the solid bounded by `mesh`,
    /// clipped to the prism, covers: the image of its surface in the prism, and of the caps the
    /// prism's faces put on it where they map onto more than a line (see the module's notes);
    /// `contains` is the solid's inside test, which decides the caps at the cells' centres.
    pub fn cover(
        self,
        mesh: &TriangleMesh,
        contains: impl Fn(DVec3) -> bool,
        res: usize,
    ) -> CoverGrid {
        let mut grid = CoverGrid::empty(res);
        // On the prism's faces the ratios are in [0, 1] but for rounding.
        let map = |p: DVec3| {
            let r = Ratios::from_prism(p);
            let clamped = Ratios {
                cr_num: r.cr_num.clamp(0.0, 1.0),
                fe3_num: r.fe3_num.clamp(0.0, 1.0),
                fe2_num: r.fe2_num.clamp(0.0, 1.0),
            };
            Some(self.of_ratios(clamped))
        };
        let prism = ConvexPolyhedron::prism();
        for t in &mesh.triangles {
            let corners = t.map(|k| mesh.positions[k as usize]);
            let clipped = clip_triangle(&corners, &prism);
            for k in 1..clipped.len().saturating_sub(1) {
                grid.cover_mapped(&map, [clipped[0], clipped[k], clipped[k + 1]], 0);
            }
        }
        // The caps: the third ratio at an end of its range, a hair inside the prism. Only
        // where the solid's bounds reach is the (slower) inside test asked.
        let bounds = Aabb::from_points(&mesh.positions);
        let reach = |p: DVec3| {
            let slack = DVec3::splat(CAP_SLACK);
            p.cmpge(bounds.min - slack).all() && p.cmple(bounds.max + slack).all()
        };
        let n = grid.res;
        for third in [CAP_INSET, 1.0 - CAP_INSET] {
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                    let r = match self {
                        // Fe3# = 0 maps onto the diagram; Fe3# = 1 is the Fe³⁺ corner's edge,
                        // where the solid's every Cr# is at that Mg#.
                        DiagramAxes::CrMg => Ratios {
                            cr_num: y,
                            fe3_num: third,
                            fe2_num: 1.0 - x,
                        },
                        // Cr# = 0 and Cr# = 1.
                        DiagramAxes::Fe3Mg => Ratios {
                            cr_num: third,
                            fe3_num: y,
                            fe2_num: 1.0 - x,
                        },
                    };
                    let p = r.to_prism();
                    if !grid.cells[j * n + i] && reach(p) && contains(p) {
                        grid.cells[j * n + i] = true;
                    }
                }
            }
        }
        grid
    }
}

/// The part of a triangle inside `region` (the prism), as a convex polygon (Sutherland–Hodgman against
/// each face); empty when none of it is.
fn clip_triangle(corners: &[DVec3; 3], region: &ConvexPolyhedron) -> Vec<DVec3> {
    let mut polygon: Vec<DVec3> = corners.to_vec();
    for face in region.faces() {
        if polygon.is_empty() {
            break;
        }
        // Positive inside.
        let side = |p: DVec3| -face.distance(p);
        let mut out = Vec::with_capacity(polygon.len() + 2);
        for (k, &a) in polygon.iter().enumerate() {
            let b = polygon[(k + 1) % polygon.len()];
            let (sa, sb) = (side(a), side(b));
            if sa >= 0.0 {
                out.push(a);
            }
            if (sa >= 0.0) != (sb >= 0.0) {
                out.push(a + (b - a) * (sa / (sa - sb)));
            }
        }
        polygon = out;
    }
    polygon
}

/// Which cells of a `res` × `res` grid over the unit square a mesh mapped by `map` covers.
#[derive(Debug, Clone, PartialEq)]
pub struct CoverGrid {
    pub res: usize,
    /// Row-major, row 0 at y = 0.
    pub cells: Vec<bool>,
}

impl CoverGrid {
    /// No cell covered.
    pub fn empty(res: usize) -> CoverGrid {
        let res = res.max(1);
        CoverGrid {
            res,
            cells: vec![false; res * res],
        }
    }

    /// Rasterizes every triangle of `mesh` mapped by `map` (split where it spans more than
    /// [`MAX_MAPPED_CELLS`]): a cell is covered when its centre lies in (or on the edge of) a
    /// mapped triangle. Triangles with a corner that `map` does not map (`None`), and mapped
    /// triangles of no area, cover nothing; parts outside the unit square are left out.
    pub fn of_mesh(
        mesh: &TriangleMesh,
        map: impl Fn(DVec3) -> Option<DVec2>,
        res: usize,
    ) -> CoverGrid {
        let mut grid = CoverGrid::empty(res);
        for t in &mesh.triangles {
            grid.cover_mapped(&map, t.map(|k| mesh.positions[k as usize]), 0);
        }
        grid
    }

    /// Covers the image of the triangle `t` under `map`, split in four (at its edges'
    /// midpoints) while its image spans more than [`MAX_MAPPED_CELLS`].
    fn cover_mapped(&mut self, map: &impl Fn(DVec3) -> Option<DVec2>, t: [DVec3; 3], splits: u32) {
        let n = self.res as f64;
        let [Some(a), Some(b), Some(c)] = t.map(|p| map(p).map(|q| q * n)) else {
            return;
        };
        let span = a.max(b).max(c) - a.min(b).min(c);
        if span.max_element() > MAX_MAPPED_CELLS && splits < MAX_SPLITS {
            let [p, q, r] = t;
            let (pq, qr, rp) = ((p + q) * 0.5, (q + r) * 0.5, (r + p) * 0.5);
            for piece in [[p, pq, rp], [pq, q, qr], [rp, qr, r], [pq, qr, rp]] {
                self.cover_mapped(map, piece, splits + 1);
            }
            return;
        }
        cover_triangle(&mut self.cells, self.res, a, b, c);
    }

    pub fn get(&self, i: i64, j: i64) -> bool {
        let n = self.res as i64;
        (0..n).contains(&i) && (0..n).contains(&j) && self.cells[(j * n + i) as usize]
    }

    /// The covered area (cells × cell area).
    pub fn area(&self) -> f64 {
        self.cells.iter().filter(|&&c| c).count() as f64 / (self.res * self.res) as f64
    }

    /// The boundary of the covered cells: closed polylines (first point repeated at the end)
    /// in unit-square coordinates, running half-way between covered and uncovered centres.
    pub fn outline(&self) -> Vec<Vec<DVec2>> {
        let n = self.res as i64;
        // Edge midpoints between sample (i, j) and its right or upper neighbour, keyed on the
        // doubled coordinates so that the two squares sharing an edge meet at one key.
        let mut segments: Vec<[(i64, i64); 2]> = Vec::new();
        for j in -1..n {
            for i in -1..n {
                let (bl, br, tr, tl) = (
                    self.get(i, j),
                    self.get(i + 1, j),
                    self.get(i + 1, j + 1),
                    self.get(i, j + 1),
                );
                let bottom = (2 * i + 1, 2 * j);
                let right = (2 * i + 2, 2 * j + 1);
                let top = (2 * i + 1, 2 * j + 2);
                let left = (2 * i, 2 * j + 1);
                let case = (bl as u8) | (br as u8) << 1 | (tr as u8) << 2 | (tl as u8) << 3;
                // Saddles (5, 10) keep the covered corners apart (the rasterized cells meet
                // only at a corner).
                let pairs: &[[(i64, i64); 2]] = match case {
                    1 | 14 => &[[left, bottom]],
                    2 | 13 => &[[bottom, right]],
                    3 | 12 => &[[left, right]],
                    4 | 11 => &[[right, top]],
                    6 | 9 => &[[bottom, top]],
                    7 | 8 => &[[left, top]],
                    5 => &[[left, bottom], [right, top]],
                    10 => &[[bottom, right], [left, top]],
                    _ => &[],
                };
                segments.extend_from_slice(pairs);
            }
        }
        let point = |(x2, y2): (i64, i64)| {
            // Doubled sample coordinates; sample i sits at (i + ½)/res.
            DVec2::new(
                (x2 as f64 * 0.5 + 0.5) / self.res as f64,
                (y2 as f64 * 0.5 + 0.5) / self.res as f64,
            )
        };
        chain(&segments)
            .into_iter()
            .map(|keys| keys.into_iter().map(point).collect())
            .collect()
    }
}

/// Sets the cells whose centres (i + ½, j + ½) lie in the triangle abc (grid units).
fn cover_triangle(cells: &mut [bool], res: usize, a: DVec2, b: DVec2, c: DVec2) {
    let area = (b - a).perp_dot(c - a);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    let lo = a.min(b).min(c);
    let hi = a.max(b).max(c);
    let n = res as f64;
    let (i0, i1) = (
        (lo.x - 0.5).ceil().max(0.0),
        (hi.x - 0.5).floor().min(n - 1.0),
    );
    let (j0, j1) = (
        (lo.y - 0.5).ceil().max(0.0),
        (hi.y - 0.5).floor().min(n - 1.0),
    );
    if !(i0 <= i1 && j0 <= j1) {
        return;
    }
    // Inclusive barycentric test, the sign of the triangle's area folded in; a centre on an
    // edge shared by two triangles is covered by both, which is what a union wants.
    let tolerance = -1e-9 * area.abs();
    for j in j0 as usize..=j1 as usize {
        for i in i0 as usize..=i1 as usize {
            let p = DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
            let w = [
                (c - b).perp_dot(p - b),
                (a - c).perp_dot(p - c),
                (b - a).perp_dot(p - a),
            ];
            if w.iter().all(|&w| w * area.signum() >= tolerance) {
                cells[j * res + i] = true;
            }
        }
    }
}

/// Joins segments that share end points into closed chains (each point of a marching-squares
/// boundary is the end of exactly two segments).
fn chain(segments: &[[(i64, i64); 2]]) -> Vec<Vec<(i64, i64)>> {
    let mut at: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, s) in segments.iter().enumerate() {
        at.entry(s[0]).or_default().push(k);
        at.entry(s[1]).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut chains = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let [first, mut end] = segments[start];
        let mut keys = vec![first, end];
        while end != first {
            let next = at[&end].iter().copied().find(|&k| !used[k]);
            let Some(k) = next else { break };
            used[k] = true;
            end = if segments[k][0] == end {
                segments[k][1]
            } else {
                segments[k][0]
            };
            keys.push(end);
        }
        chains.push(keys);
    }
    chains
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::composition::prism::FE3;
    use crate::solid::shapes::icosphere;

    /// The area a closed polyline encloses (shoelace, absolute).
    fn enclosed(poly: &[DVec2]) -> f64 {
        poly.windows(2)
            .map(|w| w[0].perp_dot(w[1]))
            .sum::<f64>()
            .abs()
            * 0.5
    }

    #[test]
    fn a_sphere_seen_along_z_outlines_a_disc() {
        let (centre, r) = (DVec3::new(0.5, 0.4, 0.5), 0.25);
        let mesh = icosphere(4, centre, r);
        let grid = CoverGrid::of_mesh(&mesh, |p| Some(DVec2::new(p.x, p.y)), 128);
        let disc = std::f64::consts::PI * r * r;
        assert!((grid.area() / disc - 1.0).abs() < 0.02, "{}", grid.area());
        let outline = grid.outline();
        assert_eq!(outline.len(), 1, "one closed curve");
        let poly = &outline[0];
        assert_eq!(poly.first(), poly.last());
        assert!((enclosed(poly) / disc - 1.0).abs() < 0.02);
        for p in poly {
            let d = (*p - DVec2::new(centre.x, centre.y)).length();
            assert!((d - r).abs() < 1.5 / 128.0, "{p} at {d}");
        }
    }

    #[test]
    fn two_solids_give_two_curves_and_a_hole_gives_an_inner_one() {
        let mut mesh = icosphere(3, DVec3::new(0.25, 0.5, 0.5), 0.1);
        mesh.append(&icosphere(3, DVec3::new(0.75, 0.5, 0.5), 0.1));
        let grid = CoverGrid::of_mesh(&mesh, |p| Some(DVec2::new(p.x, p.y)), 64);
        assert_eq!(grid.outline().len(), 2);
        // A ring of cells (a square with a hole): an outer and an inner boundary.
        let mut ring = CoverGrid {
            res: 8,
            cells: vec![false; 64],
        };
        for j in 2..6 {
            for i in 2..6 {
                ring.cells[j * 8 + i] = !(3..5).contains(&i) || !(3..5).contains(&j);
            }
        }
        let curves = ring.outline();
        assert_eq!(curves.len(), 2);
        assert!(curves.iter().all(|c| c.first() == c.last()));
    }

    #[test]
    fn diagram_axes_read_the_ratios() {
        let r = Ratios {
            cr_num: 0.6,
            fe3_num: 0.1,
            fe2_num: 0.5,
        };
        assert_eq!(DiagramAxes::CrMg.of_ratios(r), DVec2::new(0.5, 0.6));
        assert_eq!(DiagramAxes::Fe3Mg.of_ratios(r), DVec2::new(0.5, 0.1));
    }

    #[test]
    fn triangles_are_clipped_to_the_prism() {
        // Half in, half beyond the Al–Cr face (y < 0): the part inside is a triangle's half.
        let t = [
            DVec3::new(0.2, -0.1, 0.5),
            DVec3::new(0.6, -0.1, 0.5),
            DVec3::new(0.4, 0.1, 0.5),
        ];
        let prism = ConvexPolyhedron::prism();
        let part = clip_triangle(&t, &prism);
        assert_eq!(part.len(), 3);
        assert!(part.iter().all(|p| p.y >= -1e-15));
        let area = (part[1] - part[0]).cross(part[2] - part[0]).length() * 0.5;
        assert!((area - 0.01).abs() < 1e-12, "{area}");
        // Wholly outside: nothing.
        let out = t.map(|p| p + DVec3::new(0.0, 0.0, 2.0));
        assert!(clip_triangle(&out, &prism).is_empty());
    }

    #[test]
    fn a_solid_on_the_fe3_corner_covers_every_cr_number() {
        // A sphere about the Fe³⁺ edge at mid height: at its Mg# every Cr# is a composition of
        // it, though its surface inside the prism maps only near Cr# 0 and 1.
        let centre = DVec3::new(FE3.x, FE3.y, 0.5);
        let mesh = icosphere(4, centre, 0.05);
        let grid = DiagramAxes::CrMg.cover(&mesh, |p| p.distance(centre) < 0.05, 64);
        let column = (0.5 * 64.0) as i64;
        assert!((0..64).all(|j| grid.get(column, j)), "the column at Mg# ½");
        assert!(!grid.get(column - 8, 32), "Mg# beyond the sphere");
    }

    #[test]
    fn an_empty_mesh_has_no_outline() {
        let grid = CoverGrid::of_mesh(&TriangleMesh::default(), |p| Some(DVec2::new(p.x, p.y)), 16);
        assert_eq!(grid.area(), 0.0);
        assert!(grid.outline().is_empty());
    }
}
