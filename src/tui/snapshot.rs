//! Files the view saves under new names: `prismview-0001.png`, `prismview-0002.png`, … (and
//! `.csv`, `.json`, each extension counting on its own) in a directory, each created with
//! `create_new`, so an existing file is never overwritten (not even by another prismview
//! saving into the same directory at the same moment). A file that cannot be written whole is
//! removed.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::io::png;
use crate::render::Frame;

/// The highest number tried.
const LAST: u32 = 9999;

/// Creates the first free `prismview-NNNN.EXT` in `dir`.
fn create_new(dir: &Path, ext: &str) -> anyhow::Result<(PathBuf, File)> {
    for n in 1..=LAST {
        let path = dir.join(format!("prismview-{n:04}.{ext}"));
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(f) => return Ok((path, f)),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e).with_context(|| format!("{}", path.display())),
        }
    }
    anyhow::bail!(
        "{}: prismview-0001.{ext} … prismview-{LAST}.{ext} all exist",
        dir.display()
    )
}

/// Writes under a new `prismview-NNNN.EXT` in `dir` what `write` writes, and returns the path;
/// on an error the file is removed.
fn save_new(
    dir: &Path,
    ext: &str,
    write: impl FnOnce(&mut BufWriter<File>) -> anyhow::Result<()>,
) -> anyhow::Result<PathBuf> {
    let (path, file) = create_new(dir, ext)?;
    let mut out = BufWriter::new(file);
    let written = write(&mut out).and_then(|()| Ok(out.flush()?));
    if let Err(e) = written {
        // Leave no truncated file behind.
        let _ = std::fs::remove_file(&path);
        return Err(e).with_context(|| format!("{}", path.display()));
    }
    Ok(path)
}

/// Writes `frame` as an RGBA PNG under a new name in `dir` and returns the path.
pub fn save_png(dir: &Path, frame: &Frame) -> anyhow::Result<PathBuf> {
    save_new(dir, "png", |out| {
        png::encode_rgba(out, frame.width, frame.height, &frame.rgba)
    })
}

/// Writes `bytes` under a new `prismview-NNNN.EXT` in `dir` and returns the path.
pub fn save_bytes(dir: &Path, ext: &str, bytes: &[u8]) -> anyhow::Result<PathBuf> {
    save_new(dir, ext, |out| Ok(out.write_all(bytes)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderStats;

    fn frame() -> Frame {
        Frame {
            width: 3,
            height: 2,
            rgba: Vec::from_iter(0..24).into(),
            solids: 0,
            thickness: vec![0.0; 6].into(),
            color_top: None,
            stats: RenderStats::default(),
        }
    }

    #[test]
    fn names_count_up_and_never_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("prismview-0001.png"), b"keep").unwrap();
        let a = save_png(dir.path(), &frame()).unwrap();
        let b = save_png(dir.path(), &frame()).unwrap();
        assert_eq!(a.file_name().unwrap(), "prismview-0002.png");
        assert_eq!(b.file_name().unwrap(), "prismview-0003.png");
        assert_eq!(
            std::fs::read(dir.path().join("prismview-0001.png")).unwrap(),
            b"keep"
        );
        let back = png::decode_rgba(&std::fs::read(&a).unwrap());
        assert_eq!(back, (3, 2, frame().rgba.to_vec()));
    }

    #[test]
    fn each_extension_counts_on_its_own() {
        let dir = tempfile::tempdir().unwrap();
        save_png(dir.path(), &frame()).unwrap();
        let csv = save_bytes(dir.path(), "csv", b"a,b\n").unwrap();
        std::fs::write(dir.path().join("prismview-0001.json"), b"{}").unwrap();
        let json = save_bytes(dir.path(), "json", b"[]").unwrap();
        assert_eq!(csv.file_name().unwrap(), "prismview-0001.csv");
        assert_eq!(json.file_name().unwrap(), "prismview-0002.json");
        assert_eq!(std::fs::read(&csv).unwrap(), b"a,b\n");
        assert_eq!(
            std::fs::read(dir.path().join("prismview-0001.json")).unwrap(),
            b"{}"
        );
    }

    #[test]
    fn a_missing_directory_is_named() {
        let e = save_png(Path::new("/nonexistent/dir"), &frame()).unwrap_err();
        assert!(
            format!("{e:#}").contains("/nonexistent/dir/prismview-0001.png"),
            "{e:#}"
        );
    }
}
