//! The kitty graphics protocol: the view as one zlib-compressed RGB image, sent in chunks of
//! base64 and shown scaled to the view's cells.
//!
//! Every frame transmits and places the image under the same image id and placement id, so the
//! terminal replaces the previous frame in place. The first chunk carries all the keys
//! (`a=T,f=24,o=z,s=W,v=H,c=COLS,r=ROWS,i=ID,p=1,q=2,C=1,m=…`), the others only `m` and `q`;
//! every chunk but the last has `m=1` and exactly 4096 base64 bytes (a multiple of 4, as the
//! protocol requires), the last `m=0`. `q=2` keeps the terminal from answering, `C=1` from
//! moving the cursor.

use std::io::Write;

use base64::Engine;
use flate2::{Compress, Compression, FlushCompress, Status};

use super::RgbaImage;

/// Base64 bytes a chunk.
pub const CHUNK: usize = 4096;
/// The placement id: one placement per image.
const PLACEMENT: u32 = 1;

/// A kitty encoder for one image id; it keeps its buffers between frames.
pub struct KittyEncoder {
    id: u32,
    rgb: Vec<u8>,
    zlib: Vec<u8>,
    compress: Compress,
    out: Vec<u8>,
}

impl KittyEncoder {
    /// An encoder whose frames all use image id `id` (1 … 2³²−1; 0 is taken as 1).
    pub fn new(id: u32) -> Self {
        KittyEncoder {
            id: id.max(1),
            rgb: Vec::new(),
            zlib: Vec::new(),
            // Fast compression: the image is re-sent every frame, and the link, not the ratio,
            // is usually what hurts; level 1 already shrinks smooth renders many times.
            compress: Compress::new(Compression::fast(), true),
            out: Vec::new(),
        }
    }

    /// The escape sequence that shows `image` over `cols × rows` cells from the cursor.
    pub fn encode(&mut self, image: RgbaImage<'_>, cols: u16, rows: u16) -> &[u8] {
        self.out.clear();
        if image.width() == 0 || image.height() == 0 || cols == 0 || rows == 0 {
            return &self.out;
        }
        self.rgb.clear();
        self.rgb.extend(
            image
                .data()
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]]),
        );
        self.deflate();
        let chunks = self.zlib.chunks(CHUNK / 4 * 3);
        let count = chunks.len();
        let mut text = [0u8; CHUNK];
        for (k, raw) in chunks.enumerate() {
            let more = (k + 1 < count) as u8;
            if k == 0 {
                // Writing into a Vec cannot fail.
                let _ = write!(
                    self.out,
                    "\x1b_Ga=T,f=24,o=z,s={},v={},c={cols},r={rows},i={},p={PLACEMENT},q=2,C=1,m={more};",
                    image.width(),
                    image.height(),
                    self.id
                );
            } else {
                let _ = write!(self.out, "\x1b_Gm={more},q=2;");
            }
            let n = base64::engine::general_purpose::STANDARD
                .encode_slice(raw, &mut text)
                .unwrap_or(0);
            self.out.extend_from_slice(&text[..n]);
            self.out.extend_from_slice(b"\x1b\\");
        }
        &self.out
    }

    /// The sequence that removes this image (on leaving kitty graphics or the app).
    pub fn delete(&self) -> Vec<u8> {
        format!("\x1b_Ga=d,d=I,i={},q=2\x1b\\", self.id).into_bytes()
    }

    fn deflate(&mut self) {
        self.compress.reset();
        self.zlib.clear();
        self.zlib.reserve(self.rgb.len() / 2 + 64);
        loop {
            let done = self.compress.total_in() as usize;
            let status = self.compress.compress_vec(
                &self.rgb[done..],
                &mut self.zlib,
                FlushCompress::Finish,
            );
            match status {
                Ok(Status::StreamEnd) => return,
                // Out of room: grow and carry on.
                Ok(_) => self.zlib.reserve(self.zlib.capacity().max(4096)),
                Err(_) => {
                    // A deflate failure cannot happen on in-memory input; if it did, an empty
                    // image would be sent, which the terminal ignores.
                    self.zlib.clear();
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::io::Read;

    use super::*;

    /// Splits a sequence into (keys, payload) per escape.
    fn chunks(seq: &[u8]) -> Vec<(String, String)> {
        let s = String::from_utf8(seq.to_vec()).unwrap();
        s.split("\x1b\\")
            .filter(|c| !c.is_empty())
            .map(|c| {
                let body = c.strip_prefix("\x1b_G").expect("APC G");
                let (keys, payload) = body.split_once(';').unwrap();
                (keys.to_string(), payload.to_string())
            })
            .collect()
    }

    #[test]
    fn chunks_decode_to_the_image() {
        // Noise, so the compressed image needs several chunks.
        let (w, h) = (97u32, 61u32);
        let mut seed = 7u32;
        let data: Vec<u8> = (0..w * h)
            .flat_map(|_| {
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let v = seed.to_le_bytes();
                [v[1], v[2], v[3], 255]
            })
            .collect();
        let mut enc = KittyEncoder::new(4242);
        let seq = enc
            .encode(RgbaImage::new(w, h, &data).unwrap(), 30, 10)
            .to_vec();
        let parts = chunks(&seq);
        assert!(parts.len() > 2, "{}", parts.len());
        assert_eq!(
            parts[0].0,
            "a=T,f=24,o=z,s=97,v=61,c=30,r=10,i=4242,p=1,q=2,C=1,m=1"
        );
        for (k, (keys, _)) in parts.iter().enumerate().skip(1) {
            let last = k + 1 == parts.len();
            assert_eq!(keys, if last { "m=0,q=2" } else { "m=1,q=2" });
        }
        for (_, payload) in &parts[..parts.len() - 1] {
            assert_eq!(payload.len(), CHUNK);
        }
        assert!(parts.last().unwrap().1.len() <= CHUNK);
        let b64: String = parts.iter().map(|p| p.1.as_str()).collect();
        let z = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        let mut rgb = Vec::new();
        flate2::read::ZlibDecoder::new(&z[..])
            .read_to_end(&mut rgb)
            .unwrap();
        let expected: Vec<u8> = data.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        assert_eq!(rgb, expected);
        // The next frame uses the same id: it replaces this one.
        let again = enc
            .encode(RgbaImage::new(w, h, &data).unwrap(), 30, 10)
            .to_vec();
        assert_eq!(again, seq);
    }

    #[test]
    fn a_small_image_is_one_final_chunk() {
        let data = [1, 2, 3, 255, 4, 5, 6, 255];
        let mut enc = KittyEncoder::new(9);
        let parts = chunks(enc.encode(RgbaImage::new(2, 1, &data).unwrap(), 1, 1));
        assert_eq!(parts.len(), 1);
        assert!(parts[0].0.ends_with("i=9,p=1,q=2,C=1,m=0"));
        assert_eq!(enc.delete(), b"\x1b_Ga=d,d=I,i=9,q=2\x1b\\");
    }
}
