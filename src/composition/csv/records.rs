//! CSV records with exact physical line numbers.
//!
//! The csv crate takes a record's line before it skips the line ends in front of the record,
//! so after a blank line or a CRLF line end it names the line before. A bad row must be named
//! by its real line, so records are parsed with csv-core directly and lines counted here: a
//! record's line is 1 + the number of line breaks (`\n`, `\r\n` or a lone `\r`) before its first
//! byte (a quoted field spanning lines counts all its lines). csv-core accepts every byte
//! sequence (stray quotes are read as data), so the only errors are I/O errors; a quoted field
//! still open at the end of the input is flagged on its record ([`Record::open_quote`]) for the
//! caller to report.

use std::io::{self, BufRead, BufReader, Read};
use std::ops::Index;

use csv_core::ReadRecordResult;

/// One CSV record: its fields (bytes, unquoted) and the line where it starts.
///
/// Reused from row to row: reading into it keeps its buffers, so there is no allocation per row
/// once they have grown to the longest record.
#[derive(Debug, Clone, Default)]
pub struct Record {
    data: Vec<u8>,
    /// End offset in `data` of each field; only the first `fields` entries are valid.
    ends: Vec<usize>,
    fields: usize,
    line: u64,
    /// The input ended inside a quoted field of this record (its last field).
    open_quote: bool,
}

impl Record {
    /// Physical 1-based line where the record starts.
    pub fn line(&self) -> u64 {
        self.line
    }

    /// Number of fields.
    pub fn len(&self) -> usize {
        self.fields
    }

    pub fn is_empty(&self) -> bool {
        self.fields == 0
    }

    /// Whether the input ended inside a quoted field, the last one: its closing quote is
    /// missing, so everything after the opening quote (later lines included) is in it.
    pub fn open_quote(&self) -> bool {
        self.open_quote
    }

    /// Field `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<&[u8]> {
        if i >= self.fields {
            return None;
        }
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        Some(&self.data[start..self.ends[i]])
    }

    /// A copy holding only the bytes in use, for keeping many records in memory.
    pub fn compact(&self) -> Record {
        let used = if self.fields == 0 {
            0
        } else {
            self.ends[self.fields - 1]
        };
        Record {
            data: self.data[..used].to_vec(),
            ends: self.ends[..self.fields].to_vec(),
            fields: self.fields,
            line: self.line,
            open_quote: self.open_quote,
        }
    }

    /// The fields in order.
    pub fn iter(&self) -> impl Iterator<Item = &[u8]> + '_ {
        (0..self.fields).filter_map(|i| self.get(i))
    }
}

impl Index<usize> for Record {
    type Output = [u8];
    /// Field `i`; panics when `i >= self.len()`, like a slice.
    fn index(&self, i: usize) -> &[u8] {
        self.get(i).expect("field index out of range")
    }
}

/// Reads [`Record`]s from a byte stream with a given delimiter; `"` quotes, doubled quotes
/// escape, and `\n`, `\r` and `\r\n` end records. Blank lines are skipped.
pub struct RecordReader<R: Read> {
    input: BufReader<R>,
    core: csv_core::Reader,
    breaks: LineBreaks,
}

/// Line breaks consumed so far: `\n`, `\r\n` and a lone `\r` (old Mac files) count one each.
#[derive(Default)]
struct LineBreaks {
    newlines: u64,
    /// The last byte consumed was `\r` (a `\n` right after it is the same line break).
    after_cr: bool,
}

impl LineBreaks {
    fn count(&mut self, bytes: &[u8]) {
        if !bytes.contains(&b'\r') {
            // The common case, vectorized: no carriage return in this stretch.
            let lf = bytes.iter().filter(|&&b| b == b'\n').count() as u64;
            let joined = self.after_cr && bytes.first() == Some(&b'\n');
            self.newlines += lf - u64::from(joined);
            if !bytes.is_empty() {
                self.after_cr = false;
            }
            return;
        }
        for &b in bytes {
            match b {
                b'\n' if self.after_cr => self.after_cr = false,
                b'\n' => self.newlines += 1,
                b'\r' => {
                    self.newlines += 1;
                    self.after_cr = true;
                }
                _ => self.after_cr = false,
            }
        }
    }
}

impl<R: Read> RecordReader<R> {
    /// Reads records from `input` (positioned at the first byte of the header line, which is
    /// line 1).
    pub fn new(input: BufReader<R>, delimiter: u8) -> Self {
        RecordReader {
            input,
            core: csv_core::ReaderBuilder::new().delimiter(delimiter).build(),
            breaks: LineBreaks::default(),
        }
    }

