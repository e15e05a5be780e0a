//! Spinel compositions: from oxide weight percent (or ratios) to the three ratios and to prism
//! coordinates (DESIGN.md §2), and the sample CSV reader every command uses.
//!
//! The chemistry is here: [`oxides`] (the oxides of an analysis and the cations of the
//! formula), [`formula`] (the Droop (1987) Fe³⁺ recalculation) and [`prism`] (ratios to prism
//! xyz). The sample file, CSV in and `recalc`'s CSV out, is [`csv`].
//!
//! The sample-file format (the columns accepted, bad rows, `recalc`'s output) is documented
//! once, in docs/formats.md, which the crate's front page includes.

pub mod csv;
pub mod formula;
pub mod oxides;
pub mod prism;

pub use csv::error::{CompositionError, RowIssue};
pub use csv::reader::{ReadOptions, SampleReader};
pub use csv::records::Record;
pub use csv::rows::{ParsedRow, RowParser};
pub use csv::table::{
    open_samples, read_samples, read_samples_from_reader, read_samples_str, read_workbook,
    SampleRow, SampleTable,
};
pub use formula::{Analysis, Formula, FormulaError, Placement};
pub use oxides::{Cation, Oxide};
pub use prism::{Ratios, PRISM};
