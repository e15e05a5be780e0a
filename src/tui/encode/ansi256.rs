//! The xterm 256-colour palette: the 6×6×6 cube (16–231) and the grey ramp (232–255). The 16
//! system colours are left out: terminals let users redefine them.

/// Channel levels of the colour cube.
pub const CUBE_LEVELS: [u8; 6] = [0, 95, 135, 175, 215, 255];

/// The sRGB colour of palette entry `index` (16–255; the system colours map to the cube's
/// black).
pub fn rgb(index: u8) -> [u8; 3] {
    match index {
        16..=231 => {
            let i = index - 16;
            [
                CUBE_LEVELS[(i / 36) as usize],
                CUBE_LEVELS[(i / 6 % 6) as usize],
                CUBE_LEVELS[(i % 6) as usize],
            ]
        }
        232..=255 => {
            let g = 8 + 10 * (index - 232);
            [g, g, g]
        }
        _ => [0, 0, 0],
    }
}

/// Nearest cube level index per channel value (ties to the darker level).
const NEAREST_LEVEL: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut v = 0;
    while v < 256 {
        let mut best = 0;
        let mut k = 1;
        while k < 6 {
            let d = (v as i32 - CUBE_LEVELS[k] as i32).abs();
            let b = (v as i32 - CUBE_LEVELS[best] as i32).abs();
            if d < b {
                best = k;
            }
            k += 1;
        }
        t[v] = best as u8;
        v += 1;
    }
    t
};

fn distance2(a: [u8; 3], b: [u8; 3]) -> i32 {
    (0..3).map(|i| (a[i] as i32 - b[i] as i32).pow(2)).sum()
}

/// The palette entry (16–255) nearest to `c` in sRGB distance.
///
/// The cube is a product of channel levels, so its nearest entry is found channel by channel;
/// the nearest grey is the ramp level nearest to the channel mean (the distance is a convex
/// quadratic in the grey value). The closer of the two wins, the cube on a tie.
#[inline]
pub fn nearest(c: [u8; 3]) -> u8 {
    let (r, g, b) = (
        NEAREST_LEVEL[c[0] as usize],
        NEAREST_LEVEL[c[1] as usize],
        NEAREST_LEVEL[c[2] as usize],
    );
    let cube = 16 + 36 * r + 6 * g + b;
    // round((mean − 8) / 10) = round((sum − 24) / 30), ties up, in integers.
    let sum = c[0] as i32 + c[1] as i32 + c[2] as i32;
    let k = ((sum - 24 + 15).max(0) / 30).min(23) as u8;
    let grey = 232 + k;
    if distance2(c, rgb(grey)) < distance2(c, rgb(cube)) {
        grey
    } else {
        cube
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_matches_brute_force() {
        for r in (0..=255).step_by(3) {
            for g in (0..=255).step_by(5) {
                for b in (0..=255).step_by(7) {
                    let c = [r as u8, g as u8, b as u8];
                    let best = (16..=255u8).map(|i| distance2(c, rgb(i))).min().unwrap();
                    let got = nearest(c);
                    assert_eq!(distance2(c, rgb(got)), best, "{c:?} -> {got}");
                }
            }
        }
    }

    #[test]
    fn palette_entries_map_to_themselves() {
        for i in 16..=255u8 {
            assert_eq!(rgb(nearest(rgb(i))), rgb(i), "{i}");
        }
    }
}
