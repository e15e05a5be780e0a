//! `prismview fit-pattern FILE.csv --out FILE.toml [--coverage F] [--rings N] [--around M]`:
//! a pattern solid fitted to historical analyses (oxide wt% or ratios, read by the composition
//! reader), written as the pattern TOML of DESIGN.md §3. The method is in
//! [`crate::solid::pattern::fit`]; the surface written encloses the asked fraction of the samples,
//! counted with the exact inside test.
//!
//! Skipped rows are listed on standard error with their line, then one summary line.
//! `--out` replaces an existing file, whole or not at all ([`crate::io::output`]); naming the
//! input file is bad usage.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use super::UsageError;
use crate::composition::{read_samples, ReadOptions};
use crate::io::output::{same_file, StagedFile};
use crate::solid::pattern::fit::{fit_pattern_report, FitError, FitOptions};

/// Options of `prismview fit-pattern`.
#[derive(Debug, Clone, PartialEq)]
pub struct FitPatternArgs {
    /// The sample CSV to fit.
    pub input: PathBuf,
    /// The pattern TOML to write.
    pub out: PathBuf,
    /// Fraction of the samples the surface must enclose, in (0, 1].
    pub coverage: f64,
    /// Control rings along the principal axis, poles included (at least 5).
    pub rings: usize,
    /// Control points around each ring (at least 4 for the default cubic degree).
    pub around: usize,
    /// The sheet of a spreadsheet input; `None`: its first.
    pub sheet: Option<String>,
}

/// Runs `prismview fit-pattern`.
pub fn run(args: &FitPatternArgs) -> anyhow::Result<()> {
    if same_file(&args.out, &args.input) {
        return Err(UsageError(format!(
            "--out {} would overwrite the input file",
            args.out.display()
        ))
        .into());
    }
    let read = ReadOptions {
        sheet: args.sheet.clone(),
        ..ReadOptions::default()
    };
    let table = read_samples(&args.input, &read)?;
    // Created before the fit, so an unwritable path fails at once; renamed into place only
    // once written whole.
    let mut out = StagedFile::create(&args.out)?;
    for issue in &table.skipped {
        crate::text::eprintln(format_args!("{}", issue.in_file(&table.source)));
    }
    let points: Vec<_> = table.rows.iter().map(|r| r.prism).collect();
    let opts = FitOptions {
        coverage: args.coverage,
        rings: args.rings,
        around: args.around,
        ..FitOptions::default()
    };
    let (mut spec, report) = fit_pattern_report(&points, &opts).map_err(|e| match e {
        FitError::Coverage(_) | FitError::Rings { .. } | FitError::Around { .. } => {
            anyhow::Error::from(UsageError(e.to_string()))
        }
        e => anyhow::Error::from(e).context(format!(
            "{}: fitting a pattern to {} samples",
            table.source,
            points.len()
        )),
    })?;
    let stem = args
        .input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "samples".to_string());
    spec.name = format!("{stem} trend ({:.0} %)", args.coverage * 100.0);
    spec.source = format!(
        "fit-pattern of {}: {} of {} samples inside the surface (coverage {:.4}, asked {})",
        table.source,
        report.inside,
        report.total,
        report.coverage(),
        args.coverage
    );
    out.writer()
        .write_all(spec.to_toml().as_bytes())
        .with_context(|| format!("{}: cannot write", args.out.display()))?;
    out.commit()?;
    crate::text::eprintln(format_args!(
        "{}: {} samples ({} skipped); {} inside the fitted surface (coverage {:.4}), written to {}",
        table.source,
        report.total,
        table.skipped.len(),
        report.inside,
        report.coverage(),
        args.out.display()
    ));
    Ok(())
}
