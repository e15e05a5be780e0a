//! Triangle setup: clip, project, snap once, cull zero snapped area, record facing, and prepare
//! the integer edge functions with the top-left rule (DESIGN.md §6).
//!
//! # The coverage rule
//! With vertices in positive order (twice the snapped area `area2 > 0`, y down), edge k runs from
//! vertex k+1 to vertex k+2 and its edge function E_k(p) = d × (p − v_{k+1}), d = v_{k+2} − v_{k+1},
//! is ≥ 0 on the triangle's side (E_k is also the unnormalised barycentric weight of vertex k). A
//! pixel centre p is covered when every E_k(p) > 0, or = 0 on an edge that *owns* its points:
//! d.y > 0, or d.y = 0 and d.x > 0. This is the top-left rule of this orientation; it equals
//! testing the point moved by the infinitesimal (−ε, ε²), so a centre on an edge shared by two
//! triangles, or on a vertex of a fan, is covered by exactly one of them.

use glam::DVec4;
use rayon::prelude::*;

use super::clip::{ClipSpace, ScreenVertex};
use super::fixed::{self, Fx8};
use crate::solid::TriangleMesh;

/// A triangle ready for coverage.
///
/// # Guarantees
/// `area2 > 0` with `v` in positive order, rotated so the vertex least by (y, x) comes first
/// (the same triangle from any solid or vertex rotation has the same setup, bit for bit);
/// `x0..=x1`, `y0..=y1` is non-empty and inside the viewport.
#[derive(Debug, Clone, Copy)]
pub struct TriSetup {
    pub x: [Fx8; 3],
    pub y: [Fx8; 3],
    /// Depth interpolants of the vertices (see [`ScreenVertex::z`]).
    pub z: [f64; 3],
    /// Twice the snapped area, in Fx8² units.
    pub area2: i64,
    /// 1 where edge k does not own the centres on it (they need E_k > 0), else 0.
    pub bias: [i64; 3],
    /// Pixel columns and rows whose centres may be covered (inclusive).
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
    /// Which solid (its channel), and whether the ray enters it here (the triangle faces the
    /// viewer, counter-clockwise as seen).
    pub solid: u32,
    pub entering: bool,
    /// The source triangle: its index in the concatenation of all meshes.
    pub tag: u32,
}

impl TriSetup {
    /// Edge function k at the snapped point (px, py); exact.
    #[inline]
    pub fn edge(&self, k: usize, px: Fx8, py: Fx8) -> i64 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (self.x[b] - self.x[a], self.y[b] - self.y[a]);
        dx * (py - self.y[a]) - dy * (px - self.x[a])
    }

    /// The edge-function steps (per pixel to the right, per pixel down) of edge k.
    #[inline]
    pub fn steps(&self, k: usize) -> (i64, i64) {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        (
            -(self.y[b] - self.y[a]) * fixed::ONE,
            (self.x[b] - self.x[a]) * fixed::ONE,
        )
    }

    /// The depth interpolant at a point with edge functions `e` (barycentric weights × area2).
    #[inline]
    pub fn interpolant(&self, e: [i64; 3]) -> f64 {
        (e[0] as f64 * self.z[0] + e[1] as f64 * self.z[1] + e[2] as f64 * self.z[2])
            / self.area2 as f64
    }
}

/// Pixel size of the target image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    pub width: u32,
    pub height: u32,
}

