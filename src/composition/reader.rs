//! The streaming sample reader: CSV records to compositions, one row at a time, without
//! allocating per row (one reused [`Record`]). Ratio files are the exception: they are read
//! whole first, because whether a ratio column is in percent depends on its largest value.

use std::io::{BufRead, BufReader, Read};

use super::cells::{parse_number, CellError, Number};
use super::columns::{Basis, ColumnPlan};
use super::error::{CompositionError, RowIssue};
use super::formula::{Analysis, Formula, Placement};
use super::records::{Record, RecordReader};

/// How to read a sample file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The first bad row is an error ([`CompositionError::Strict`]) instead of being skipped.
    /// Default false.
    pub strict: bool,
    /// Recalculate Fe³⁺ with Droop (1987) even when FeO and Fe₂O₃ are both given (their iron
    /// then counts as total iron). Default false: both are used as measured.
    pub recalculate_fe3: bool,
}

/// A ratio column whose largest value exceeds this is in percent.
pub const PERCENT_THRESHOLD: f64 = 1.5;

/// The composition of one good row, without its text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParsedRow {
    /// Physical 1-based line where the row starts (the header is line 1), also when an earlier
    /// quoted field spans lines.
    pub line: u64,
    /// The recalculated formula; `None` for a file that gives ratios directly.
    pub formula: Option<Formula>,
    pub placement: Placement,
}

