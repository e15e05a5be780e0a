//! NPY arrays (NumPy format 1.0): the float32 thickness images of DESIGN.md §11.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context};

use super::output::write_replacing;

/// The header of a C-ordered little-endian float32 array of `shape`, padded so the data starts
/// at a multiple of 64 bytes.
fn header(shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + length (2) + dict + '\n'
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    dict.push('\n');
    let mut h = b"\x93NUMPY\x01\x00".to_vec();
    h.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    h.extend_from_slice(dict.as_bytes());
    h
}

/// Writes `data` (C order) as a float32 array of `shape` to `path`, whole or not at all
/// ([`super::output`]).
pub fn write_f32(path: &Path, shape: &[usize], data: &[f32]) -> anyhow::Result<()> {
    write_replacing(path, |out| {
        encode_f32(out, shape, data).with_context(|| path.display().to_string())
    })
}

/// Encodes the array as NPY into `out` (see [`write_f32`]).
pub fn encode_f32(mut out: impl Write, shape: &[usize], data: &[f32]) -> anyhow::Result<()> {
    check_shape(shape, data)?;
    out.write_all(&header(shape))?;
    let mut bytes = Vec::with_capacity(data.len() * 4);
    for v in data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    out.write_all(&bytes).context("writing NPY")
}

fn check_shape(shape: &[usize], data: &[f32]) -> anyhow::Result<()> {
    if shape.iter().product::<usize>() != data.len() {
        bail!("shape {shape:?} does not hold {} values", data.len());
    }
    Ok(())
}

/// Reads a float32 array written by [`write_f32`] (little-endian, C order): its shape and data.
pub fn read_f32(path: &Path) -> anyhow::Result<(Vec<usize>, Vec<f32>)> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let bad = |why: &str| anyhow::anyhow!("{}: not a float32 NPY file: {why}", path.display());
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" || bytes[6] != 1 {
        return Err(bad("no NPY 1.0 magic"));
    }
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let dict = bytes
        .get(10..10 + len)
        .and_then(|d| std::str::from_utf8(d).ok())
        .ok_or_else(|| bad("truncated header"))?;
    if !dict.contains("'descr': '<f4'") || !dict.contains("'fortran_order': False") {
        return Err(bad("not little-endian float32 in C order"));
    }
    let shape_text = dict
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<anyhow::Result<Vec<usize>>>()?;
    let body = &bytes[10 + len..];
    let n: usize = shape.iter().product();
    if body.len() != 4 * n {
        return Err(bad("data length does not match the shape"));
    }
    let data = body
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok((shape, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_round_trips() {
        for shape in [vec![3usize], vec![2, 3, 4], vec![1080, 1920, 3]] {
            let h = header(&shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(*h.last().unwrap(), b'\n');
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.npy");
        let data: Vec<f32> = (0..24).map(|i| i as f32 * 0.5).collect();
        write_f32(&p, &[2, 3, 4], &data).unwrap();
        let (shape, back) = read_f32(&p).unwrap();
        assert_eq!((shape, back), (vec![2, 3, 4], data.clone()));
        // A shape that does not fit is refused, and the file written before stays.
        assert!(write_f32(&p, &[5], &data).is_err());
        assert_eq!(read_f32(&p).unwrap().1, data);
    }
}
