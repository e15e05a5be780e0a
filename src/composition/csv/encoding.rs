//! The text encodings of sample files: UTF-8 (with or without a byte-order mark) and UTF-16
//! with a byte-order mark, little- or big-endian, as Excel's "Unicode text" saves a sheet.
//! Everything downstream reads UTF-8 bytes; [`Decoded`] gives them, whatever the file holds.
//!
//! A file without a mark is read as the bytes it is (UTF-8, or a legacy single-byte encoding
//! whose text cells are then decoded lossily); only a mark says UTF-16, since a guess would
//! misread ordinary files.

use std::io::{self, BufRead, BufReader, Read};

use encoding_rs::{CoderResult, Decoder, UTF_16BE, UTF_16LE};

/// A byte stream as UTF-8: the file's own bytes after a UTF-8 mark (or without one), or its
/// UTF-16 transcoded (unpaired surrogates become U+FFFD).
pub enum Decoded<R: Read> {
    Utf8(BufReader<R>),
    Utf16(Box<Utf16<R>>),
}

impl<R: Read> Decoded<R> {
    /// Reads the byte-order mark of `reader`, if any, and decodes what follows it.
    pub fn new(reader: R) -> io::Result<Self> {
        let mut input = BufReader::with_capacity(1 << 16, reader);
        let head = input.fill_buf()?;
        let decoder = if head.starts_with(b"\xFF\xFE") {
            Some(UTF_16LE.new_decoder_without_bom_handling())
        } else if head.starts_with(b"\xFE\xFF") {
            Some(UTF_16BE.new_decoder_without_bom_handling())
        } else {
            None
        };
        Ok(match decoder {
            Some(decoder) => {
                input.consume(2);
                Decoded::Utf16(Box::new(Utf16 {
                    input,
                    decoder,
                    out: vec![0; 1 << 16],
                    start: 0,
                    end: 0,
                    finished: false,
                }))
            }
            None => {
                if head.starts_with(b"\xEF\xBB\xBF") {
                    input.consume(3);
                }
                Decoded::Utf8(input)
            }
        })
    }
}

impl<R: Read> Read for Decoded<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self {
            Decoded::Utf8(input) => input.read(buf),
            Decoded::Utf16(utf16) => utf16.read(buf),
        }
    }
}

/// UTF-16 bytes transcoded to UTF-8 through a buffer of its own (so any `read` size works).
pub struct Utf16<R: Read> {
    input: BufReader<R>,
    decoder: Decoder,
    /// Transcoded bytes; `out[start..end]` not yet handed out.
    out: Vec<u8>,
    start: usize,
    end: usize,
    /// The input is at its end and everything decoded.
    finished: bool,
}

impl<R: Read> Utf16<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.start == self.end && !self.finished {
            let src = self.input.fill_buf()?;
            let last = src.is_empty();
            let (result, read, written, _) = self.decoder.decode_to_utf8(src, &mut self.out, last);
            self.input.consume(read);
            self.start = 0;
            self.end = written;
            self.finished = last && result == CoderResult::InputEmpty;
        }
        let n = buf.len().min(self.end - self.start);
        buf[..n].copy_from_slice(&self.out[self.start..self.start + n]);
        self.start += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decoded(bytes: &[u8], chunk: usize) -> Vec<u8> {
        let mut reader = Decoded::new(bytes).unwrap();
        let mut out = Vec::new();
        let mut buf = vec![0; chunk];
        loop {
            let n = reader.read(&mut buf).unwrap();
            if n == 0 {
                return out;
            }
            out.extend_from_slice(&buf[..n]);
        }
    }

    #[test]
    fn every_mark_gives_the_same_text_in_any_read_size() {
        let text = "Sample,MgO\r\n𝔸-1,7.9\n";
        let le: Vec<u8> = [0xFF, 0xFE]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_le_bytes))
            .collect();
        let be: Vec<u8> = [0xFE, 0xFF]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_be_bytes))
            .collect();
        let bom8 = [&b"\xEF\xBB\xBF"[..], text.as_bytes()].concat();
        for bytes in [text.as_bytes(), &le, &be, &bom8] {
            for chunk in [1, 3, 4096] {
                assert_eq!(decoded(bytes, chunk), text.as_bytes(), "{chunk}");
            }
        }
        // A lone surrogate and an odd last byte: replacement characters, not an error.
        assert_eq!(
            String::from_utf8(decoded(&[0xFF, 0xFE, 0x00, 0xD8, b'a', 0, 7], 16)).unwrap(),
            "\u{FFFD}a\u{FFFD}"
        );
    }
}