    /// Reads the next record into `record`; `Ok(false)` at the end of the input.
    pub fn read(&mut self, record: &mut Record) -> io::Result<bool> {
        self.skip_line_ends()?;
        record.line = self.breaks.newlines + 1;
        if record.data.len() < 256 {
            record.data.resize(256, 0);
        }
        if record.ends.len() < 32 {
            record.ends.resize(32, 0);
        }
        let (mut out, mut ends) = (0, 0);
        record.open_quote = false;
        // At the end of the input one line end is fed before the end itself: it ends the
        // record, unless a quoted field is still open and csv-core copies it as data. That is
        // the only way to see csv-core's quote state.
        let mut probed = false;
        loop {
            let input = self.input.fill_buf()?;
            let probing = input.is_empty() && !probed;
            let feed: &[u8] = if probing { b"\n" } else { input };
            let (result, nin, nout, nend) =
                self.core
                    .read_record(feed, &mut record.data[out..], &mut record.ends[ends..]);
            if probing {
                probed = nin == 1;
                record.open_quote |= nout == 1;
            } else {
                self.breaks.count(&input[..nin]);
                self.input.consume(nin);
            }
            out += nout;
            ends += nend;
            match result {
                ReadRecordResult::InputEmpty => {}
                ReadRecordResult::OutputFull => {
                    let n = record.data.len();
                    record.data.resize(2 * n, 0);
                }
                ReadRecordResult::OutputEndsFull => {
                    let n = record.ends.len();
                    record.ends.resize(2 * n, 0);
                }
                ReadRecordResult::Record => {
                    if record.open_quote {
                        // The probe's line end is not part of the field.
                        record.ends[ends - 1] -= 1;
                    }
                    record.fields = ends;
                    return Ok(true);
                }
                ReadRecordResult::End => {
                    record.fields = 0;
                    return Ok(false);
                }
            }
        }
    }

    /// Consumes the line ends before the next record, counting them.
    fn skip_line_ends(&mut self) -> io::Result<()> {
        loop {
            let input = self.input.fill_buf()?;
            let skip = input
                .iter()
                .position(|&b| b != b'\n' && b != b'\r')
                .unwrap_or(input.len());
            let exhausted = skip == input.len();
            self.breaks.count(&input[..skip]);
            self.input.consume(skip);
            if !exhausted || skip == 0 {
                return Ok(());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records(text: &[u8]) -> Vec<(u64, Vec<String>)> {
        // A tiny buffer, so that records and line ends straddle refills.
        let mut reader = RecordReader::new(BufReader::with_capacity(3, text), b',');
        let mut record = Record::default();
        let mut all = Vec::new();
        while reader.read(&mut record).unwrap() {
            let fields = record
                .iter()
                .map(|f| String::from_utf8_lossy(f).into_owned())
                .collect();
            all.push((record.line(), fields));
        }
        all
    }

    #[test]
    fn a_lone_carriage_return_is_a_line_break() {
        let got = records(b"a,b\r1,2\r\n3,4\n\r5,6");
        let lines: Vec<u64> = got.iter().map(|r| r.0).collect();
        assert_eq!(lines, [1, 2, 3, 5]);
    }

    #[test]
    fn lines_after_blank_lines_crlf_and_multiline_fields() {
        let got = records(b"h1,h2\r\n\r\na,b\n\n\nlong field value,\"x\ny\r\nz\"\r\nlast");
        let want: Vec<(u64, Vec<String>)> = vec![
            (1, vec!["h1".into(), "h2".into()]),
            (3, vec!["a".into(), "b".into()]),
            (6, vec!["long field value".into(), "x\ny\r\nz".into()]),
            (9, vec!["last".into()]),
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn many_fields_grow_the_buffers() {
        let line = (0..100)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(",");
        let got = records(format!("{line}\n{line}").as_bytes());
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].0, 2);
        assert_eq!(got[1].1.len(), 100);
        assert_eq!(got[1].1[99], "99");
    }

    #[test]
    fn compact_records_keep_their_fields_and_can_be_reused() {
        let mut reader = RecordReader::new(BufReader::new(&b"a,bc,\n\"x\"\"y\",z\n"[..]), b',');
        let mut record = Record::default();
        assert!(reader.read(&mut record).unwrap());
        let mut small = record.compact();
        assert_eq!(small.data.len(), 3);
        assert_eq!(small.iter().collect::<Vec<_>>(), [&b"a"[..], b"bc", b""]);
        assert!(reader.read(&mut small).unwrap());
        assert_eq!(small.iter().collect::<Vec<_>>(), [&b"x\"y"[..], b"z"]);
        assert_eq!(small.line(), 2);
    }

    #[test]
    fn a_quote_open_at_the_end_is_flagged() {
        let flags = |text: &[u8]| -> Vec<bool> {
            let mut reader = RecordReader::new(BufReader::with_capacity(3, text), b',');
            let mut record = Record::default();
            let mut all = Vec::new();
            while reader.read(&mut record).unwrap() {
                all.push(record.open_quote());
            }
            all
        };
        assert_eq!(flags(b"a,b\n10,\"30"), [false, true]);
        assert_eq!(flags(b"a,b\n10,\"30\n1,2\n"), [false, true]);
        assert_eq!(flags(b"a,b\n10,\"30\""), [false, false]);
        assert_eq!(flags(b"a,b\n10,\"3\"\"\"\n\n"), [false, false]);
        assert_eq!(flags(b"a,b\n10,5\"0"), [false, false]);
        assert_eq!(records(b"h\n\"x\ny")[1].1, ["x\ny"], "no line end added");
    }

    #[test]
    fn empty_inputs() {
        assert!(records(b"").is_empty());
        assert!(records(b"\r\n\n\r").is_empty());
    }
}
