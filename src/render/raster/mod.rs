//! Scan conversion: a binned half-space rasterizer over bands of rows, run on every core.
//!
//! [`Prepared`] sets the triangles up and bins them by band; each band then walks its
//! triangles in setup order, evaluates the three integer edge functions at every pixel centre
//! of the triangle's bounds (stepping them exactly), and records a fragment per covered centre;
//! then it groups fragments by pixel (a counting sort) and sorts each pixel's list by depth.
//! A band's triangles come in an order fixed by the input alone, so the lists do not depend on
//! the thread count. Bands can be made all at once ([`scan`]) or one at a time as a sweep asks
//! for them (`Prepared` is a [`BandSource`]), so each band's lists are swept while in cache.
//!
//! The stage's files, in pipeline order: [`clip`] (camera to clip space, near plane, guard
//! band) ─► [`setup`] (snap to [`fixed`] point, cull, facing, edge functions) ─► [`bin`]
//! (bands of rows) ─► this module's coverage ─► [`fragment`] lists; `stream` holds the
//! streaming stores for what is written cold.

pub mod bin;
pub mod clip;
pub mod fixed;
pub mod fragment;
pub mod setup;
pub(super) mod stream;

use rayon::prelude::*;

use super::queue::map_in_order;
use crate::scene::Camera;
use crate::solid::TriangleMesh;
use bin::{Bins, ChunkBins};
use clip::ClipSpace;
use fragment::{Band, BandSource, DepthPlane, FragmentLists, RawBand, Source};
use setup::{project_vertices, setup_chunk, MeshChunk, TriSetup, Viewport};

/// Rows per band: small enough for many bands per core (34 at 1080p) and for a band's lists to
/// stay in cache, large enough that few triangles straddle two; a power of two, so rows find
/// their band by a shift. 32 was the fastest of 8 to 64 on the two-sphere scene
/// (docs/performance.md).
pub const BAND_ROWS: u32 = 32;

/// Triangles per chunk of setup and binning: enough work to be worth a task, few enough for
/// many chunks per core. Chunk boundaries depend on nothing but this and the meshes.
const CHUNK_TRIANGLES: usize = 4096;

/// A mesh to draw and the solid (thickness channel) it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct MeshRef<'a> {
    pub mesh: &'a TriangleMesh,
    pub solid: u32,
}

