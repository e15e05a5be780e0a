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
/// Twice the snapped area is > 0 with the vertices in positive order, rotated so the vertex
/// least by (y, x) comes first (the same triangle from any solid or vertex rotation has the
/// same setup, bit for bit); `x0..=x1`, `y0..=y1` is non-empty and inside the viewport.
#[derive(Debug, Clone, Copy, bytemuck::NoUninit)]
#[repr(C, align(64))]
pub struct TriSetup {
    /// Snapped vertices ([`Fx8`] values, which fit in 30 bits).
    pub x: [i32; 3],
    pub y: [i32; 3],
    /// Depth interpolants of the vertices (see [`ScreenVertex::z`]) divided by twice the
    /// snapped area, so the interpolant at a point is Σ E_k·w_k.
    pub w: [f64; 3],
    /// Pixel columns and rows whose centres may be covered (inclusive).
    pub x0: u16,
    pub x1: u16,
    pub y0: u16,
    pub y1: u16,
    /// Bit k set where edge k does not own the centres on it (they need E_k > 0).
    pub bias: u8,
    /// Whether the ray enters the solid here (the triangle faces the viewer, counter-clockwise
    /// as seen).
    pub entering: bool,
    /// Zero: every byte of a setup is a field's (`NoUninit`), so binning can copy it as four
    /// 16-byte words with streaming stores.
    padding: [u8; 2],
    /// The source triangle: its index in the concatenation of all meshes. (Its solid is its
    /// mesh's, which the chunk of setups it belongs to carries: a setup fits one cache line.)
    pub tag: u32,
}

// One cache line a setup: binning copies them and every band reads them.
const _: () = assert!(size_of::<TriSetup>() == 64);

impl TriSetup {
    /// Edge function k at the snapped point (px, py); exact.
    #[inline]
    pub fn edge(&self, k: usize, px: Fx8, py: Fx8) -> i64 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (
            i64::from(self.x[b] - self.x[a]),
            i64::from(self.y[b] - self.y[a]),
        );
        dx * (py - i64::from(self.y[a])) - dy * (px - i64::from(self.x[a]))
    }

    /// The edge-function steps (per pixel to the right, per pixel down) of edge k.
    #[inline]
    pub fn steps(&self, k: usize) -> (i64, i64) {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        (
            -i64::from(self.y[b] - self.y[a]) * fixed::ONE,
            i64::from(self.x[b] - self.x[a]) * fixed::ONE,
        )
    }

    /// 1 if edge k needs E_k > 0 at a covered centre, 0 if E_k ≥ 0 will do.
    #[inline]
    pub fn bias(&self, k: usize) -> i64 {
        i64::from((self.bias >> k) & 1)
    }

    /// The depth interpolant at a point with exact edge functions `e`.
    #[inline]
    pub fn interpolant(&self, e: [i64; 3]) -> f64 {
        e[0] as f64 * self.w[0] + e[1] as f64 * self.w[1] + e[2] as f64 * self.w[2]
    }
}

/// Pixel size of the target image (each side at most 16384).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    pub width: u32,
    pub height: u32,
}

/// Sets up a triangle of snapped vertices; `None` when its snapped area is zero or it covers
/// no pixel centre of the viewport (by its bounds).
#[inline(always)]
pub fn setup(v: [ScreenVertex; 3], tag: u32, viewport: Viewport) -> Option<TriSetup> {
    let area2 = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    if area2 == 0 {
        return None;
    }
    // Seen counter-clockwise (outward, facing the viewer) is negative with y down; then the
    // positive order is 0, 2, 1.
    let entering = area2 < 0;
    let [a, b, c] = v;
    let (b, c) = if entering { (c, b) } else { (b, c) };
    // (y, x) in one integer (|x| < 2³¹), to find the least vertex (no two are equal: the
    // area is not zero). A cyclic rotation keeps the orientation; selects, not indexing, so
    // the vertices stay in registers.
    let key = |p: &ScreenVertex| (p.y << 32) + p.x;
    let (ka, kb, kc) = (key(&a), key(&b), key(&c));
    let [a, b, c] = if kc < ka.min(kb) {
        [c, a, b]
    } else if kb < ka {
        [b, c, a]
    } else {
        [a, b, c]
    };
    let (x, y, z) = ([a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]);
    let minx = x[0].min(x[1]).min(x[2]);
    let maxx = x[0].max(x[1]).max(x[2]);
    let maxy = y[1].max(y[2]);
    let x0 = fixed::first_centre_at_or_after(minx).max(0);
    let x1 = fixed::last_centre_at_or_before(maxx).min(viewport.width as i64 - 1);
    let y0 = fixed::first_centre_at_or_after(y[0]).max(0);
    let y1 = fixed::last_centre_at_or_before(maxy).min(viewport.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let mut bias = 0u8;
    for k in 0..3 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
        if !(dy > 0 || (dy == 0 && dx > 0)) {
            bias |= 1 << k;
        }
    }
    let inv = 1.0 / area2.abs() as f64;
    Some(TriSetup {
        x: x.map(|c| c as i32),
        y: y.map(|c| c as i32),
        w: z.map(|z| z * inv),
        x0: x0 as u16,
        x1: x1 as u16,
        y0: y0 as u16,
        y1: y1 as u16,
        bias,
        entering,
        padding: [0; 2],
        tag,
    })
}

/// A vertex after the per-vertex pass: snapped, or marked for clipping (`x == i32::MIN`).
#[derive(Debug, Clone, Copy)]
pub struct Projected {
    x: i32,
    y: i32,
    z: f64,
}

