//! `prismview fit-pattern` as a library call: the real Schoneveld et al. (2020) file through
//! the composition reader, coverage checked on the written TOML with the exact inside test;
//! usage mistakes and unusable files.

use std::path::{Path, PathBuf};

use crate::common::real::SCHONEVELD;
use crate::common::shared_data;
use prismview::commands::fit_pattern::{run, FitPatternArgs};
use prismview::commands::UsageError;
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::{PatternSolid, Surface};

fn args(input: &Path, out: &Path, coverage: f64) -> FitPatternArgs {
    FitPatternArgs {
        input: input.to_path_buf(),
        out: out.to_path_buf(),
        coverage,
        rings: 8,
        around: 8,
        sheet: None,
    }
}

#[test]
fn coverage_of_the_written_pattern_on_schoneveld_2020() {
    let Some(input) = shared_data(SCHONEVELD) else {
        return;
    };
    let input = input.as_path();
    let points: Vec<_> = read_samples(input, &ReadOptions::default())
        .unwrap()
        .rows
        .iter()
        .map(|r| r.prism)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    for coverage in [0.5, 0.9, 0.99] {
        let out = dir.path().join(format!("fit-{coverage}.toml"));
        run(&args(input, &out, coverage)).unwrap();
        let (solid, meta, _) = PatternSolid::from_toml_file(&out).unwrap();
        assert!(
            meta.source.contains("Schoneveld2020.csv"),
            "{}",
            meta.source
        );
        let inside = points.iter().filter(|&&p| solid.contains(p)).count();
        let got = inside as f64 / points.len() as f64;
        println!(
            "coverage {coverage}: {got:.4} ({inside} of {})",
            points.len()
        );
        assert!(
            (got - coverage).abs() <= 0.02 * coverage,
            "{got} for {coverage}"
        );
    }
}

#[test]
fn usage_mistakes_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    std::fs::write(&csv, "Cr#,Fe3#,Mg#\n0.5,0.1,0.6\n").unwrap();
    let out = dir.path().join("p.toml");
    for a in [
        args(&csv, &out, 1.5),
        args(&csv, &out, 0.0),
        args(&csv, &csv, 0.9),
        FitPatternArgs {
            rings: 3,
            ..args(&csv, &out, 0.9)
        },
        FitPatternArgs {
            around: 2,
            ..args(&csv, &out, 0.9)
        },
    ] {
        let e = run(&a).unwrap_err();
        assert!(e.downcast_ref::<UsageError>().is_some(), "{e:#}");
    }
    assert!(!out.exists());
}

#[test]
fn unusable_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.toml");
    let few = dir.path().join("few.csv");
    std::fs::write(
        &few,
        "Cr#,Fe3#,Mg#\n0.5,0.1,0.6\n0.6,0.1,0.5\n0.4,0.2,0.5\n",
    )
    .unwrap();
    let missing = PathBuf::from("/nonexistent/s.csv");
    for input in [few, missing] {
        let e = run(&args(&input, &out, 0.9)).unwrap_err();
        let msg = format!("{e:#}");
        assert!(msg.contains(&input.display().to_string()), "{msg}");
        assert!(e.downcast_ref::<UsageError>().is_none(), "{msg}");
    }
    assert!(!out.exists());
}
