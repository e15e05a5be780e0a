//! The image encoders against known images: sixel output decoded back by a small sixel
//! decoder written here, and compared with the input within the palette's error.

use prismview::tui::encode::sixel::{max_channel_error, SixelEncoder};
use prismview::tui::encode::RgbaImage;

/// A decoded sixel image: colour per pixel and how many times each pixel was painted.
struct Decoded {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
    writes: Vec<u8>,
}

/// Decodes `ESC P … q <data> ESC \` with raster attributes, `#i;2;r;g;b` colour definitions
/// (percents), `#i` selections, sixel characters, `!n` repeats, `$` and `-`.
fn decode_sixel(seq: &[u8]) -> Decoded {
    let start = seq.iter().position(|&b| b == b'q').expect("DCS … q");
    assert!(seq.starts_with(b"\x1bP"), "starts with DCS");
    assert!(seq.ends_with(b"\x1b\\"), "ends with ST");
    let data = &seq[start + 1..seq.len() - 2];
    let mut i = 0;
    let number = |i: &mut usize| -> u32 {
        let s = *i;
        while *i < data.len() && data[*i].is_ascii_digit() {
            *i += 1;
        }
        std::str::from_utf8(&data[s..*i]).unwrap().parse().unwrap()
    };
    assert_eq!(data[i], b'"', "raster attributes first");
    i += 1;
    let mut raster = Vec::new();
    loop {
        raster.push(number(&mut i));
        if data[i] != b';' {
            break;
        }
        i += 1;
    }
    let (width, height) = (raster[2] as usize, raster[3] as usize);
    let mut palette = vec![None; 256];
    let mut rgb = vec![[0u8; 3]; width * height];
    let mut writes = vec![0u8; width * height];
    let (mut x, mut band, mut colour) = (0usize, 0usize, 0usize);
    while i < data.len() {
        match data[i] {
            b'#' => {
                i += 1;
                let c = number(&mut i) as usize;
                if data.get(i) == Some(&b';') {
                    i += 1;
                    let mut v = Vec::new();
                    loop {
                        v.push(number(&mut i));
                        if data.get(i) != Some(&b';') {
                            break;
                        }
                        i += 1;
                    }
                    assert_eq!(v[0], 2, "RGB colour space");
                    let pct = |p: u32| ((p * 255 + 50) / 100) as u8;
                    palette[c] = Some([pct(v[1]), pct(v[2]), pct(v[3])]);
                } else {
                    colour = c;
                }
            }
            b'$' => {
                x = 0;
                i += 1;
            }
            b'-' => {
                x = 0;
                band += 1;
                i += 1;
            }
            b'!' => {
                i += 1;
                let n = number(&mut i) as usize;
                paint(
                    &mut rgb,
                    &mut writes,
                    width,
                    height,
                    x,
                    band,
                    data[i],
                    n,
                    palette[colour],
                );
                x += n;
                i += 1;
            }
            ch @ 63..=126 => {
                paint(
                    &mut rgb,
                    &mut writes,
                    width,
                    height,
                    x,
                    band,
                    ch,
                    1,
                    palette[colour],
                );
                x += 1;
                i += 1;
            }
            other => panic!("unexpected byte {other} at {i}"),
        }
    }
    Decoded {
        width,
        height,
        rgb,
        writes,
    }
}

#[allow(clippy::too_many_arguments)]
fn paint(
    rgb: &mut [[u8; 3]],
    writes: &mut [u8],
    w: usize,
    h: usize,
    x: usize,
    band: usize,
    ch: u8,
    n: usize,
    colour: Option<[u8; 3]>,
) {
    let bits = ch - 63;
    for dx in 0..n {
        for bit in 0..6 {
            if bits >> bit & 1 == 1 {
                let (px, py) = (x + dx, band * 6 + bit);
                assert!(px < w && py < h, "pixel ({px}, {py}) outside {w}×{h}");
                rgb[py * w + px] = colour.expect("colour used before its definition");
                writes[py * w + px] += 1;
            }
        }
    }
}

fn test_image(w: u32, h: u32) -> Vec<u8> {
    // Gradients, a flat block, and hard edges.
    (0..h)
        .flat_map(|y| {
            (0..w).flat_map(move |x| {
                if (20..40).contains(&x) && (12..28).contains(&y) {
                    [90, 160, 210, 255]
                } else if x % 17 == 0 {
                    [255, 255, 255, 255]
                } else {
                    [
                        (x * 255 / (w - 1)) as u8,
                        (y * 255 / (h - 1)) as u8,
                        ((x + y) * 3 % 256) as u8,
                        255,
                    ]
                }
            })
        })
        .collect()
}

