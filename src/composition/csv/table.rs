//! A whole sample file in memory: the reader every scene command uses for `--samples`.

use std::fs::File;
use std::io::{Cursor, Read};
use std::path::Path;

use glam::DVec3;

use super::error::{CompositionError, RowIssue};
use super::reader::{ReadOptions, SampleReader};
use super::rows::ParsedRow;
use super::workbook::{is_workbook, workbook_bytes_csv, workbook_csv};
use crate::composition::formula::Formula;
use crate::composition::prism::Ratios;
use crate::text::sanitized;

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

/// How many skipped rows [`CompositionError::NoUsableRows`] names when it is the whole story.
pub const REASONS_SHOWN: usize = 3;

/// Reads the sample file at `path`: a spreadsheet by its extension
/// ([`super::workbook::is_workbook`]), else text. I/O errors (missing file, a directory,
/// unreadable) name it; a file without a single usable row is
/// [`CompositionError::NoUsableRows`].
pub fn read_samples(path: &Path, opts: &ReadOptions) -> Result<SampleTable, CompositionError> {
    let (source, input) = open_samples(path, opts)?;
    read_samples_from_reader(&source, input, opts)
}

/// The text of the sample file at `path` and the name messages give it: a spreadsheet's
/// sheet as CSV (`PATH[SHEET]`), or the file itself.
pub fn open_samples(
    path: &Path,
    opts: &ReadOptions,
) -> Result<(String, Box<dyn Read + Send>), CompositionError> {
    if is_workbook(path) {
        let (source, csv) = workbook_csv(path, opts)?;
        return Ok((source, Box::new(Cursor::new(csv))));
    }
    let source = path.display().to_string();
    if let Some(sheet) = &opts.sheet {
        return Err(CompositionError::SheetOfText {
            path: source,
            sheet: sheet.clone(),
        });
    }
    let file = File::open(path).map_err(|error| CompositionError::Io {
        path: source.clone(),
        error,
    })?;
    Ok((source, Box::new(file)))
}

/// Reads a spreadsheet's bytes (`name` for messages): its first sheet, or `opts.sheet`.
pub fn read_workbook(
    name: &str,
    data: &[u8],
    opts: &ReadOptions,
) -> Result<SampleTable, CompositionError> {
    let (source, csv) = workbook_bytes_csv(name, data, opts.sheet.as_deref())?;
    read_samples_from_reader(&source, &csv[..], opts)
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

/// Reads samples from any byte stream (UTF-8, UTF-16 with a mark, or bytes whose text cells
/// are decoded lossily); `name` is used in messages. No usable row is
/// [`CompositionError::NoUsableRows`].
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
    if table.rows.is_empty() {
        return Err(CompositionError::NoUsableRows {
            path: table.source,
            skipped: table.skipped.len() as u64,
            shown: table.skipped.into_iter().take(REASONS_SHOWN).collect(),
        });
    }
    Ok(table)
}
