//! `prismview recalc FILE.csv [--out FILE.csv] [--strict]`: oxide wt% (or ratios) to Droop
//! formulae, ratios and prism coordinates, one output row per good input row. The columns are
//! documented in [`crate::composition`] (module docs, "`prismview recalc`").
//!
//! Decisions: `--out` replaces an existing file, as CLI tools do, but atomically (a temporary
//! file beside it is renamed over it when everything is written, so a failed or `--strict`
//! run leaves the old file as it was); `--out` naming the input file, or a directory, is bad
//! usage. Standard output is streamed, so a `--strict` failure there leaves the rows before it.
//! A closed pipe on standard output (`| head`) ends the run quietly.
//!
//! Speed: records are read in batches; each batch is parsed and formatted in parallel pieces
//! (rayon) while the previous batch is written and the next one read, and the pieces are written
//! in file order, so the output bytes do not depend on the thread count.

use std::io::{self, Read, Write};
use std::mem;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::UsageError;
use crate::composition::csv::output::{write_header, LineFormatter};
use crate::composition::{
    open_samples, CompositionError, ReadOptions, Record, RowIssue, RowParser, SampleReader,
};
use crate::io::output::{same_file, write_replacing};
use crate::text;

/// Options of `prismview recalc`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecalcArgs {
    /// The sample CSV to read.
    pub input: PathBuf,
    /// Where to write the output CSV; `None`: standard output.
    pub out: Option<PathBuf>,
    /// Stop at the first bad row (exit 1) instead of skipping it.
    pub strict: bool,
    /// The sheet of a spreadsheet input; `None`: its first.
    pub sheet: Option<String>,
}

/// Counts of one recalculation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Summary {
    pub written: u64,
    pub skipped: u64,
}

