//! Binning: which triangle setups touch which band of rows, so bands rasterize independently.

use super::setup::TriSetup;

/// For each band, the indices of the setups whose rows reach it, in setup order.
///
/// # Guarantees
/// `offsets.len() == bands + 1`; band b's setups are `items[offsets[b]..offsets[b + 1]]`,
/// increasing, so a band sees its triangles in the same order whatever the thread count.
#[derive(Debug, Clone)]
pub struct Bins {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Bins {
    /// Bins `setups` into bands of `band_rows` rows; `bands` is the number of bands.
    pub fn new(setups: &[TriSetup], bands: usize, band_rows: u32) -> Bins {
        let mut offsets = vec![0u32; bands + 1];
        // A shift for the usual power of two: a division per row bound costs more than the
        // rest of the binning.
        let shift = band_rows
            .is_power_of_two()
            .then(|| band_rows.trailing_zeros());
        let band_of = |y: u16| match shift {
            Some(k) => (u32::from(y) >> k) as usize,
            None => (u32::from(y) / band_rows) as usize,
        };
        let range = |s: &TriSetup| {
            if s.is_culled() {
                // Culled setups go to no band.
                return 0..0;
            }
            band_of(s.y0)..band_of(s.y1) + 1
        };
        for s in setups {
            for b in range(s) {
                offsets[b + 1] += 1;
            }
        }
        for b in 0..bands {
            offsets[b + 1] += offsets[b];
        }
        let mut fill = offsets.clone();
        let mut items = vec![0u32; offsets[bands] as usize];
        for (i, s) in setups.iter().enumerate() {
            for b in range(s) {
                items[fill[b] as usize] = i as u32;
                fill[b] += 1;
            }
        }
        Bins { offsets, items }
    }

    pub fn band(&self, b: usize) -> &[u32] {
        &self.items[self.offsets[b] as usize..self.offsets[b + 1] as usize]
    }
}
