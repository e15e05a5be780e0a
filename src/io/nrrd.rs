//! NRRD volumes of uint8 labels (DESIGN.md §11), for ParaView, 3D Slicer and pynrrd.
//!
//! The header follows the NRRD0004 format (teem.sourceforge.net/nrrd/format.html): `type`,
//! `dimension`, `space dimension`, `sizes`, `space directions`, `space origin`, `kinds`,
//! `centers` and `encoding`, then a blank line and the data, x fastest. NRRD places sample
//! (i, j, k) at `space origin + i·d₀ + j·d₁ + k·d₂`; with `centers: cell` each sample is the
//! centre of its cell, so `space origin` is the centre of the first voxel (half a voxel in
//! from the grid's corner) and the volume spans half a voxel beyond the first and last
//! samples.

use std::io::{self, Write};

use flate2::write::GzEncoder;
use flate2::Compression;
use glam::DVec3;

/// How the data section is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NrrdEncoding {
    /// The bytes as they are.
    Raw,
    /// One gzip stream (deflate, fast level: label volumes compress well even so).
    Gzip,
}

impl NrrdEncoding {
    pub fn name(self) -> &'static str {
        match self {
            NrrdEncoding::Raw => "raw",
            NrrdEncoding::Gzip => "gzip",
        }
    }
}

/// Geometry and description of a 3-D uint8 volume.
#[derive(Debug, Clone, PartialEq)]
pub struct NrrdHeader {
    /// Samples along each axis, x fastest in the data.
    pub sizes: [usize; 3],
    /// Centre of the first voxel, in space units (prism units here).
    pub space_origin: DVec3,
    /// The step from one sample to the next along each axis.
    pub space_directions: [DVec3; 3],
    /// One line saying what the volume holds.
    pub content: String,
    /// `key:=value` lines (newlines and `:=` in keys are replaced, so each stays one line).
    pub key_values: Vec<(String, String)>,
}

/// One line of header text: no line breaks.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

fn vector(v: DVec3) -> String {
    format!("({},{},{})", v.x, v.y, v.z)
}

impl NrrdHeader {
    /// The header text up to and including the blank line before the data.
    pub fn text(&self, encoding: NrrdEncoding) -> String {
        let [x, y, z] = self.sizes;
        let d = self.space_directions.map(vector);
        let mut h = format!(
            "NRRD0004\n\
             # Complete NRRD file format specification at:\n\
             # http://teem.sourceforge.net/nrrd/format.html\n\
             type: uint8\n\
             dimension: 3\n\
             space dimension: 3\n\
             sizes: {x} {y} {z}\n\
             space directions: {} {} {}\n\
             kinds: domain domain domain\n\
             centers: cell cell cell\n\
             space origin: {}\n\
             encoding: {}\n",
            d[0],
            d[1],
            d[2],
            vector(self.space_origin),
            encoding.name(),
        );
        if !self.content.is_empty() {
            h += &format!("content: {}\n", one_line(&self.content));
        }
        for (k, v) in &self.key_values {
            h += &format!("{}:={}\n", one_line(k).replace(":=", "="), one_line(v));
        }
        h.push('\n');
        h
    }

    /// Bytes in one z-slice.
    pub fn slice_len(&self) -> usize {
        self.sizes[0] * self.sizes[1]
    }
}

/// Writes header and data to `w`. `fill_slice(k, buf)` writes z-slice k (x fastest, then y)
/// into `buf`, which holds [`NrrdHeader::slice_len`] bytes; slices are asked for in order, so
/// a volume larger than memory can be streamed.
pub fn write_u8_volume<W: Write>(
    mut w: W,
    header: &NrrdHeader,
    encoding: NrrdEncoding,
    mut fill_slice: impl FnMut(usize, &mut [u8]),
) -> io::Result<W> {
    w.write_all(header.text(encoding).as_bytes())?;
    let mut buf = vec![0u8; header.slice_len()];
    match encoding {
        NrrdEncoding::Raw => {
            for k in 0..header.sizes[2] {
                fill_slice(k, &mut buf);
                w.write_all(&buf)?;
            }
            w.flush()?;
            Ok(w)
        }
        NrrdEncoding::Gzip => {
            // GzEncoder's header has mtime 0: the same volume gives the same bytes.
            let mut gz = GzEncoder::new(w, Compression::fast());
            for k in 0..header.sizes[2] {
                fill_slice(k, &mut buf);
                gz.write_all(&buf)?;
            }
            let mut w = gz.finish()?;
            w.flush()?;
            Ok(w)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_lines_stay_single() {
        let h = NrrdHeader {
            sizes: [2, 3, 4],
            space_origin: DVec3::new(0.25, -0.5, 1.0),
            space_directions: [DVec3::X * 0.5, DVec3::Y * 0.5, DVec3::Z * 0.125],
            content: "labels\nsecond line".into(),
            key_values: vec![("a:=b".into(), "x\ny".into())],
        };
        let t = h.text(NrrdEncoding::Raw);
        assert!(t.starts_with("NRRD0004\n"));
        assert!(t.ends_with("\n\n"));
        assert!(t.contains("\nsizes: 2 3 4\n"));
        assert!(t.contains("\nspace directions: (0.5,0,0) (0,0.5,0) (0,0,0.125)\n"));
        assert!(t.contains("\nspace origin: (0.25,-0.5,1)\n"));
        assert!(t.contains("\ncontent: labels second line\n"));
        assert!(t.contains("\na=b:=x y\n"));
        assert_eq!(t.matches("\n\n").count(), 1);
    }
}