impl<'a> MeshRef<'a> {
    /// Each of `meshes` as its own solid, numbered in order.
    pub fn numbered(meshes: &[&'a TriangleMesh]) -> Vec<MeshRef<'a>> {
        (0u32..)
            .zip(meshes)
            .map(|(solid, &mesh)| MeshRef { mesh, solid })
            .collect()
    }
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
    pub fn source(&self, tag: u32) -> Option<(usize, usize)> {
        tag_source(&self.tag_base, tag)
    }
}

/// The mesh index and triangle index of `tag`, where `tag_base[k]` is the tag of mesh k's first
/// triangle (increasing); `None` when there are no meshes.
pub fn tag_source(tag_base: &[u32], tag: u32) -> Option<(usize, usize)> {
    let k = tag_base.partition_point(|&b| b <= tag).checked_sub(1)?;
    Some((k, (tag - tag_base[k]) as usize))
}

/// Meshes set up and binned for one camera, ready to be rasterized band by band.
#[derive(Debug)]
pub struct Prepared {
    pub clip: ClipSpace,
    bins: Bins,
    viewport: Viewport,
    /// Input triangles over all meshes.
    pub triangles: usize,
    /// `tag_base[k]` is the tag of mesh k's first triangle (tags number triangles across meshes).
    pub tag_base: Vec<u32>,
}

impl Prepared {
    /// Transforms, clips, snaps and sets up the triangles of `meshes` as seen by `camera`
    /// (which must be valid, see [`Camera::validate`]), and bins them by band, on all cores.
    pub fn new(meshes: &[MeshRef<'_>], camera: &Camera) -> Prepared {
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
        let vertices: Vec<_> = meshes
            .iter()
            .map(|m| project_vertices(&clip, m.mesh))
            .collect();
        let mut chunks = Vec::new();
        for ((m, vertices), &tag_base) in meshes.iter().zip(&vertices).zip(&tag_base) {
            let n = m.mesh.triangles.len();
            chunks.extend((0..n).step_by(CHUNK_TRIANGLES).map(|a| MeshChunk {
                mesh: m.mesh,
                vertices,
                solid: m.solid,
                tag_base,
                triangles: a..(a + CHUNK_TRIANGLES).min(n),
            }));
        }
        let bands = viewport.height.div_ceil(BAND_ROWS) as usize;
        let bins = Bins::new(
            chunks
                .par_iter()
                .map(|c| {
                    let mut setups = ChunkBins::buffer();
                    setup_chunk(&clip, c, viewport, &mut setups);
                    ChunkBins::new(setups, c.solid, bands, BAND_ROWS)
                })
                .collect(),
        );
        Prepared {
            clip,
            bins,
            viewport,
            triangles: meshes.iter().map(|m| m.mesh.triangles.len()).sum(),
            tag_base,
        }
    }

    /// Covers the pixel centres of band `b` (rows from `b · BAND_ROWS`) and sorts its lists.
    pub fn band(&self, b: usize) -> Band {
        raster_band(&self.clip, &self.bins, self.viewport, b as u32)
    }
}

impl BandSource for Prepared {
    fn width(&self) -> u32 {
        self.viewport.width
    }

    fn height(&self) -> u32 {
        self.viewport.height
    }

    fn band_rows(&self) -> u32 {
        BAND_ROWS
    }

    fn with_band<R>(&self, b: usize, f: impl FnOnce(&Band) -> R) -> R {
        f(&self.band(b))
    }
}

/// Scan-converts `meshes` as seen by `camera` (which must be valid, see
/// [`Camera::validate`]) into per-pixel sorted fragment lists.
pub fn scan(meshes: &[MeshRef<'_>], camera: &Camera) -> Scan {
    let prepared = Prepared::new(meshes, camera);
    let bands = map_in_order(
        0..prepared.viewport.height.div_ceil(BAND_ROWS) as usize,
        |_, b| prepared.band(b),
    );
    let lists = FragmentLists {
        width: prepared.viewport.width,
        height: prepared.viewport.height,
        band_rows: BAND_ROWS,
        bands,
    };
    Scan {
        clip: prepared.clip,
        lists,
        triangles: prepared.triangles,
        tag_base: prepared.tag_base,
    }
}

// Out of line: one call a band, and profiles then name the stage.
#[inline(never)]
fn raster_band(clip: &ClipSpace, bins: &Bins, viewport: Viewport, band: u32) -> Band {
    let y_lo = band * BAND_ROWS;
    let y_hi = (y_lo + BAND_ROWS).min(viewport.height) - 1;
    let width = viewport.width;
    let rows = y_hi + 1 - y_lo;
    let mut raw = RawBand::new(rows * width);
    for (solid, setups) in bins.band(band as usize) {
        for t in setups {
            let (ya, yb) = (u32::from(t.y0).max(y_lo), u32::from(t.y1).min(y_hi));
            cover(t, solid, ya, yb, y_lo, width, &mut raw);
        }
    }
    Band::new(y_lo, rows, raw, |z| clip.depth_of(z))
}

/// Appends a raw fragment to `raw` for every pixel centre of rows `ya..=yb` that `t` (of solid
/// `solid`) covers; pixels are numbered from row `y_lo`, `width` a row.
///
/// Coverage is exact (integer edge functions, every centre of the bounds tested without a
/// branch on the outcome, so small triangles cost no mispredictions). The depth interpolant
/// is exact at the corner of the triangle's bounds and a plane from there, so it depends on
/// the triangle and the pixel alone (not on the band), and two copies of a face get the same
/// depths.
#[inline]
fn cover(t: &TriSetup, solid: u32, ya: u32, yb: u32, y_lo: u32, width: u32, raw: &mut RawBand) {
    if ya > yb {
        return;
    }
    let (x0, x1, top) = (i64::from(t.x0), i64::from(t.x1), i64::from(t.y0));
    let columns = (x1 - x0 + 1) as usize;
    let (px, py) = (fixed::centre(x0), fixed::centre(top));
    let (s0, s1, s2) = (t.steps(0), t.steps(1), t.steps(2));
    let (b0, b1, b2) = (t.bias(0), t.bias(1), t.bias(2));
    let (e0, e1, e2) = (t.edge(0, px, py), t.edge(1, px, py), t.edge(2, px, py));
    let plane = DepthPlane {
        at_origin: t.interpolant([e0, e1, e2]),
        per_column: t.interpolant([s0.0, s1.0, s2.0]),
        per_row: t.interpolant([s0.1, s1.1, s2.1]),
    };
    // Biased edge functions at the first row: covered exactly when all three are ≥ 0.
    let skip = i64::from(ya) - top;
    let mut r0 = e0 - b0 + skip * s0.1;
    let mut r1 = e1 - b1 + skip * s1.1;
    let mut r2 = e2 - b2 + skip * s2.1;
    let (slots, counts) = raw.slots(columns * (yb + 1 - ya) as usize);
    let mut kept = 0usize;
    let mut row_pixel = (ya - y_lo) * width + x0 as u32;
    for dy in ya - t.y0 as u32..yb + 1 - t.y0 as u32 {
        let (mut e0, mut e1, mut e2) = (r0, r1, r2);
        let mut candidate = fragment::raw_fragment(row_pixel, 0, dy);
        for count in &mut counts[row_pixel as usize..row_pixel as usize + columns] {
            let inside = (e0 | e1 | e2) >= 0;
            // Write every candidate; only the covered ones advance past it.
            slots[kept] = candidate;
            *count += u32::from(inside);
            kept += usize::from(inside);
            candidate += fragment::RAW_NEXT_COLUMN;
            e0 += s0.0;
            e1 += s1.0;
            e2 += s2.0;
        }
        r0 += s0.1;
        r1 += s1.1;
        r2 += s2.1;
        row_pixel += width;
    }
    raw.commit(kept, Source::new(solid, t.entering, t.tag), plane);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::raster::clip::ScreenVertex;
    use crate::render::raster::setup::setup;

    /// How many of `tris` cover each centre of a w×h grid.
    fn counts(tris: &[[ScreenVertex; 3]], w: u32, h: u32) -> Vec<u32> {
        let vp = Viewport {
            width: w,
            height: h,
        };
        let mut raw = RawBand::new(w * h);
        for t in tris.iter().filter_map(|&t| setup(t, 0, vp)) {
            cover(&t, 0, t.y0.into(), t.y1.into(), 0, w, &mut raw);
        }
        let band = Band::new(0, h, raw, |z| z);
        let mut n = vec![0; (w * h) as usize];
        for (p, list) in band.pixels() {
            n[p as usize] = list.len() as u32;
        }
        n
    }

    #[test]
    fn a_square_split_any_way_covers_each_centre_once() {
        // Corners on pixel centres, so the square's edges and diagonals run through centres.
        let (a, b, c, d) = (
            ScreenVertex::at(1.5, 1.5),
            ScreenVertex::at(6.5, 1.5),
            ScreenVertex::at(6.5, 6.5),
            ScreenVertex::at(1.5, 6.5),
        );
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
        let o = ScreenVertex::at(4.5, 4.5);
        let ring: Vec<ScreenVertex> = (0..7)
            .map(|k| {
                let a = k as f64 / 7.0 * std::f64::consts::TAU;
                ScreenVertex::at(4.5 + 3.0 * a.cos(), 4.5 + 3.0 * a.sin())
            })
            .collect();
        let tris: Vec<_> = (0..7).map(|k| [o, ring[k], ring[(k + 1) % 7]]).collect();
        let n = counts(&tris, 9, 9);
        assert_eq!(n[4 * 9 + 4], 1);
        assert!(n.iter().all(|&c| c <= 1));
    }
}
