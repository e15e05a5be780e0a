//! The streaming sample reader: CSV records to compositions, one row at a time, without
//! allocating per row (one reused [`Record`]). Ratio files are the exception: they are read
//! whole first, because whether a ratio column is in percent depends on its largest value.

use std::io::{BufRead, BufReader, Read};

use super::cells::{parse_number, Number};
use super::columns::{Basis, ColumnPlan};
use super::encoding::Decoded;
use super::error::{CompositionError, RowIssue};
use super::records::{Record, RecordReader};
use super::rows::{ParsedRow, RowParser, PERCENT_THRESHOLD};

/// How to read a sample file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The first bad row is an error ([`CompositionError::Strict`]) instead of being skipped.
    /// Default false.
    pub strict: bool,
    /// Recalculate Fe³⁺ with Droop (1987) even when FeO and Fe₂O₃ are both given (their iron
    /// then counts as total iron). Default false: both are used as measured.
    pub recalculate_fe3: bool,
    /// The sheet to read of a spreadsheet (.xlsx, .xls, .ods); `None`: its first sheet. Default
    /// `None`. A text file has no sheets: naming one for it is an error
    /// ([`CompositionError::SheetOfText`]).
    pub sheet: Option<String>,
}

/// Reads a sample CSV row by row.
///
/// The delimiter (comma, semicolon or tab) is the one most frequent in the header line; the
/// text is UTF-8 (a byte-order mark skipped) or UTF-16 with a mark ([`Decoded`]); CRLF and quoted fields (with doubled quotes and newlines inside)
/// are handled by [`RecordReader`].
pub struct SampleReader<R: Read> {
    source: String,
    records: RecordReader<Decoded<R>>,
    parser: RowParser,
    /// The record last read by [`SampleReader::next_row`].
    record: Record,
    /// The remaining rows of a ratio file, which is read whole on opening.
    buffered: Option<std::vec::IntoIter<Record>>,
}

impl<R: Read> SampleReader<R> {
    /// Opens `reader` and plans its columns from the header. `source` names it in messages.
    pub fn new(
        source: impl Into<String>,
        reader: R,
        opts: &ReadOptions,
    ) -> Result<Self, CompositionError> {
        let source = source.into();
        let io_error = |error| CompositionError::Io {
            path: source.clone(),
            error,
        };
        let decoded = Decoded::new(reader).map_err(io_error)?;
        let mut input = BufReader::with_capacity(1 << 16, decoded);
        let delimiter = sniff_delimiter(input.fill_buf().map_err(io_error)?);
        let mut records = RecordReader::new(input, delimiter);
        let mut header = Record::default();
        records.read(&mut header).map_err(io_error)?;
        if header.open_quote() {
            return Err(CompositionError::UnclosedHeaderQuote {
                path: source,
                column: header.len(),
            });
        }
        let fields: Vec<&[u8]> = header.iter().collect();
        let plan = ColumnPlan::new(&source, &fields, opts.recalculate_fe3)?;
        let ratio_columns = match plan.basis {
            Basis::Ratios { cr, fe3, z, .. } => Some([cr, fe3, z]),
            Basis::Oxides { .. } => None,
        };
        let mut reader = SampleReader {
            source,
            records,
            parser: RowParser::new(plan, [false; 3]),
            record: header,
            buffered: None,
        };
        if let Some(columns) = ratio_columns {
            reader.read_ratio_file(columns)?;
        }
        Ok(reader)
    }

    /// The file's name as messages give it.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Which columns give the composition and which are text.
    pub fn plan(&self) -> &ColumnPlan {
        self.parser.plan()
    }

    /// The parser of this file's records, to use with [`SampleReader::read_record`].
    pub fn parser(&self) -> &RowParser {
        &self.parser
    }

    /// Reads the next raw record into `record`; `Ok(false)` at the end. Parse it with
    /// [`SampleReader::parser`] (on any thread).
    pub fn read_record(&mut self, record: &mut Record) -> Result<bool, CompositionError> {
        match &mut self.buffered {
            Some(rows) => Ok(rows.next().map(|r| *record = r).is_some()),
            None => self
                .records
                .read(record)
                .map_err(|error| CompositionError::Io {
                    path: self.source.clone(),
                    error,
                }),
        }
    }

    /// The next data row: `Ok(None)` at the end, `Ok(Some(Err(issue)))` for a bad row (the
    /// caller decides whether to skip it), `Err` when the input itself fails.
    pub fn next_row(&mut self) -> Result<Option<Result<ParsedRow, RowIssue>>, CompositionError> {
        let mut record = std::mem::take(&mut self.record);
        let more = self.read_record(&mut record);
        self.record = record;
        Ok(more?.then(|| self.parser.parse(&self.record)))
    }

    /// The raw text cells of the row last returned by [`SampleReader::next_row`], in the order
    /// of the plan's `text_headers` (unsanitized; see [`crate::text::sanitize_bytes`]).
    pub fn text_fields(&self) -> impl Iterator<Item = &[u8]> + '_ {
        self.parser.text_fields(&self.record)
    }

    fn read_ratio_file(&mut self, columns: [usize; 3]) -> Result<(), CompositionError> {
        let mut rows = Vec::new();
        let mut largest = [f64::NEG_INFINITY; 3];
        let mut record = Record::default();
        while self.read_record(&mut record)? {
            for (max, &col) in largest.iter_mut().zip(&columns) {
                if let Some(Ok(Number::Value(v))) = record.get(col).map(parse_number) {
                    *max = max.max(v);
                }
            }
            rows.push(record.compact());
        }
        let percent = largest.map(|m| m > PERCENT_THRESHOLD);
        self.parser = RowParser::new(self.parser.plan().clone(), percent);
        self.buffered = Some(rows.into_iter());
        Ok(())
    }
}

/// The delimiter most frequent outside quotes in the first line of `head`: comma, semicolon or
/// tab (comma on a tie or when there is none).
fn sniff_delimiter(head: &[u8]) -> u8 {
    let mut counts = [0usize; 3];
    let mut quoted = false;
    for &b in head {
        match b {
            b'"' => quoted = !quoted,
            b'\n' if !quoted => break,
            b',' if !quoted => counts[0] += 1,
            b';' if !quoted => counts[1] += 1,
            b'\t' if !quoted => counts[2] += 1,
            _ => {}
        }
    }
    let candidates = [b',', b';', b'\t'];
    let mut best = 0;
    for k in 1..3 {
        if counts[k] > counts[best] {
            best = k;
        }
    }
    candidates[best]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delimiter_is_the_most_frequent() {
        assert_eq!(sniff_delimiter(b"a,b,c\n1;2;3;4;5"), b',');
        assert_eq!(sniff_delimiter(b"a;b;\"c,d,e\"\n"), b';');
        assert_eq!(sniff_delimiter(b"a\tb\tc"), b'\t');
        assert_eq!(sniff_delimiter(b"single"), b',');
    }
}
