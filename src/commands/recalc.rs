//! `prismview recalc FILE.csv [--out FILE.csv] [--strict]`: oxide wt% (or ratios) to Droop
//! formulae, ratios and prism coordinates, one output row per good input row. The columns are
//! documented in [`crate::composition`] (module docs, "`prismview recalc`").
//!
//! Decisions: `--out` replaces an existing file, as CLI tools do, but atomically (a temporary
//! file beside it is renamed over it when everything is written, so a failed or `--strict`
//! run leaves the old file as it was); `--out` naming the input file is bad usage. Standard
//! output is streamed, so a `--strict` failure there leaves the rows before it. A closed pipe on
//! standard output (`| head`) ends the run quietly.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

use super::UsageError;
use crate::composition::cells::sanitize_text;
use crate::composition::{
    Cation, CompositionError, ParsedRow, ReadOptions, RowIssue, SampleReader,
};

/// Options of `prismview recalc`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecalcArgs {
    /// The sample CSV to read.
    pub input: PathBuf,
    /// Where to write the output CSV; `None`: standard output.
    pub out: Option<PathBuf>,
    /// Stop at the first bad row (exit 1) instead of skipping it.
    pub strict: bool,
}

/// The output columns after `line` and the text columns, in order.
pub fn computed_columns() -> Vec<&'static str> {
    let mut names: Vec<&str> = Cation::ALL.iter().map(|c| c.apfu_column()).collect();
    names.extend([
        "fe3_unclamped",
        "cr_num",
        "fe3_num",
        "fe2_num",
        "mg_num",
        "x",
        "y",
        "z",
    ]);
    names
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

fn write_error(e: csv::Error) -> RecalcError {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => RecalcError::Write(e),
        other => RecalcError::Write(io::Error::other(format!("{other:?}"))),
    }
}

/// Runs `prismview recalc`: writes the output CSV, lists skipped rows on standard error and
/// ends with a summary line there.
pub fn run(args: &RecalcArgs) -> anyhow::Result<()> {
    let source = args.input.display().to_string();
    if let Some(out) = &args.out {
        check_output(&args.input, out)?;
    }
    let file = File::open(&args.input).map_err(|error| CompositionError::Io {
        path: source.clone(),
        error,
    })?;
    let opts = ReadOptions {
        strict: args.strict,
        ..ReadOptions::default()
    };
    let mut reader = SampleReader::new(source.clone(), file, &opts)?;
    let mut stderr = io::BufWriter::new(io::stderr().lock());
    let mut report = |issue: &RowIssue| {
        // A failing stderr must not stop the output; there is nowhere left to say so.
        let _ = writeln!(stderr, "{}", issue.in_file(&source));
    };
    let summary = match &args.out {
        None => match recalculate(&mut reader, io::stdout().lock(), args.strict, &mut report) {
            Err(RecalcError::Write(e)) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(()),
            other => other.context("writing to standard output")?,
        },
        Some(out) => write_replacing(out, |file| {
            recalculate(&mut reader, file, args.strict, &mut report)
                .with_context(|| format!("writing {}", out.display()))
        })?,
    };
    let target = args
        .out
        .as_ref()
        .map(|o| format!(", written to {}", o.display()))
        .unwrap_or_default();
    writeln!(
        stderr,
        "{source}: {} rows recalculated, {} skipped{target}",
        summary.written, summary.skipped
    )?;
    stderr.flush()?;
    Ok(())
}