#[test]
fn sixel_decodes_back_within_the_palette_error() {
    // 33 rows: five full bands and a partial one.
    let (w, h) = (83u32, 33u32);
    let data = test_image(w, h);
    let mut enc = SixelEncoder::new();
    let seq = enc.encode(RgbaImage::new(w, h, &data).unwrap()).to_vec();
    let d = decode_sixel(&seq);
    assert_eq!((d.width, d.height), (w as usize, h as usize));
    assert!(
        d.writes.iter().all(|&n| n == 1),
        "every pixel painted exactly once"
    );
    let max = max_channel_error();
    for (k, (got, px)) in d.rgb.iter().zip(data.chunks(4)).enumerate() {
        for c in 0..3 {
            let e = (got[c] as i32 - px[c] as i32).unsigned_abs();
            assert!(
                e <= max[c] as u32,
                "pixel {k} channel {c}: {got:?} vs {px:?}"
            );
        }
    }
    // Ordered dithering keeps a flat area's mean: within 1/16 of a step and the rounding.
    // 16 × 20 pixels: whole 4×4 Bayer tiles.
    let flat: Vec<[u8; 3]> = (12..28)
        .flat_map(|y| (20..40).map(move |x| (x, y)))
        .map(|(x, y)| d.rgb[y * w as usize + x])
        .collect();
    for (c, target) in [90.0, 160.0, 210.0].into_iter().enumerate() {
        let mean = flat.iter().map(|p| p[c] as f64).sum::<f64>() / flat.len() as f64;
        assert!(
            (mean - target).abs() <= max[c] as f64 / 16.0 + 1.0,
            "channel {c}: mean {mean} for {target}"
        );
    }
    // The same image gives the same bytes (the encoder's buffers carry nothing over).
    let other = test_image(50, 7);
    enc.encode(RgbaImage::new(50, 7, &other).unwrap());
    assert_eq!(enc.encode(RgbaImage::new(w, h, &data).unwrap()), &seq[..]);
}

#[test]
fn exact_colours_are_shown_undithered_in_fewer_bytes() {
    // A warm white background (like the renderer's) with the test image in a window.
    let (w, h) = (120u32, 36u32);
    let inner = test_image(w, h);
    let bg = [0xfb, 0xfb, 0xf8];
    let data: Vec<u8> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .flat_map(|(x, y)| {
            if (45..75).contains(&x) && (12..24).contains(&y) {
                let i = 4 * (y * w + x) as usize;
                [inner[i], inner[i + 1], inner[i + 2], 255]
            } else {
                [bg[0], bg[1], bg[2], 255]
            }
        })
        .collect();
    let image = RgbaImage::new(w, h, &data).unwrap();
    let plain = SixelEncoder::new().encode(image).to_vec();
    let mut enc = SixelEncoder::with_exact_colors(&[bg]);
    let seq = enc.encode(image).to_vec();
    assert!(
        seq.len() * 2 < plain.len(),
        "{} bytes with the exact background, {} without",
        seq.len(),
        plain.len()
    );
    let d = decode_sixel(&seq);
    assert!(d.writes.iter().all(|&n| n == 1));
    let max = max_channel_error();
    for (got, px) in d.rgb.iter().zip(data.chunks(4)) {
        // Whole percents: an exact colour comes back within the percent's rounding.
        let limit = if px[..3] == bg { [2; 3] } else { max };
        for c in 0..3 {
            let e = (got[c] as i32 - px[c] as i32).unsigned_abs();
            assert!(e <= limit[c] as u32, "{got:?} vs {px:?}");
        }
    }
}

#[test]
fn sixel_runs_are_compressed() {
    let (w, h) = (400u32, 12u32);
    let data: Vec<u8> = (0..w * h).flat_map(|_| [0u8, 0, 0, 255]).collect();
    let mut enc = SixelEncoder::new();
    let seq = enc.encode(RgbaImage::new(w, h, &data).unwrap()).to_vec();
    let text = String::from_utf8(seq.clone()).unwrap();
    assert!(text.contains("!400~"), "{text}");
    assert!(seq.len() < 60, "{} bytes for a flat image", seq.len());
    let d = decode_sixel(&seq);
    assert!(d.rgb.iter().all(|p| *p == [0, 0, 0]));
    assert!(d.writes.iter().all(|&n| n == 1));
}

#[test]
fn an_empty_image_is_no_sequence() {
    let mut enc = SixelEncoder::new();
    assert!(enc.encode(RgbaImage::new(0, 0, &[]).unwrap()).is_empty());
}

#[test]
fn sixel_bytes_do_not_depend_on_the_thread_count() {
    // Enough bands that every thread of either pool gets several runs of them.
    let (w, h) = (97u32, 125u32);
    let data = test_image(w, h);
    let image = RgbaImage::new(w, h, &data).unwrap();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            SixelEncoder::with_exact_colors(&[[255, 255, 255]])
                .encode(image)
                .to_vec()
        })
    };
    let one = on(1);
    assert_eq!(on(3), one);
    let d = decode_sixel(&one);
    assert_eq!((d.width, d.height), (w as usize, h as usize));
    assert!(d.writes.iter().all(|&n| n == 1));
}
