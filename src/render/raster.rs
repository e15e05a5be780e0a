//! Scan conversion: a binned half-space rasterizer over bands of rows, run on every core.
//!
//! Each band walks its triangles in setup order, evaluates the three integer edge functions at
//! every pixel centre of the triangle's bounds (stepping them exactly), and records a fragment
//! per covered centre; then it groups fragments by pixel (a counting sort) and sorts each
//! pixel's list. Nothing depends on which thread ran which band, and each pixel's list is sorted
//! by (depth, solid, facing, tag), so the lists do not depend on the thread count; only the tag
//! of two fragments equal in all else follows triangle order.

use rayon::prelude::*;

use super::bin::Bins;
use super::clip::ClipSpace;
use super::fixed;
use super::fragment::{self, Band, Fragment, FragmentLists};
use super::pool::Pool;
use super::setup::{setup_mesh, TriSetup, Viewport};
use crate::scene::Camera;
use crate::solid::TriangleMesh;

/// Setup buffers of finished frames, for the next one.
static SETUPS: Pool<TriSetup> = Pool::new();

/// Rows per band: small enough for many bands per core, large enough that few triangles
/// straddle two.
pub const BAND_ROWS: u32 = 16;

/// A mesh to draw and the solid (thickness channel) it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct MeshRef<'a> {
    pub mesh: &'a TriangleMesh,
    pub solid: u32,
}

/// The result of scan-converting some meshes for one camera.
#[derive(Debug, Clone)]
pub struct Scan {
    pub clip: ClipSpace,
    pub lists: FragmentLists,
    /// Input triangles over all meshes.
    pub triangles: usize,
    /// `tag_base[k]` is the tag of mesh k's first triangle (tags number triangles across meshes).
    pub tag_base: Vec<u32>,
}

impl Scan {
    /// The mesh index and triangle index of a fragment's tag.
    pub fn source(&self, tag: u32) -> (usize, usize) {
        let k = self.tag_base.partition_point(|&b| b <= tag) - 1;
        (k, (tag - self.tag_base[k]) as usize)
    }
}

