//! Spreadsheets as sample files: .xlsx/.xlsm, .xlsb, .xls and .ods, read through calamine.
//!
//! One sheet is read (the first, or the one [`ReadOptions::sheet`] names) and written out as
//! CSV text that the CSV reader then reads like any file, so column names, text columns and
//! bad rows behave exactly as for CSV. The CSV keeps the sheet's numbering: line `n` is the
//! sheet's row `n` (rows above the table are blank lines, which the reader skips), and field
//! `k` is the `k`-th column of the table counted from its first used column (the sheet's
//! column number when the table starts in column A). Messages name a sheet's rows as
//! `FILE[SHEET]:ROW:COLUMN: reason`.
//!
//! Cells become text as calamine shows them: numbers in Rust's shortest round-trip form (the
//! same double as the CSV's number), text as it is, line breaks in a cell as spaces (so a row
//! stays one line), errors (`#DIV/0!`) as their text (not a number).

use std::io::{Cursor, Read, Seek};
use std::path::Path;

use calamine::{Data, Range, Reader, Sheets};

use super::error::CompositionError;
use super::reader::ReadOptions;

/// The extensions read as spreadsheets (compared case-insensitively); any other file is text.
pub const WORKBOOK_EXTENSIONS: [&str; 6] = ["xlsx", "xlsm", "xlsb", "xls", "xla", "ods"];

/// Whether `path` names a spreadsheet, by its extension.
pub fn is_workbook(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        WORKBOOK_EXTENSIONS
            .iter()
            .any(|w| w.eq_ignore_ascii_case(e))
    })
}

/// The sheet `opts.sheet` names (or the first) of the workbook at `path`, as CSV text, with
/// the name messages give it: `PATH[SHEET]`.
pub fn workbook_csv(
    path: &Path,
    opts: &ReadOptions,
) -> Result<(String, Vec<u8>), CompositionError> {
    let name = path.display().to_string();
    guarded(&name, || {
        let book = calamine::open_workbook_auto(path).map_err(|e| unreadable(&name, e))?;
        sheet_csv(&name, book, opts.sheet.as_deref())
    })
}

/// [`workbook_csv`] of a workbook's bytes (`name` for messages).
pub fn workbook_bytes_csv(
    name: &str,
    data: &[u8],
    sheet: Option<&str>,
) -> Result<(String, Vec<u8>), CompositionError> {
    guarded(name, || {
        let book = calamine::open_workbook_auto_from_rs(Cursor::new(data))
            .map_err(|e| unreadable(name, e))?;
        sheet_csv(name, book, sheet)
    })
}

fn unreadable(name: &str, e: impl std::fmt::Display) -> CompositionError {
    CompositionError::Workbook {
        path: name.to_string(),
        detail: e.to_string(),
    }
}

/// `read()`, with a panic inside calamine (found by fuzzing: an arithmetic overflow on a
/// cell reference of many letters, in builds with overflow checks) made an error naming the
/// file: a malformed workbook must not end the program.
fn guarded<T>(
    name: &str,
    read: impl FnOnce() -> Result<T, CompositionError>,
) -> Result<T, CompositionError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(read))
        .unwrap_or_else(|_| Err(unreadable(name, "the spreadsheet reader failed on it")))
}

fn sheet_csv<RS: Read + Seek>(
    name: &str,
    mut book: Sheets<RS>,
    sheet: Option<&str>,
) -> Result<(String, Vec<u8>), CompositionError> {
    let sheets = book.sheet_names();
    let chosen = match sheet {
        Some(want) => sheets.iter().find(|s| *s == want).cloned().ok_or_else(|| {
            CompositionError::NoSheet {
                path: name.to_string(),
                sheet: want.to_string(),
                sheets: sheets.clone(),
            }
        })?,
        None => sheets
            .first()
            .cloned()
            .ok_or_else(|| CompositionError::Workbook {
                path: name.to_string(),
                detail: "it has no sheets".into(),
            })?,
    };
    let range = book
        .worksheet_range(&chosen)
        .map_err(|e| CompositionError::Workbook {
            path: name.to_string(),
            detail: format!("sheet \"{chosen}\": {e}"),
        })?;
    Ok((format!("{name}[{chosen}]"), range_csv(&range)))
}

/// The cells of `range` as CSV: one line per sheet row from row 1 (blank above the table and
/// for empty rows), fields quoted when they hold a comma or a quote.
fn range_csv(range: &Range<Data>) -> Vec<u8> {
    let mut out = Vec::new();
    let top = range.start().map_or(0, |(row, _)| row);
    out.resize(top as usize, b'\n');
    let mut cell = String::new();
    for row in range.rows() {
        if row.iter().all(|c| matches!(c, Data::Empty)) {
            out.push(b'\n');
            continue;
        }
        for (k, data) in row.iter().enumerate() {
            if k > 0 {
                out.push(b',');
            }
            cell.clear();
            use std::fmt::Write;
            let _ = write!(cell, "{data}");
            let cell = cell.replace(['\r', '\n'], " ");
            if cell.contains([',', '"']) {
                out.push(b'"');
                out.extend_from_slice(cell.replace('"', "\"\"").as_bytes());
                out.push(b'"');
            } else {
                out.extend_from_slice(cell.as_bytes());
            }
        }
        out.push(b'\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_keep_their_rows_and_quote_what_needs_it() {
        let mut range = Range::new((1, 1), (3, 2));
        range.set_value((1, 1), Data::String("Cr#".into()));
        range.set_value((1, 2), Data::String("a, \"b\"\nc".into()));
        range.set_value((3, 1), Data::Float(0.733));
        range.set_value((3, 2), Data::Int(40));
        assert_eq!(
            String::from_utf8(range_csv(&range)).unwrap(),
            "\nCr#,\"a, \"\"b\"\" c\"\n\n0.733,40\n"
        );
    }

    #[test]
    fn workbooks_are_told_by_their_extension() {
        assert!(is_workbook(Path::new("a.XLSX")));
        assert!(is_workbook(Path::new("dir.csv/a.ods")));
        assert!(!is_workbook(Path::new("a.csv")));
        assert!(!is_workbook(Path::new("xlsx")));
    }
}
