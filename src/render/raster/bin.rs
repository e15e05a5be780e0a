//! Binning: which triangle setups touch which band of rows, so bands rasterize independently.
//!
//! Setups are made in chunks of the input (a fixed number of triangles, so chunk boundaries do
//! not depend on the thread count) and each chunk is binned on its own: a counting sort of its
//! setups by band (a triangle that straddles bands is copied into each), so a band reads its
//! triangles from each chunk in turn, front to back. The copies cost less than they save: they
//! are made while the chunk's setups are still in cache, and a band then reads contiguous
//! setups instead of scattered ones. The copies go to memory with streaming stores: a frame's
//! bins (11 MB at 1080p) outgrow the cache before the bands read them, so reading their lines
//! in first would be wasted.

use super::setup::TriSetup;
use super::stream::{fence, stream_value};
use crate::render::pool::Pool;

/// Setup buffers of finished frames, for the next one.
static SETUPS: Pool<TriSetup> = Pool::new();

/// One chunk's setups grouped by band.
///
/// # Guarantees
/// Band b's setups are `setups[offsets[b]..offsets[b + 1]]`, in the chunk's order; all are of
/// the one solid `solid` (a chunk is part of one mesh).
#[derive(Debug)]
pub struct ChunkBins {
    setups: Vec<TriSetup>,
    offsets: Vec<u32>,
    solid: u32,
}

impl Drop for ChunkBins {
    fn drop(&mut self) {
        SETUPS.give(std::mem::take(&mut self.setups));
    }
}

impl ChunkBins {
    /// An empty setup buffer for a chunk (recycled when possible).
    pub fn buffer() -> Vec<TriSetup> {
        SETUPS.take()
    }

    /// Bins a chunk's `setups` (in order) of solid `solid` into `bands` bands of `band_rows`
    /// rows (a power of two).
    pub fn new(setups: Vec<TriSetup>, solid: u32, bands: usize, band_rows: u32) -> ChunkBins {
        assert!(band_rows.is_power_of_two());
        let shift = band_rows.trailing_zeros();
        let range = |s: &TriSetup| {
            let last = (u32::from(s.y1) >> shift) as usize;
            (u32::from(s.y0) >> shift) as usize..(last + 1).min(bands)
        };
        let mut offsets = vec![0u32; bands + 1];
        for s in &setups {
            for b in range(s) {
                offsets[b + 1] += 1;
            }
        }
        for b in 0..bands {
            offsets[b + 1] += offsets[b];
        }
        let mut fill = offsets.clone();
        let mut binned = match setups.first() {
            // Every slot is written below; `first` only makes the buffer's length.
            Some(&first) => SETUPS.take_stale(offsets[bands] as usize, first),
            None => Vec::new(),
        };
        for s in &setups {
            for b in range(s) {
                stream_value(&mut binned[fill[b] as usize], s);
                fill[b] += 1;
            }
        }
        // Before the bands, on other threads, read them.
        fence();
        SETUPS.give(setups);
        ChunkBins {
            setups: binned,
            offsets,
            solid,
        }
    }

    fn band(&self, b: usize) -> &[TriSetup] {
        &self.setups[self.offsets[b] as usize..self.offsets[b + 1] as usize]
    }
}

/// Every chunk's setups, grouped by band.
///
/// # Guarantees
/// [`Bins::band`] yields the setups whose rows reach band b with their solids, chunk after
/// chunk and in setup order within a chunk, so a band sees its triangles in the same order
/// whatever the thread count.
#[derive(Debug)]
pub struct Bins {
    chunks: Vec<ChunkBins>,
}

impl Bins {
    /// The bins of the input's chunks, in input order (all binned into the same bands).
    pub fn new(chunks: Vec<ChunkBins>) -> Bins {
        Bins { chunks }
    }

    /// The setups whose rows reach band `b`, in order, each chunk's as its solid and setups.
    pub fn band(&self, b: usize) -> impl Iterator<Item = (u32, &[TriSetup])> + '_ {
        self.chunks.iter().map(move |c| (c.solid, c.band(b)))
    }
}