/// Scan-converts `meshes` as seen by `camera` (which must be valid, see
/// [`Camera::validate`]) into per-pixel sorted fragment lists.
pub fn scan(meshes: &[MeshRef<'_>], camera: &Camera) -> Scan {
    let clip = ClipSpace::new(camera);
    let viewport = Viewport {
        width: camera.width,
        height: camera.height,
    };
    let mut tag_base = Vec::with_capacity(meshes.len());
    let mut next = 0u32;
    for m in meshes {
        tag_base.push(next);
        next = next.saturating_add(m.mesh.triangles.len() as u32);
    }
    let mut setups = SETUPS.take();
    setups.reserve(next as usize);
    for (m, &base) in meshes.iter().zip(&tag_base) {
        setup_mesh(&clip, m.mesh, m.solid, base, viewport, &mut setups);
    }
    let lists = rasterize(&clip, &setups, viewport);
    SETUPS.give(setups);
    Scan {
        clip,
        lists,
        triangles: meshes.iter().map(|m| m.mesh.triangles.len()).sum(),
        tag_base,
    }
}

/// Covers the pixel centres of `setups` and returns the sorted per-pixel lists.
pub fn rasterize(clip: &ClipSpace, setups: &[TriSetup], viewport: Viewport) -> FragmentLists {
    let bands = viewport.height.div_ceil(BAND_ROWS) as usize;
    let bins = Bins::new(setups, bands, BAND_ROWS);
    let bands = (0..bands)
        .into_par_iter()
        .map(|b| raster_band(clip, setups, bins.band(b), viewport, b as u32))
        .collect();
    FragmentLists {
        width: viewport.width,
        height: viewport.height,
        band_rows: BAND_ROWS,
        bands,
    }
}

#[inline(never)]
fn raster_band(
    clip: &ClipSpace,
    setups: &[TriSetup],
    items: &[u32],
    viewport: Viewport,
    band: u32,
) -> Band {
    let y_lo = band * BAND_ROWS;
    let y_hi = (y_lo + BAND_ROWS).min(viewport.height) - 1;
    let width = viewport.width;
    let mut raw = fragment::buffer();
    for &i in items {
        let t = &setups[i as usize];
        let (ya, yb) = (u32::from(t.y0).max(y_lo), u32::from(t.y1).min(y_hi));
        cover(t, ya, yb, |x, y, e| {
            let depth = clip.depth_of(t.interpolant(e));
            let pixel = (y - y_lo) * width + x;
            raw.push(Fragment::new(depth, t.solid, t.entering, t.tag, pixel));
        });
    }
    Band::new(y_lo, y_hi + 1 - y_lo, raw)
}

/// Calls `hit(x, y, e)` for every pixel centre of rows `ya..=yb` that `t` covers, with the
/// exact (unbiased) edge functions `e` there.
#[inline]
fn cover(t: &TriSetup, ya: u32, yb: u32, mut hit: impl FnMut(u32, u32, [i64; 3])) {
    if ya > yb || t.is_culled() {
        return;
    }
    let (x0, x_end) = (u32::from(t.x0), u32::from(t.x1) + 1);
    let (px, py) = (fixed::centre(i64::from(x0)), fixed::centre(i64::from(ya)));
    let steps = [t.steps(0), t.steps(1), t.steps(2)];
    let bias = [t.bias(0), t.bias(1), t.bias(2)];
    // Biased edge functions: covered exactly when all three are ≥ 0.
    let mut row = [
        t.edge(0, px, py) - bias[0],
        t.edge(1, px, py) - bias[1],
        t.edge(2, px, py) - bias[2],
    ];
    for y in ya..yb + 1 {
        let mut e = row;
        let mut inside = false;
        for x in x0..x_end {
            if (e[0] | e[1] | e[2]) >= 0 {
                inside = true;
                hit(x, y, [e[0] + bias[0], e[1] + bias[1], e[2] + bias[2]]);
            } else if inside {
                // A triangle is convex: once a row leaves it, it does not come back.
                break;
            }
            for k in 0..3 {
                e[k] += steps[k].0;
            }
        }
        for k in 0..3 {
            row[k] += steps[k].1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::clip::ScreenVertex;
    use crate::render::setup::setup;

    fn sv(x: f64, y: f64) -> ScreenVertex {
        ScreenVertex {
            x: fixed::snap(x),
            y: fixed::snap(y),
            z: 1.0,
        }
    }

    /// How many of `tris` cover each centre of a w×h grid.
    fn counts(tris: &[[ScreenVertex; 3]], w: u32, h: u32) -> Vec<u32> {
        let vp = Viewport {
            width: w,
            height: h,
        };
        let mut n = vec![0; (w * h) as usize];
        for t in tris.iter().filter_map(|&t| setup(t, 0, 0, vp)) {
            cover(&t, t.y0.into(), t.y1.into(), |x, y, _| {
                n[(y * w + x) as usize] += 1
            });
        }
        n
    }

    #[test]
    fn a_square_split_any_way_covers_each_centre_once() {
        // Corners on pixel centres, so the square's edges and diagonals run through centres.
        let (a, b, c, d) = (sv(1.5, 1.5), sv(6.5, 1.5), sv(6.5, 6.5), sv(1.5, 6.5));
        for tris in [
            [[a, b, c], [a, c, d]],
            [[a, b, d], [b, c, d]],
            [[a, c, b], [a, d, c]],
        ] {
            let n = counts(&tris, 8, 8);
            for y in 0..8 {
                for x in 0..8 {
                    // Centres inside the square, the diagonal's among them, exactly once.
                    let inside = (2..=5).contains(&x) && (2..=5).contains(&y);
                    let n = n[(y * 8 + x) as usize];
                    assert!(n <= 1, "{x} {y}: {n}");
                    if inside {
                        assert_eq!(n, 1, "{x} {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_fan_around_a_centre_covers_it_once() {
        let o = sv(4.5, 4.5);
        let ring: Vec<ScreenVertex> = (0..7)
            .map(|k| {
                let a = k as f64 / 7.0 * std::f64::consts::TAU;
                sv(4.5 + 3.0 * a.cos(), 4.5 + 3.0 * a.sin())
            })
            .collect();
        let tris: Vec<_> = (0..7).map(|k| [o, ring[k], ring[(k + 1) % 7]]).collect();
        let n = counts(&tris, 9, 9);
        assert_eq!(n[4 * 9 + 4], 1);
        assert!(n.iter().all(|&c| c <= 1));
    }
}