impl Projected {
    const CLIP: Projected = Projected {
        x: i32::MIN,
        y: 0,
        z: 0.0,
    };

    #[inline]
    fn screen(self) -> ScreenVertex {
        ScreenVertex {
            x: Fx8::from(self.x),
            y: Fx8::from(self.y),
            z: self.z,
        }
    }
}

/// Transforms and snaps every vertex of `mesh` once, on all cores, so the vertices that
/// triangles share are bit-identical; vertices outside the clip planes are marked.
pub fn project_vertices(clip: &ClipSpace, mesh: &TriangleMesh) -> Vec<Projected> {
    mesh.positions
        .par_iter()
        .with_min_len(4096)
        .map(|&p| {
            let h = clip.to_clip(p);
            if !clip.inside(h) {
                return Projected::CLIP;
            }
            let s = clip.project(h);
            Projected {
                x: s.x as i32,
                y: s.y as i32,
                z: s.z,
            }
        })
        .collect()
}

/// A run of one mesh's triangles to set up, and what its setups carry.
#[derive(Debug, Clone)]
pub struct MeshChunk<'a> {
    pub mesh: &'a TriangleMesh,
    /// The mesh's vertices from [`project_vertices`].
    pub vertices: &'a [Projected],
    pub solid: u32,
    /// The tag of the mesh's first triangle.
    pub tag_base: u32,
    /// The triangles of the chunk (indices into `mesh.triangles`).
    pub triangles: std::ops::Range<usize>,
}

/// Appends the setups of the chunk's triangles to `out`, in triangle order. Triangles with a
/// vertex outside the clip planes are clipped there and replaced by the fan of their clipped
/// polygon (each piece with the triangle's tag); triangles of zero snapped area, outside the
/// viewport or with a vertex index out of range leave nothing.
pub fn setup_chunk(
    clip: &ClipSpace,
    chunk: &MeshChunk<'_>,
    viewport: Viewport,
    out: &mut Vec<TriSetup>,
) {
    let (mesh, vertices) = (chunk.mesh, chunk.vertices);
    let nv = vertices.len();
    for t in chunk.triangles.clone() {
        let tri = mesh.triangles[t];
        if tri.iter().any(|&i| i as usize >= nv) {
            continue;
        }
        let tag = chunk.tag_base.saturating_add(t as u32);
        let v = tri.map(|i| vertices[i as usize]);
        if v.iter().all(|p| p.x != i32::MIN) {
            out.extend(setup(v.map(Projected::screen), tag, viewport));
            continue;
        }
        // The few triangles that cross the near plane or the guard band: clip and fan them.
        let h: [DVec4; 3] = tri.map(|i| clip.to_clip(mesh.positions[i as usize]));
        let poly = clip.clip(h);
        let p: Vec<ScreenVertex> = poly.vertices().iter().map(|&h| clip.project(h)).collect();
        out.extend(
            (1..p.len().saturating_sub(1))
                .filter_map(|i| setup([p[0], p[i], p[i + 1]], tag, viewport)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VP: Viewport = Viewport {
        width: 8,
        height: 8,
    };

    #[test]
    fn zero_snapped_area_is_culled() {
        // Collinear after snapping: the middle vertex is off the line by less than 1/512 px.
        assert!(setup(
            [
                ScreenVertex::at(1.0, 1.0),
                ScreenVertex::at(3.0, 3.0 + 1e-4),
                ScreenVertex::at(5.0, 5.0)
            ],
            0,
            VP
        )
        .is_none());
        assert!(setup(
            [
                ScreenVertex::at(1.0, 1.0),
                ScreenVertex::at(1.0, 1.0),
                ScreenVertex::at(5.0, 2.0)
            ],
            0,
            VP
        )
        .is_none());
        // Entirely outside the viewport's centres.
        assert!(setup(
            [
                ScreenVertex::at(-3.0, 1.0),
                ScreenVertex::at(-1.0, 1.0),
                ScreenVertex::at(-2.0, 5.0)
            ],
            0,
            VP
        )
        .is_none());
    }

    #[test]
    fn setup_is_canonical_and_faces_the_right_way() {
        let (a, b, c) = (
            ScreenVertex::at(1.0, 1.0),
            ScreenVertex::at(6.0, 1.5),
            ScreenVertex::at(2.0, 6.0),
        );
        // a, b, c runs clockwise on the screen as seen: a back face, the ray leaves there.
        let s1 = setup([a, b, c], 0, VP).unwrap();
        let s2 = setup([b, c, a], 0, VP).unwrap();
        let s3 = setup([a, c, b], 1, VP).unwrap();
        assert!(!s1.entering && !s2.entering && s3.entering);
        assert_eq!((s1.x, s1.y, s1.bias), (s2.x, s2.y, s2.bias));
        assert_eq!((s1.x, s1.y, s1.bias), (s3.x, s3.y, s3.bias));
        let area2 = s1.edge(0, s1.x[0].into(), s1.y[0].into());
        assert!(area2 > 0);
        for k in 0..3 {
            // Each edge function is twice the area at its own vertex.
            let (x, y) = (i64::from(s1.x[k]), i64::from(s1.y[k]));
            assert_eq!(s1.edge(k, x, y), area2);
            assert!((s1.interpolant([0, 1, 2].map(|j| s1.edge(j, x, y))) - 1.0).abs() < 1e-15);
        }
    }
}
