//! Running the `prismview` binary as a user would: arguments straight through (no shell, so
//! paths may hold escape sequences), in a folder of the test's own.

use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

/// What one run gave: its exit code (-1 when a signal ended it) and its two streams.
#[derive(Debug)]
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs prismview with `args` in `dir` (TERM=dumb, so nothing is coloured).
pub fn prismview<S: AsRef<OsStr>>(args: &[S], dir: &Path) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .args(args)
        .current_dir(dir)
        .env("TERM", "dumb")
        .output()
        .expect("the binary runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The names in `dir`, hidden ones included, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
