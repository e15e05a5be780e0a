//! The subcommands of DESIGN.md §10 as library functions: each takes a plain options struct,
//! does its work through the pipeline, and reports errors with `anyhow` context (file, line,
//! column). `main.rs` only parses the command line into these structs and maps errors to exit
//! codes.

pub mod bench;
pub mod classify;
pub mod describe;
pub mod render;
pub mod voxelize;

/// A mistake in how the command was called (exit code 2), as opposed to a failure while
/// doing the work (exit code 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// The chordal errors a `--max-error` may ask for, prism units: finer than 1e-6 the
/// tessellation outgrows memory, coarser than 1 (the prism's size) it is no surface.
pub const MAX_ERROR_LIMITS: (f64, f64) = (1e-6, 1.0);

/// Checks a `--max-error E` (a chordal error, prism units): within [`MAX_ERROR_LIMITS`], else
/// bad usage. Every command that takes one checks it here, once (the command line as it
/// parses, the commands again where they use it).
pub fn check_max_error(e: f64) -> Result<f64, UsageError> {
    let (lo, hi) = MAX_ERROR_LIMITS;
    if (lo..=hi).contains(&e) {
        Ok(e)
    } else {
        Err(UsageError(format!(
            "--max-error {e} is outside {lo:e} … {hi}"
        )))
    }
}

/// The factor on every solid's automatic density (`--density`): a thousandth to a thousand
/// times it.
pub const DENSITY_LIMITS: (f64, f64) = (1e-3, 1e3);

/// A `--density` within [`DENSITY_LIMITS`], else bad usage.
pub fn check_density(f: f64) -> Result<f64, UsageError> {
    check_within("--density", f, DENSITY_LIMITS)
}

/// The turn about the prism's axis (`--yaw`), degrees: a turn either way is every view.
pub const YAW_LIMITS: (f64, f64) = (-360.0, 360.0);
/// The eye's height above the base (`--pitch`), degrees: short of straight up or down, where
/// the orbit's basis degenerates.
pub const PITCH_LIMITS: (f64, f64) = (-89.0, 89.0);

/// A number within `limits` (inclusive), else bad usage naming `flag`.
pub fn check_within(flag: &str, value: f64, (lo, hi): (f64, f64)) -> Result<f64, UsageError> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(UsageError(format!("{flag} {value} is outside {lo} … {hi}")))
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