/// Recalculates every row of `reader` into `out` as CSV; each skipped row goes to `on_skip`,
/// or, with `strict`, ends the run as [`CompositionError::Strict`].
pub fn recalculate<R: Read, W: Write>(
    reader: &mut SampleReader<R>,
    out: W,
    strict: bool,
    mut on_skip: impl FnMut(&RowIssue),
) -> Result<Summary, RecalcError> {
    let mut writer = RowWriter::new(out);
    writer.header(&reader.plan().text_headers)?;
    let mut summary = Summary::default();
    while let Some(row) = reader.next_row()? {
        match row {
            Ok(parsed) => {
                writer.row(&parsed, reader.text_fields())?;
                summary.written += 1;
            }
            Err(issue) if strict => {
                return Err(CompositionError::Strict {
                    path: reader.source().to_string(),
                    issue,
                }
                .into())
            }
            Err(issue) => {
                on_skip(&issue);
                summary.skipped += 1;
            }
        }
    }
    writer.csv.flush().map_err(RecalcError::Write)?;
    Ok(summary)
}

/// CSV output with reused buffers: no allocation per row.
struct RowWriter<W: Write> {
    csv: csv::Writer<W>,
    number: ryu::Buffer,
    text: String,
}

impl<W: Write> RowWriter<W> {
    fn new(out: W) -> Self {
        RowWriter {
            csv: csv::WriterBuilder::new()
                .buffer_capacity(1 << 16)
                .from_writer(out),
            number: ryu::Buffer::new(),
            text: String::new(),
        }
    }

    fn header(&mut self, text_headers: &[String]) -> Result<(), RecalcError> {
        let computed = computed_columns();
        let clashes = |name: &str| {
            name.eq_ignore_ascii_case("line")
                || computed.iter().any(|c| c.eq_ignore_ascii_case(name))
        };
        let mut names = vec!["line".to_string()];
        names.extend(text_headers.iter().map(|h| {
            if clashes(h) {
                format!("input_{h}")
            } else {
                h.clone()
            }
        }));
        names.extend(computed.iter().map(|c| c.to_string()));
        self.csv.write_record(&names).map_err(write_error)
    }

    fn field(&mut self, value: Option<f64>) -> Result<(), RecalcError> {
        let text = match value {
            Some(v) => self.number.format(v),
            None => "",
        };
        self.csv.write_field(text).map_err(write_error)
    }

    fn row<'a>(
        &mut self,
        row: &ParsedRow,
        text: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), RecalcError> {
        self.text.clear();
        use std::fmt::Write as _;
        let _ = write!(self.text, "{}", row.line);
        self.csv.write_field(&self.text).map_err(write_error)?;
        for cell in text {
            self.text.clear();
            sanitize_text(cell, &mut self.text);
            self.csv.write_field(&self.text).map_err(write_error)?;
        }
        for c in Cation::ALL {
            self.field(row.formula.map(|f| f[c]))?;
        }
        self.field(row.formula.and_then(|f| f.fe3_unclamped))?;
        let p = &row.placement;
        self.field(p.cr_num_defined.then_some(p.ratios.cr_num))?;
        for v in [p.ratios.fe3_num, p.ratios.fe2_num, p.mg_num] {
            self.field(Some(v))?;
        }
        for v in p.prism.to_array() {
            self.field(Some(v))?;
        }
        self.csv.write_record(None::<&[u8]>).map_err(write_error)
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
    if let (Ok(a), Ok(b)) = (fs::canonicalize(input), fs::canonicalize(out)) {
        if a == b {
            return Err(UsageError(format!(
                "--out {} is the input file; write elsewhere",
                out.display()
            )));
        }
    }
    Ok(())
}

/// Runs `write` on a new temporary file beside `out` and renames it over `out` when it
/// succeeds; on failure the temporary file is removed and `out` is untouched.
fn write_replacing<T>(
    out: &Path,
    write: impl FnOnce(&mut File) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let name = out
        .file_name()
        .ok_or_else(|| UsageError(format!("--out {}: not a file name", out.display())))?;
    let tmp = out.with_file_name(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .with_context(|| format!("{}: cannot create the output", out.display()))?;
    let result = write(&mut file).and_then(|value| {
        drop(file);
        fs::rename(&tmp, out).with_context(|| format!("{}: cannot write", out.display()))?;
        Ok(value)
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
