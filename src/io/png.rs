//! PNG output of rendered frames.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context};
use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

use super::output::write_replacing;

/// Writes an 8-bit sRGB RGBA image (`rgba.len() == 4·width·height`, row 0 at the top) to
/// `path`, whole or not at all ([`super::output`]).
pub fn write_rgba(path: &Path, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    write_replacing(path, |out| {
        encode_rgba(out, width, height, rgba).with_context(|| path.display().to_string())
    })
}

/// Encodes the image as PNG into `out` (see [`write_rgba`]).
pub fn encode_rgba(out: impl Write, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    check_size(width, height, rgba)?;
    PngEncoder::new(out)
        .write_image(rgba, width, height, ExtendedColorType::Rgba8)
        .context("writing PNG")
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
        let back = image::open(&p).unwrap().to_rgba8();
        assert_eq!(back.as_raw(), &img);
        write_rgba(&p, 3, 2, &img).unwrap();
        let e = write_rgba(&dir.path().join("no/such/dir.png"), 3, 2, &img).unwrap_err();
        assert!(format!("{e:#}").contains("dir.png"), "{e:#}");
        let e = write_rgba(&p, 4, 2, &img).unwrap_err();
        assert!(
            format!("{e:#}").contains("4x2 image from 24 bytes"),
            "{e:#}"
        );
        assert_eq!(image::open(&p).unwrap().to_rgba8().as_raw(), &img);
    }
}