/// Reads a sample CSV row by row.
///
/// The delimiter (comma, semicolon or tab) is the one most frequent in the header line; a UTF-8
/// byte-order mark is skipped; CRLF and quoted fields (with doubled quotes and newlines inside)
/// are handled by [`RecordReader`].
pub struct SampleReader<R: Read> {
    source: String,
    records: RecordReader<R>,
    plan: ColumnPlan,
    record: Record,
    /// The remaining rows of a ratio file, which is read whole on opening.
    buffered: Option<std::vec::IntoIter<Record>>,
    /// Per ratio column (Cr#, Fe3#, height): whether its values are percent.
    percent: [bool; 3],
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
        let mut input = BufReader::with_capacity(1 << 16, reader);
        let head = input.fill_buf().map_err(io_error)?;
        let bom = head.starts_with(b"\xEF\xBB\xBF");
        let delimiter = sniff_delimiter(if bom { &head[3..] } else { head });
        if bom {
            input.consume(3);
        }
        let mut records = RecordReader::new(input, delimiter);
        let mut header = Record::default();
        records.read(&mut header).map_err(io_error)?;
        let fields: Vec<&[u8]> = header.iter().collect();
        let plan = ColumnPlan::new(&source, &fields, opts.recalculate_fe3)?;
        let mut reader = SampleReader {
            source,
            records,
            plan,
            record: header,
            buffered: None,
            percent: [false; 3],
        };
        if let Basis::Ratios { cr, fe3, z, .. } = reader.plan.basis {
            reader.read_ratio_file([cr, fe3, z])?;
        }
        Ok(reader)
    }

    /// The file's name as messages give it.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Which columns give the composition and which are text.
    pub fn plan(&self) -> &ColumnPlan {
        &self.plan
    }

    /// The next data row: `Ok(None)` at the end, `Ok(Some(Err(issue)))` for a bad row (the
    /// caller decides whether to skip it), `Err` when the input itself fails.
    pub fn next_row(&mut self) -> Result<Option<Result<ParsedRow, RowIssue>>, CompositionError> {
        let more = match &mut self.buffered {
            Some(rows) => rows.next().map(|r| self.record = r).is_some(),
            None => self
                .records
                .read(&mut self.record)
                .map_err(|error| CompositionError::Io {
                    path: self.source.clone(),
                    error,
                })?,
        };
        Ok(more.then(|| self.parse_record()))
    }

    /// The raw text cells of the row last returned by [`SampleReader::next_row`], in the order
    /// of the plan's `text_headers` (unsanitized; see [`super::cells::sanitize_text`]).
    pub fn text_fields(&self) -> impl Iterator<Item = &[u8]> + '_ {
        self.plan
            .text
            .iter()
            .map(|&i| self.record.get(i).unwrap_or_default())
    }

    fn read_ratio_file(&mut self, columns: [usize; 3]) -> Result<(), CompositionError> {
        let mut rows = Vec::new();
        let mut largest = [f64::NEG_INFINITY; 3];
        while self
            .records
            .read(&mut self.record)
            .map_err(|error| CompositionError::Io {
                path: self.source.clone(),
                error,
            })?
        {
            for (max, &col) in largest.iter_mut().zip(&columns) {
                if let Some(Ok(Number::Value(v))) = self.record.get(col).map(parse_number) {
                    *max = max.max(v);
                }
            }
            rows.push(self.record.clone());
        }
        self.percent = largest.map(|m| m > PERCENT_THRESHOLD);
        self.buffered = Some(rows.into_iter());
        Ok(())
    }

    fn line(&self) -> u64 {
        self.record.line()
    }

    fn issue(&self, field: Option<usize>, reason: String) -> RowIssue {
        RowIssue {
            line: self.line(),
            column: field.map(|i| i + 1),
            reason,
        }
    }

    fn parse_record(&self) -> Result<ParsedRow, RowIssue> {
        let (width, n) = (self.plan.width, self.record.len());
        if n < width {
            return Err(self.issue(None, format!("has {n} fields, the header has {width}")));
        }
        // Extra fields are tolerated when empty (trailing delimiters of spreadsheet exports).
        if let Some(extra) = (width..n).find(|&i| !self.record[i].trim_ascii().is_empty()) {
            return Err(self.issue(
                Some(extra),
                format!("has {n} fields, the header has {width}"),
            ));
        }
        if self.record.iter().all(|f| f.trim_ascii().is_empty()) {
            return Err(self.issue(None, "the row is empty".to_string()));
        }
        let (formula, placement) = match &self.plan.basis {
            Basis::Oxides {
                columns,
                fe3_measured,
            } => {
                let mut analysis = Analysis {
                    fe3_measured: *fe3_measured,
                    ..Analysis::default()
                };
                for &(i, oxide) in columns {
                    analysis.wt[oxide.index()] = self.amount(i)?;
                }
                let formula = analysis
                    .formula()
                    .map_err(|e| self.issue(None, e.to_string()))?;
                let placement = formula
                    .placement()
                    .map_err(|e| self.issue(None, e.to_string()))?;
                (Some(formula), placement)
            }
            &Basis::Ratios {
                cr,
                fe3,
                z,
                z_is_mg,
            } => (None, self.ratio_placement([cr, fe3, z], z_is_mg)?),
        };
        Ok(ParsedRow {
            line: self.line(),
            formula,
            placement,
        })
    }

    /// An oxide cell in wt%: blank is 0; negative or non-finite is a bad row.
    fn amount(&self, i: usize) -> Result<f64, RowIssue> {
        match self.number(i)? {
            Number::Blank => Ok(0.0),
            Number::Value(v) if v < 0.0 => {
                Err(self.issue(Some(i), format!("{}: {v} is negative", self.plan.names[i])))
            }
            Number::Value(v) => Ok(v),
        }
    }

    fn number(&self, i: usize) -> Result<Number, RowIssue> {
        parse_number(&self.record[i]).map_err(|e| {
            let name = &self.plan.names[i];
            let reason = match e {
                CellError::NotNumber(q) => format!("{name}: {q} is not a number"),
                CellError::NotFinite(q) => format!("{name}: {q} is not finite"),
            };
            self.issue(Some(i), reason)
        })
    }

    /// A ratio cell as a fraction (`None` when blank), checked to lie in [0, 1].
    fn ratio(&self, k: usize, i: usize) -> Result<Option<f64>, RowIssue> {
        let Number::Value(raw) = self.number(i)? else {
            return Ok(None);
        };
        let value = if self.percent[k] { raw / 100.0 } else { raw };
        if !(0.0..=1.0).contains(&value) {
            let range = if self.percent[k] {
                "[0, 100] (the column is in percent)"
            } else {
                "[0, 1]"
            };
            let name = &self.plan.names[i];
            return Err(self.issue(Some(i), format!("{name}: {raw} is outside {range}")));
        }
        Ok(Some(value))
    }

    fn ratio_placement(&self, cols: [usize; 3], z_is_mg: bool) -> Result<Placement, RowIssue> {
        let required = |k: usize| {
            self.ratio(k, cols[k])?.ok_or_else(|| {
                self.issue(
                    Some(cols[k]),
                    format!("{}: blank", self.plan.names[cols[k]]),
                )
            })
        };
        let cr = self.ratio(0, cols[0])?;
        let mut fe3 = required(1)?;
        let z = required(2)?;
        if cr.is_none() {
            // Cr# is undefined only where Cr + Al = 0, that is at Fe3# = 1.
            if (fe3 - 1.0).abs() > 1e-9 {
                return Err(self.issue(
                    Some(cols[0]),
                    format!(
                        "{}: blank, but Fe3# is {fe3} (Cr# is undefined only where Cr + Al = 0, \
                         at Fe3# = 1)",
                        self.plan.names[cols[0]]
                    ),
                ));
            }
            fe3 = 1.0;
        }
        let fe2 = if z_is_mg { 1.0 - z } else { z };
        let mut placement = Placement::from_ratios(cr, fe3, fe2);
        if z_is_mg {
            placement.mg_num = z;
        }
        Ok(placement)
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
