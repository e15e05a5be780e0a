//! Bad usage is found before any file is read (exit 2 at once, not after seconds of loading),
//! and every numeric option has documented limits beyond which it is bad usage.

use std::time::{Duration, Instant};

use crate::common::cli::{listing, prismview};

/// Command lines that are bad usage, with what the message says. Every file they name is
/// missing: a usage check made after reading would report the missing file instead (exit 1).
const BAD_USAGE: &[(&[&str], &str)] = &[
    (
        &["classify", "--pattern", "far.toml", "--summary", "-"],
        "--summary - needs --out",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "v.png",
            "--stats",
            "v.png",
        ],
        "same file",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--camera",
            "cam.json",
            "--out",
            "v.png",
            "--thickness-out",
            "./v.png",
        ],
        "same file",
    ),
    (
        &[
            "voxelize", "--mesh", "far.ply", "--res", "0", "--out", "x.nrrd",
        ],
        "--res 0",
    ),
    (
        &[
            "voxelize", "--mesh", "far.ply", "--res", "4096", "--out", "x.nrrd",
        ],
        "--res 4096",
    ),
    (
        &["export-mesh", "--pattern", "far.toml", "--out", "x.stl"],
        "x.stl",
    ),
    (
        &[
            "export-mesh",
            "--pattern",
            "far.toml",
            "--out",
            "x.ply",
            "--max-error",
            "1e-12",
        ],
        "--max-error",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "x.png",
            "--max-error",
            "1e-12",
        ],
        "--max-error",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "x.png",
            "--max-error",
            "5",
        ],
        "--max-error",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "x.png",
            "--pitch",
            "95",
        ],
        "--pitch",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "x.png",
            "--yaw",
            "1e9",
        ],
        "--yaw",
    ),
    (
        &[
            "render",
            "--pattern",
            "far.toml",
            "--out",
            "x.png",
            "--margin",
            "1e300",
        ],
        "--margin",
    ),
    (&["view", "--pattern", "far.toml", "--fps", "0"], "--fps"),
    (
        &["view", "--pattern", "far.toml", "--fps", "100000"],
        "--fps",
    ),
    (
        &[
            "fit-pattern",
            "far.csv",
            "--out",
            "x.toml",
            "--coverage",
            "1.5",
        ],
        "--coverage",
    ),
    (
        &["fit-pattern", "far.csv", "--out", "x.toml", "--rings", "3"],
        "--rings",
    ),
    (
        &[
            "fit-pattern",
            "far.csv",
            "--out",
            "x.toml",
            "--rings",
            "100000",
        ],
        "--rings",
    ),
    (
        &["fit-pattern", "far.csv", "--out", "x.toml", "--around", "2"],
        "--around",
    ),
    (
        &[
            "fit-pattern",
            "far.csv",
            "--out",
            "x.toml",
            "--around",
            "100000",
        ],
        "--around",
    ),
];

#[test]
fn every_usage_check_comes_before_any_file_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut failures = Vec::new();
    for (args, says) in BAD_USAGE {
        let start = Instant::now();
        let run = prismview(args, d);
        let took = start.elapsed();
        if run.code != 2 || !run.stderr.contains(says) || run.stderr.contains("far.") {
            failures.push(format!("{args:?} → exit {}: {}", run.code, run.stderr));
        }
        // Generous for a loaded machine: the point is that nothing is loaded.
        if took > Duration::from_secs(3) {
            failures.push(format!("{args:?} took {took:?}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(listing(d).is_empty(), "{:?}", listing(d));
}

/// The limits are in each command's help, as those of `--res` and `--size` are.
#[test]
fn the_help_states_every_numeric_limit() {
    let dir = tempfile::tempdir().unwrap();
    for (command, says) in [
        (
            "render",
            &["-89 … 89", "-360 … 360", "0.001 … 1000", "1e-6 … 1"][..],
        ),
        ("view", &["1 … 240"]),
        ("voxelize", &["1 … 2048"]),
        ("export-mesh", &["1e-6 … 1"]),
        ("fit-pattern", &["5 … 64", "… 64", "(0, 1]"]),
        ("classify", &["at most 0.2", "(0, 1]"]),
    ] {
        let run = prismview(&[command, "--help"], dir.path());
        assert_eq!(run.code, 0);
        for s in says {
            assert!(
                run.stdout.contains(s),
                "{command} --help lacks {s:?}:\n{}",
                run.stdout
            );
        }
    }
}