/// Sets up a triangle of snapped vertices; `None` when its snapped area is zero or it covers
/// no pixel centre of the viewport (by its bounds).
pub fn setup(v: [ScreenVertex; 3], solid: u32, tag: u32, viewport: Viewport) -> Option<TriSetup> {
    let area2 = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    if area2 == 0 {
        return None;
    }
    // Seen counter-clockwise (outward, facing the viewer) is negative with y down.
    let entering = area2 < 0;
    let mut v = v;
    if entering {
        v.swap(1, 2);
    }
    let first = (0..3).min_by_key(|&i| (v[i].y, v[i].x)).unwrap_or(0);
    v.rotate_left(first);
    let (minx, maxx) = (v.iter().map(|p| p.x).min()?, v.iter().map(|p| p.x).max()?);
    let (miny, maxy) = (v.iter().map(|p| p.y).min()?, v.iter().map(|p| p.y).max()?);
    let x0 = fixed::first_centre_at_or_after(minx).max(0);
    let x1 = fixed::last_centre_at_or_before(maxx).min(viewport.width as i64 - 1);
    let y0 = fixed::first_centre_at_or_after(miny).max(0);
    let y1 = fixed::last_centre_at_or_before(maxy).min(viewport.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let bias = [0, 1, 2].map(|k| {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (v[b].x - v[a].x, v[b].y - v[a].y);
        i64::from(!(dy > 0 || (dy == 0 && dx > 0)))
    });
    Some(TriSetup {
        x: v.map(|p| p.x),
        y: v.map(|p| p.y),
        z: v.map(|p| p.z),
        area2: area2.abs(),
        bias,
        x0: x0 as u32,
        x1: x1 as u32,
        y0: y0 as u32,
        y1: y1 as u32,
        solid,
        entering,
        tag,
    })
}

/// Sets up every triangle of `mesh` for solid `solid`; tags start at `tag_base`. Vertices are
/// transformed and snapped once each (shared vertices are bit-identical); triangles that
/// leave the clip planes are clipped and fanned. The order of the output follows the mesh's
/// triangle order.
pub fn setup_mesh(
    clip: &ClipSpace,
    mesh: &TriangleMesh,
    solid: u32,
    tag_base: u32,
    viewport: Viewport,
) -> Vec<TriSetup> {
    let screen: Vec<Option<ScreenVertex>> = mesh
        .positions
        .par_iter()
        .with_min_len(4096)
        .map(|&p| {
            let h = clip.to_clip(p);
            clip.inside(h).then(|| clip.project(h))
        })
        .collect();
    let nv = mesh.positions.len();
    mesh.triangles
        .par_iter()
        .with_min_len(2048)
        .enumerate()
        .flat_map_iter(|(t, tri)| {
            let tag = tag_base + t as u32;
            if tri.iter().any(|&i| i as usize >= nv) {
                return Setups::One(None);
            }
            if let [Some(a), Some(b), Some(c)] = tri.map(|i| screen[i as usize]) {
                return Setups::One(setup([a, b, c], solid, tag, viewport));
            }
            let h: [DVec4; 3] = tri.map(|i| clip.to_clip(mesh.positions[i as usize]));
            let poly = clip.clip(h);
            let p: Vec<ScreenVertex> = poly.vertices().iter().map(|&h| clip.project(h)).collect();
            let fan: Vec<TriSetup> = (1..p.len().saturating_sub(1))
                .filter_map(|i| setup([p[0], p[i], p[i + 1]], solid, tag, viewport))
                .collect();
            Setups::Many(fan.into_iter())
        })
        .collect()
}

/// The setups one triangle yields: one, or a fan after clipping.
enum Setups {
    One(Option<TriSetup>),
    Many(std::vec::IntoIter<TriSetup>),
}

impl Iterator for Setups {
    type Item = TriSetup;
    fn next(&mut self) -> Option<TriSetup> {
        match self {
            Setups::One(s) => s.take(),
            Setups::Many(v) => v.next(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sv(x: f64, y: f64) -> ScreenVertex {
        ScreenVertex {
            x: fixed::snap(x),
            y: fixed::snap(y),
            z: 1.0,
        }
    }

    const VP: Viewport = Viewport {
        width: 8,
        height: 8,
    };

    #[test]
    fn zero_snapped_area_is_culled() {
        // Collinear after snapping: the middle vertex is off the line by less than 1/512 px.
        assert!(setup([sv(1.0, 1.0), sv(3.0, 3.0 + 1e-4), sv(5.0, 5.0)], 0, 0, VP).is_none());
        assert!(setup([sv(1.0, 1.0), sv(1.0, 1.0), sv(5.0, 2.0)], 0, 0, VP).is_none());
        // Entirely outside the viewport's centres.
        assert!(setup([sv(-3.0, 1.0), sv(-1.0, 1.0), sv(-2.0, 5.0)], 0, 0, VP).is_none());
    }

    #[test]
    fn setup_is_canonical_and_faces_the_right_way() {
        let (a, b, c) = (sv(1.0, 1.0), sv(6.0, 1.5), sv(2.0, 6.0));
        // a, b, c runs clockwise on the screen as seen: a back face, the ray leaves there.
        let s1 = setup([a, b, c], 0, 0, VP).unwrap();
        let s2 = setup([b, c, a], 0, 0, VP).unwrap();
        let s3 = setup([a, c, b], 1, 0, VP).unwrap();
        assert!(!s1.entering && !s2.entering && s3.entering);
        assert_eq!((s1.x, s1.y, s1.bias), (s2.x, s2.y, s2.bias));
        assert_eq!((s1.x, s1.y, s1.bias), (s3.x, s3.y, s3.bias));
        assert!(s1.area2 > 0);
        for k in 0..3 {
            // Each edge function is the area at its own vertex.
            assert_eq!(s1.edge(k, s1.x[k], s1.y[k]), s1.area2);
        }
    }
}