/// Why a recalculation stopped.
#[derive(Debug, thiserror::Error)]
pub enum RecalcError {
    #[error(transparent)]
    Read(#[from] CompositionError),
    #[error("{0}")]
    Write(io::Error),
}

impl RecalcError {
    /// As an error for the command line: read errors name the input already; write errors get
    /// the output's name.
    fn located(self, output: &str) -> anyhow::Error {
        match self {
            RecalcError::Read(e) => e.into(),
            RecalcError::Write(e) => {
                anyhow::Error::new(e).context(format!("{output}: cannot write"))
            }
        }
    }
}

/// Runs `prismview recalc`: writes the output CSV, lists skipped rows on standard error and
/// ends with a summary line there.
pub fn run(args: &RecalcArgs) -> anyhow::Result<()> {
    if let Some(out) = &args.out {
        check_output(&args.input, out)?;
    }
    let opts = ReadOptions {
        strict: args.strict,
        sheet: args.sheet.clone(),
        ..ReadOptions::default()
    };
    let (source, input) = open_samples(&args.input, &opts)?;
    let mut reader = SampleReader::new(source.clone(), input, &opts)?;
    let mut stderr = io::BufWriter::new(io::stderr().lock());
    let mut report = |issue: &RowIssue| {
        // A failing stderr must not stop the output; there is nowhere left to say so.
        let _ = writeln!(
            stderr,
            "{}",
            text::message(&issue.in_file(&source).to_string())
        );
    };
    let summary = match &args.out {
        None => match recalculate(&mut reader, io::stdout(), args.strict, &mut report) {
            Err(RecalcError::Write(e)) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(()),
            other => usable(other.map_err(|e| e.located("standard output"))?, &source)?,
        },
        Some(out) => write_replacing(out, |file| {
            let summary = recalculate(&mut reader, file, args.strict, &mut report)
                .map_err(|e| e.located(&out.display().to_string()))?;
            // Refused before the output is renamed into place: no empty table is left.
            usable(summary, &source)
        })?,
    };
    let target = args
        .out
        .as_ref()
        .map(|o| format!(", written to {}", o.display()))
        .unwrap_or_default();
    let line = format!(
        "{source}: {} rows recalculated, {} skipped{target}",
        summary.written, summary.skipped
    );
    writeln!(stderr, "{}", text::message(&line))?;
    stderr.flush()?;
    Ok(())
}

/// `summary`, or [`CompositionError::NoUsableRows`] when no row was recalculated (the skipped
/// rows are reported one by one already).
fn usable(summary: Summary, source: &str) -> anyhow::Result<Summary> {
    if summary.written == 0 {
        return Err(CompositionError::NoUsableRows {
            path: source.to_string(),
            skipped: summary.skipped,
            shown: Vec::new(),
        }
        .into());
    }
    Ok(summary)
}

/// Records per batch, and per piece formatted by one task.
const BATCH: usize = 16_384;
const PIECE: usize = 512;

/// Recalculates every row of `reader` into `out` as CSV; each skipped row goes to `on_skip`
/// in file order, or, with `strict`, ends the run as [`CompositionError::Strict`] after the
/// rows before it have been written.
pub fn recalculate<R: Read + Send, W: Write + Send>(
    reader: &mut SampleReader<R>,
    mut out: W,
    strict: bool,
    mut on_skip: impl FnMut(&RowIssue),
) -> Result<Summary, RecalcError> {
    let parser = reader.parser().clone();
    let mut header = Vec::new();
    write_header(&mut header, &parser.plan().text_headers);
    out.write_all(&header).map_err(RecalcError::Write)?;
    let new_records = || vec![Record::default(); BATCH];
    let new_pieces = || {
        (0..BATCH / PIECE)
            .map(|_| Piece::default())
            .collect::<Vec<_>>()
    };
    let (mut current, mut next) = (new_records(), new_records());
    let (mut formatted, mut writing) = (new_pieces(), new_pieces());
    let mut n = read_batch(reader, &mut current)?;
    let mut to_write = 0;
    let mut summary = Summary::default();
    while n > 0 {
        // Format this batch on the pool while this thread writes the last one and reads the next.
        let (io, ()) = rayon::join(
            || -> Result<usize, RecalcError> {
                write_pieces(&mut out, &writing[..to_write])?;
                read_batch(reader, &mut next)
            },
            || {
                current[..n]
                    .par_chunks(PIECE)
                    .zip(formatted.par_iter_mut())
                    .for_each(|(records, piece)| piece.format(&parser, records, strict));
            },
        );
        let n_next = io?;
        to_write = n.div_ceil(PIECE);
        for (k, piece) in formatted[..to_write].iter().enumerate() {
            summary.written += piece.written;
            for issue in &piece.issues {
                if strict {
                    write_pieces(&mut out, &formatted[..=k])?;
                    out.flush().map_err(RecalcError::Write)?;
                    return Err(CompositionError::Strict {
                        path: reader.source().to_string(),
                        issue: issue.clone(),
                    }
                    .into());
                }
                on_skip(issue);
                summary.skipped += 1;
            }
        }
        mem::swap(&mut current, &mut next);
        mem::swap(&mut formatted, &mut writing);
        n = n_next;
    }
    write_pieces(&mut out, &writing[..to_write])?;
    out.flush().map_err(RecalcError::Write)?;
    Ok(summary)
}

/// Reads up to `records.len()` records; returns how many.
fn read_batch<R: Read>(
    reader: &mut SampleReader<R>,
    records: &mut [Record],
) -> Result<usize, RecalcError> {
    for (n, record) in records.iter_mut().enumerate() {
        if !reader.read_record(record)? {
            return Ok(n);
        }
    }
    Ok(records.len())
}

fn write_pieces(out: &mut impl Write, pieces: &[Piece]) -> Result<(), RecalcError> {
    for piece in pieces {
        out.write_all(&piece.bytes).map_err(RecalcError::Write)?;
    }
    Ok(())
}

/// The output of consecutive records: CSV lines for the good rows, the issues of the others.
/// Reused from batch to batch, so its buffer is allocated once.
#[derive(Default)]
struct Piece {
    bytes: Vec<u8>,
    written: u64,
    issues: Vec<RowIssue>,
}

impl Piece {
    /// Formats `records`; with `strict`, stops at the first bad one.
    fn format(&mut self, parser: &RowParser, records: &[Record], strict: bool) {
        self.bytes.clear();
        self.written = 0;
        self.issues.clear();
        let mut line = LineFormatter::default();
        for record in records {
            match parser.parse(record) {
                Ok(row) => {
                    line.row(&mut self.bytes, &row, parser.text_fields(record));
                    self.written += 1;
                }
                Err(issue) => {
                    self.issues.push(issue);
                    if strict {
                        break;
                    }
                }
            }
        }
    }
}

/// Bad usage of `--out`: the input itself, or a directory.
fn check_output(input: &Path, out: &Path) -> Result<(), UsageError> {
    if out.is_dir() {
        return Err(UsageError(format!(
            "--out {}: is a directory",
            out.display()
        )));
    }
    if same_file(input, out) {
        return Err(UsageError(format!(
            "--out {} is the input file; write elsewhere",
            out.display()
        )));
    }
    Ok(())
}
