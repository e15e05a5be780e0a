//! Thickness error of an engine against the exact reference (DESIGN.md §12).
//!
//! Both images are thickness images of the same camera in the layout of
//! [`crate::render::Frame::thickness`] (row, column, channel; one channel per solid and the
//! overlap channel last). Per solid, a pixel is *covered* where its thickness is positive.
//! Errors are taken over (pixel, solid) pairs covered in either image and outside the
//! one-pixel silhouette band of that solid: pixels with an 8-neighbour of different coverage
//! in either image, where a sub-pixel shift of the outline swings the thickness from
//! zero to a chord and says nothing about the interior. The overlap channel is derived from the
//! others and is not counted. Thickness is in prism units and the prism is one unit high
//! (z = Fe²⁺# ∈ [0, 1]), so an error relative to the prism height is the error itself.

/// Error statistics of one thickness image against the reference.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ThicknessError {
    /// Mean of |error| / prism height over the counted pairs.
    pub mae_rel: f64,
    /// 99th percentile (nearest rank) of |error| / prism height.
    pub p99_rel: f64,
    /// Largest |error| / prism height.
    pub max_rel: f64,
    /// Pixels whose coverage of some solid differs between the images.
    pub silhouette_px: usize,
    /// (pixel, solid) pairs the statistics are over.
    pub counted: usize,
}

/// Compares `test` with `reference`, thickness images of `width` × `height` pixels with
/// `solids + 1` channels each.
///
/// # Panics
/// If either image does not have `width · height · (solids + 1)` values (a caller's bug).
pub fn thickness_error(
    test: &[f32],
    reference: &[f32],
    width: u32,
    height: u32,
    solids: usize,
) -> ThicknessError {
    let (w, h) = (width as usize, height as usize);
    let stride = solids + 1;
    assert_eq!(test.len(), w * h * stride, "test image size");
    assert_eq!(reference.len(), w * h * stride, "reference image size");
    let covered = |img: &[f32], p: usize, k: usize| img[p * stride + k] > 0.0;

    let mut errors = Vec::new();
    let mut mismatched = vec![false; w * h];
    for k in 0..solids {
        let band = silhouette_band(w, h, |p| covered(test, p, k), |p| covered(reference, p, k));
        for p in 0..w * h {
            let (t, r) = (covered(test, p, k), covered(reference, p, k));
            if t != r {
                mismatched[p] = true;
            }
            if (t || r) && !band[p] {
                let d = (test[p * stride + k] as f64 - reference[p * stride + k] as f64).abs();
                errors.push(d);
            }
        }
    }
    let silhouette_px = mismatched.iter().filter(|&&m| m).count();
    if errors.is_empty() {
        return ThicknessError {
            silhouette_px,
            ..ThicknessError::default()
        };
    }
    errors.sort_by(f64::total_cmp);
    let n = errors.len();
    // Nearest rank: the smallest value with at least 99 % of the values at or below it.
    let rank = (0.99 * n as f64).ceil() as usize;
    ThicknessError {
        mae_rel: errors.iter().sum::<f64>() / n as f64,
        p99_rel: errors[rank.clamp(1, n) - 1],
        max_rel: errors[n - 1],
        silhouette_px,
        counted: n,
    }
}

/// Pixels next to (8-neighbourhood) a pixel of different coverage in either image.
fn silhouette_band(
    w: usize,
    h: usize,
    a: impl Fn(usize) -> bool,
    b: impl Fn(usize) -> bool,
) -> Vec<bool> {
    // An outline between two neighbours of different coverage marks both.
    let mut edge = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            for (dx, dy) in [(1, 0), (0, 1), (1, 1), (-1, 1)] {
                let (nx, ny) = (x as isize + dx, y + dy);
                if nx < 0 || nx as usize >= w || ny >= h {
                    continue;
                }
                let q = ny * w + nx as usize;
                if a(p) != a(q) || b(p) != b(q) {
                    edge[p] = true;
                    edge[q] = true;
                }
            }
        }
    }
    edge
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc of radius `r` pixels at the centre of a `n` × `n` image, one solid, thickness `t`
    /// inside.
    fn disc(n: usize, r: f64, t: f32) -> Vec<f32> {
        let mut img = vec![0f32; n * n * 2];
        let c = n as f64 / 2.0;
        for y in 0..n {
            for x in 0..n {
                let (dx, dy) = (x as f64 + 0.5 - c, y as f64 + 0.5 - c);
                if dx * dx + dy * dy < r * r {
                    img[(y * n + x) * 2] = t;
                }
            }
        }
        img
    }

    #[test]
    fn identical_images_have_no_error() {
        let a = disc(32, 10.0, 0.3);
        let e = thickness_error(&a, &a, 32, 32, 1);
        assert_eq!((e.mae_rel, e.max_rel, e.silhouette_px), (0.0, 0.0, 0));
        assert!(e.counted > 200);
    }

    #[test]
    fn interior_error_counts_and_the_band_is_left_out() {
        let reference = disc(32, 10.0, 0.3);
        let test = disc(32, 10.0, 0.31);
        let e = thickness_error(&test, &reference, 32, 32, 1);
        assert!((e.mae_rel - 0.01).abs() < 1e-6, "{e:?}");
        assert!((e.max_rel - 0.01).abs() < 1e-6 && (e.p99_rel - 0.01).abs() < 1e-6);
        // A disc one pixel bigger differs only in the band: no error, but mismatched pixels.
        let grown = disc(32, 11.0, 0.3);
        let e = thickness_error(&grown, &reference, 32, 32, 1);
        assert_eq!(e.max_rel, 0.0, "{e:?}");
        assert!(e.silhouette_px > 40, "{e:?}");
    }

    #[test]
    fn p99_is_a_nearest_rank_percentile() {
        // 100 interior pixels of a 12×12 square, one of them off by 0.5.
        let n = 12;
        let mut reference = vec![0f32; n * n * 2];
        for y in 1..11 {
            for x in 1..11 {
                reference[(y * n + x) * 2] = 1.0;
            }
        }
        let mut test = reference.clone();
        test[(6 * n + 6) * 2] = 1.5;
        let e = thickness_error(&test, &reference, n as u32, n as u32, 1);
        // The band takes the square's outer ring, leaving 8×8 interior pixels.
        assert_eq!(e.counted, 64);
        assert_eq!(e.max_rel, 0.5);
        assert_eq!(e.p99_rel, 0.5);
        assert!((e.mae_rel - 0.5 / 64.0).abs() < 1e-12);
    }
}
