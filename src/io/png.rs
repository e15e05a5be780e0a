//! PNG output of rendered frames.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context};

use super::output::write_replacing;

/// Writes an 8-bit sRGB RGBA image (`rgba.len() == 4·width·height`, row 0 at the top) to
/// `path`, whole or not at all ([`super::output`]).
pub fn write_rgba(path: &Path, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    write_replacing(path, |out| {
        encode_rgba(out, width, height, rgba).with_context(|| path.display().to_string())
    })
}

/// Encodes the image as PNG into `out` (see [`write_rgba`]): 8-bit RGBA, the png crate's
/// fast compression and adaptive filtering per row (as the `image` crate wrote it before).
pub fn encode_rgba(out: impl Write, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    check_size(width, height, rgba)?;
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header().context("writing PNG")?;
    writer.write_image_data(rgba).context("writing PNG")?;
    writer.finish().context("writing PNG")
}

/// The width, height and RGBA pixels of a PNG that [`encode_rgba`] wrote.
#[cfg(test)]
pub(crate) fn decode_rgba(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgba).unwrap();
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Rgba, png::BitDepth::Eight)
    );
    rgba.truncate(info.buffer_size());
    (info.width, info.height, rgba)
}

fn check_size(width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    if rgba.len() != 4 * width as usize * height as usize || width == 0 || height == 0 {
        bail!(
            "cannot write a {width}x{height} image from {} bytes",
            rgba.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replaces_and_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        let img: Vec<u8> = (0..4 * 3 * 2).map(|i| (i * 10) as u8).collect();
        write_rgba(&p, 3, 2, &img).unwrap();
        let read = || decode_rgba(&std::fs::read(&p).unwrap());
        assert_eq!(read(), (3, 2, img.clone()));
        write_rgba(&p, 3, 2, &img).unwrap();
        let e = write_rgba(&dir.path().join("no/such/dir.png"), 3, 2, &img).unwrap_err();
        assert!(format!("{e:#}").contains("dir.png"), "{e:#}");
        let e = write_rgba(&p, 4, 2, &img).unwrap_err();
        assert!(
            format!("{e:#}").contains("4x2 image from 24 bytes"),
            "{e:#}"
        );
        assert_eq!(read(), (3, 2, img));
    }
}
