//! The sample file: CSV (or a spreadsheet) in, as every command reads it, and `recalc`'s CSV out.
//!
//! [`records`] splits CSV into records with their physical lines, [`columns`] decides once per
//! file what each header means, [`rows`] turns a record into a composition (cells read by
//! [`cells`], the recalculation of [`crate::composition::formula`]),
//! [`encoding`] turns UTF-16 into UTF-8, [`workbook`] a spreadsheet's sheet into CSV,
//! [`reader::SampleReader`] streams a file, [`table`] collects a whole file
//! ([`crate::composition::read_samples`]), [`error`] names what went wrong and where,
//! [`output`] writes `recalc`'s columns, and [`writer`] is the CSV writer of every CSV output.

pub mod cells;
pub mod columns;
pub mod encoding;
pub mod error;
pub mod output;
pub mod reader;
pub mod records;
pub mod rows;
pub mod table;
pub mod workbook;
pub mod writer;
