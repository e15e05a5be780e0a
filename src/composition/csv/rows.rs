//! One CSV record to a composition or to the reason it has none. [`RowParser`] holds only
//! the per-file decisions, so threads can share it (`recalc` parses batches in parallel).

use super::cells::{parse_number, CellError, Number};
use super::columns::{Basis, ColumnPlan};
use super::error::RowIssue;
use super::records::Record;
use crate::composition::formula::{Analysis, Formula, Placement};

/// A ratio column whose largest value exceeds this is in percent.
pub const PERCENT_THRESHOLD: f64 = 1.5;

/// Why a record whose quoted field is still open at the end of the file is not read.
pub const UNCLOSED_QUOTE: &str =
    "a quoted field is not closed: the file ends inside it (a missing closing \")";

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

/// Parses the records of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct RowParser {
    plan: ColumnPlan,
    /// Per ratio column (Cr#, Fe3#, height): whether its values are percent.
    percent: [bool; 3],
}

/// One record being parsed: the parser's decisions and the record's cells.
struct Cells<'a> {
    plan: &'a ColumnPlan,
    percent: [bool; 3],
    record: &'a Record,
}

impl RowParser {
    /// A parser for a file planned as `plan`, with the percent decision of each ratio column.
    pub fn new(plan: ColumnPlan, percent: [bool; 3]) -> RowParser {
        RowParser { plan, percent }
    }

    /// Which columns give the composition and which are text.
    pub fn plan(&self) -> &ColumnPlan {
        &self.plan
    }

    /// The composition of `record`, or why it has none.
    pub fn parse(&self, record: &Record) -> Result<ParsedRow, RowIssue> {
        Cells {
            plan: &self.plan,
            percent: self.percent,
            record,
        }
        .parse()
    }

    /// The raw text cells of `record`, in the order of the plan's `text_headers` (unsanitized;
    /// see [`crate::text::sanitize_bytes`]).
    pub fn text_fields<'a>(&'a self, record: &'a Record) -> impl Iterator<Item = &'a [u8]> + 'a {
        self.plan
            .text
            .iter()
            .map(|&i| record.get(i).unwrap_or_default())
    }
}

impl Cells<'_> {
    fn issue(&self, field: Option<usize>, reason: String) -> RowIssue {
        RowIssue {
            line: self.record.line(),
            column: field.map(|i| i + 1),
            reason,
        }
    }

    fn parse(&self) -> Result<ParsedRow, RowIssue> {
        let (width, n) = (self.plan.width, self.record.len());
        if self.record.open_quote() {
            return Err(self.issue(Some(n - 1), UNCLOSED_QUOTE.to_string()));
        }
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
            line: self.record.line(),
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
