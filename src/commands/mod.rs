//! The subcommands of DESIGN.md §10 as library functions: each takes a plain options struct,
//! does its work through the pipeline, and reports errors with `anyhow` context (file, line,
//! column). `main.rs` only parses the command line into these structs and maps errors to exit
//! codes.

pub mod bench;
pub mod classify;
pub mod render;
pub mod voxelize;

/// A mistake in how the command was called (exit code 2), as opposed to a failure while
/// doing the work (exit code 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Checks a `--max-error E` (a chordal error, prism units): positive and finite, else bad
/// usage. Every command that takes one checks it here, once.
pub fn check_max_error(e: f64) -> Result<f64, UsageError> {
    if e > 0.0 && e.is_finite() {
        Ok(e)
    } else {
        Err(UsageError(format!("--max-error {e} must be positive")))
    }
}

/// Where a report (`render --stats`, `classify --summary`) goes: a file, or standard output
/// (`-` on the command line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReportTarget {
    File(std::path::PathBuf),
    Stdout,
}

impl ReportTarget {
    /// The target a command-line path names: `-` is standard output.
    pub fn from_arg(path: std::path::PathBuf) -> ReportTarget {
        if path.as_os_str() == "-" {
            ReportTarget::Stdout
        } else {
            ReportTarget::File(path)
        }
    }
}

pub mod export_mesh;
pub mod fit_pattern;
pub mod recalc;
pub mod view;
