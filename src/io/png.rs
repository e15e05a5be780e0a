//! PNG output of rendered frames.

use std::fs::{File, OpenOptions};
use std::io::BufWriter;
use std::path::Path;

use anyhow::{bail, Context};
use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

/// What to do when the target file exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Replace it (an explicit `--out` on the command line).
    Overwrite,
    /// Refuse with an error naming the file (the terminal's dumps never clobber a file).
    Refuse,
}

/// Writes an 8-bit sRGB RGBA image (`rgba.len() == 4·width·height`, row 0 at the top).
pub fn write_rgba(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
    existing: Existing,
) -> anyhow::Result<()> {
    if rgba.len() != 4 * width as usize * height as usize || width == 0 || height == 0 {
        bail!(
            "{}: cannot write a {width}x{height} image from {} bytes",
            path.display(),
            rgba.len()
        );
    }
    let file = open(path, existing)?;
    let mut out = BufWriter::new(file);
    PngEncoder::new(&mut out)
        .write_image(rgba, width, height, ExtendedColorType::Rgba8)
        .with_context(|| format!("{}: writing PNG", path.display()))?;
    out.into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("{}: writing PNG", path.display()))?;
    Ok(())
}

/// Opens `path` for writing, honouring `existing`.
pub(crate) fn open(path: &Path, existing: Existing) -> anyhow::Result<File> {
    let mut o = OpenOptions::new();
    o.write(true);
    match existing {
        Existing::Overwrite => o.create(true).truncate(true),
        Existing::Refuse => o.create_new(true),
    };
    o.open(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            anyhow::anyhow!("{}: file exists; not overwriting it", path.display())
        } else {
            anyhow::Error::new(e).context(format!("{}: cannot create", path.display()))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_refuses_to_clobber() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        let img: Vec<u8> = (0..4 * 3 * 2).map(|i| (i * 10) as u8).collect();
        write_rgba(&p, 3, 2, &img, Existing::Refuse).unwrap();
        let back = image::open(&p).unwrap().to_rgba8();
        assert_eq!(back.as_raw(), &img);
        let e = write_rgba(&p, 3, 2, &img, Existing::Refuse).unwrap_err();
        assert!(e.to_string().contains("a.png: file exists"), "{e}");
        write_rgba(&p, 3, 2, &img, Existing::Overwrite).unwrap();
        let e = write_rgba(
            &dir.path().join("no/such/dir.png"),
            3,
            2,
            &img,
            Existing::Overwrite,
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("dir.png"), "{e:#}");
        assert!(write_rgba(&p, 4, 2, &img, Existing::Overwrite).is_err());
    }
}
