//! Errors of the sample reader: a whole file ([`CompositionError`]) or one row ([`RowIssue`]).
//! Every message names the file, and the line and field where there is one.

use std::fmt;

/// Why one data row was skipped.
///
/// `Display` gives `LINE:COL: reason` (or `LINE: reason` when no single field is to blame); put
/// the file name in front with [`RowIssue::in_file`] to get `FILE:LINE:COL: reason`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowIssue {
    /// Physical 1-based line where the row starts in the input (the header is line 1).
    pub line: u64,
    /// 1-based field number of the offending cell.
    pub column: Option<usize>,
    pub reason: String,
}

impl fmt::Display for RowIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.column {
            Some(col) => write!(f, "{}:{}: {}", self.line, col, self.reason),
            None => write!(f, "{}: {}", self.line, self.reason),
        }
    }
}

impl RowIssue {
    /// This issue as `FILE:LINE:COL: reason`.
    pub fn in_file<'a>(&'a self, source: &'a str) -> impl fmt::Display + 'a {
        InFile {
            source,
            issue: self,
        }
    }
}

struct InFile<'a> {
    source: &'a str,
    issue: &'a RowIssue,
}

impl fmt::Display for InFile<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.source, self.issue)
    }
}

/// Why a sample file could not be read as a whole.
#[derive(Debug, thiserror::Error)]
pub enum CompositionError {
    /// The file could not be opened or read.
    #[error("{path}: {error}")]
    Io { path: String, error: std::io::Error },
    /// No set of columns gives a composition.
    #[error(
        "{path}: no usable composition columns ({detail}); found: {}; accepted (case-insensitive, \
         suffixes such as _pct, _wt, wt%, (wt%), _Sp ignored): {}",
        list_or_none(found),
        accepted.join(", ")
    )]
    NoUsableColumns {
        path: String,
        found: Vec<String>,
        accepted: Vec<String>,
        /// What is missing.
        detail: String,
    },
    /// Two columns mean the same quantity, so the file is ambiguous.
    #[error("{path}:1: columns {first} ({first_name}) and {second} ({second_name}) both give {quantity}")]
    DuplicateColumn {
        path: String,
        quantity: String,
        /// 1-based field numbers and header names of the two columns.
        first: usize,
        first_name: String,
        second: usize,
        second_name: String,
    },
    /// The header's last field opens a quote that is never closed, so the header swallows
    /// the whole file.
    #[error("{path}:1:{column}: the header: {}", super::rows::UNCLOSED_QUOTE)]
    UnclosedHeaderQuote { path: String, column: usize },
    /// A spreadsheet that calamine cannot read (not a workbook, cut short, encrypted).
    #[error("{path}: cannot read the workbook: {detail}")]
    Workbook { path: String, detail: String },
    /// The sheet asked for is not in the workbook.
    #[error("{path}: no sheet \"{sheet}\"; its sheets: {}", quoted_list(sheets))]
    NoSheet {
        path: String,
        sheet: String,
        sheets: Vec<String>,
    },
    /// A sheet was asked for of a text file.
    #[error("{path}: --sheet {sheet}: a text file has no sheets")]
    SheetOfText { path: String, sheet: String },
    /// Not one row of the file gives a composition: nothing to show, classify or fit, which
    /// is a failure rather than an empty result. `shown` holds the first reasons (empty when
    /// every skipped row was already reported, as `recalc` does).
    #[error("{}", no_usable_rows(path, *skipped, shown))]
    NoUsableRows {
        path: String,
        skipped: u64,
        shown: Vec<RowIssue>,
    },
    /// `strict` was asked for and a row was bad.
    #[error("{}: (strict: the first bad row stops the read)", issue.in_file(path))]
    Strict { path: String, issue: RowIssue },
}

fn quoted_list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    quoted.join(", ")
}

fn no_usable_rows(path: &str, skipped: u64, shown: &[RowIssue]) -> String {
    if skipped == 0 {
        return format!("{path}: no usable sample rows (no data rows)");
    }
    let mut message = format!("{path}: no usable sample rows, {skipped} skipped");
    if !shown.is_empty() {
        message.push(':');
        for issue in shown {
            message += &format!("\n  {}", issue.in_file(path));
        }
        if skipped > shown.len() as u64 {
            message += &format!("\n  … and {} more", skipped - shown.len() as u64);
        }
    }
    message
}

fn list_or_none(found: &[String]) -> String {
    if found.is_empty() {
        "no columns".to_string()
    } else {
        found.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_file_line_and_column() {
        let issue = RowIssue {
            line: 12,
            column: Some(3),
            reason: "MgO: 'x' is not a number".into(),
        };
        assert_eq!(
            issue.in_file("a.csv").to_string(),
            "a.csv:12:3: MgO: 'x' is not a number"
        );
        let whole_row = RowIssue {
            column: None,
            ..issue.clone()
        };
        assert_eq!(
            whole_row.in_file("a.csv").to_string(),
            "a.csv:12: MgO: 'x' is not a number"
        );
        let strict = CompositionError::Strict {
            path: "a.csv".into(),
            issue,
        };
        assert!(strict.to_string().starts_with("a.csv:12:3: MgO"));
    }
}
