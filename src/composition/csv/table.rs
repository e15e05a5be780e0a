//! A whole sample file in memory: the reader every scene command uses for `--samples`.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use glam::DVec3;

use super::cells::sanitized;
use super::error::{CompositionError, RowIssue};
use super::reader::{ReadOptions, SampleReader};
use super::rows::ParsedRow;
use crate::composition::formula::Formula;
use crate::composition::prism::Ratios;

/// One good row of a sample file.
///
/// # Guarantees
/// The ratios are in [0, 1], `mg_num` = 1 − `ratios.fe2_num` (to rounding), `prism` =
/// `ratios.to_prism()` lies in the prism, and `text` has one sanitized entry per
/// [`SampleTable::text_headers`].
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    /// Physical 1-based line where the row starts in the file (the header is line 1).
    pub line: u64,
    /// The text columns, free of control and bidi characters.
    pub text: Vec<String>,
    /// The Droop formula; `None` for a file that gives ratios directly.
    pub formula: Option<Formula>,
    pub ratios: Ratios,
    /// False where Cr + Al = 0 (then `ratios.cr_num` is 0 and the point is the Fe³⁺ apex edge).
    pub cr_num_defined: bool,
    /// Mg/(Mg + Fe²⁺), a fraction.
    pub mg_num: f64,
    /// Prism xyz (DESIGN.md §2).
    pub prism: DVec3,
}

impl SampleRow {
    fn new(parsed: ParsedRow, text: Vec<String>) -> SampleRow {
        let p = parsed.placement;
        SampleRow {
            line: parsed.line,
            text,
            formula: parsed.formula,
            ratios: p.ratios,
            cr_num_defined: p.cr_num_defined,
            mg_num: p.mg_num,
            prism: p.prism,
        }
    }
}

/// The good rows of a sample file and the reasons for the others.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTable {
    /// The file's name as messages give it.
    pub source: String,
    /// Names of the columns passed through as text, sanitized, in file order.
    pub text_headers: Vec<String>,
    pub rows: Vec<SampleRow>,
    /// Rows skipped, in file order; print them with [`RowIssue::in_file`] and `source`.
    pub skipped: Vec<RowIssue>,
}

/// Reads the sample file at `path`. I/O errors (missing file, a directory, unreadable) name it.
pub fn read_samples(path: &Path, opts: &ReadOptions) -> Result<SampleTable, CompositionError> {
    let source = path.display().to_string();
    let file = File::open(path).map_err(|error| CompositionError::Io {
        path: source.clone(),
        error,
    })?;
    read_samples_from_reader(&source, file, opts)
}

/// Reads samples from the text of a CSV file (the embedded demo scene); `name` is used in
/// messages as a file name would be.
pub fn read_samples_str(
    name: &str,
    text: &str,
    opts: &ReadOptions,
) -> Result<SampleTable, CompositionError> {
    read_samples_from_reader(name, text.as_bytes(), opts)
}

/// Reads samples from any byte stream (which need not be UTF-8: text cells are decoded
/// lossily); `name` is used in messages.
pub fn read_samples_from_reader<R: Read>(
    name: &str,
    reader: R,
    opts: &ReadOptions,
) -> Result<SampleTable, CompositionError> {
    let mut reader = SampleReader::new(name, reader, opts)?;
    let mut table = SampleTable {
        source: name.to_string(),
        text_headers: reader.plan().text_headers.clone(),
        rows: Vec::new(),
        skipped: Vec::new(),
    };
    while let Some(row) = reader.next_row()? {
        match row {
            Ok(parsed) => {
                let text = reader.text_fields().map(sanitized).collect();
                table.rows.push(SampleRow::new(parsed, text));
            }
            Err(issue) if opts.strict => {
                return Err(CompositionError::Strict {
                    path: name.to_string(),
                    issue,
                })
            }
            Err(issue) => table.skipped.push(issue),
        }
    }
    Ok(table)
}
