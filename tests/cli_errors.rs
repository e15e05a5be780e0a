//! Every subcommand fed a missing file, an empty file, a directory and binary garbage: exit
//! code 1 (never a panic's 101), a message on stderr that names the file, and no output file.

use std::path::{Path, PathBuf};
use std::process::Command;

fn prismview(args: &[&str], dir: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .args(args)
        .current_dir(dir)
        .env("TERM", "dumb")
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The bad inputs, by name; each is a path inside `dir`.
fn bad_inputs(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let empty = dir.join("empty.dat");
    std::fs::write(&empty, b"").unwrap();
    let garbage = dir.join("garbage.dat");
    let bytes: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    std::fs::write(&garbage, bytes).unwrap();
    let folder = dir.join("folder.dat");
    std::fs::create_dir_all(&folder).unwrap();
    vec![
        ("missing", dir.join("missing.dat")),
        ("empty", empty),
        ("garbage", garbage),
        ("directory", folder),
    ]
}

/// Command lines with `{}` where the bad file goes.
const COMMANDS: &[&[&str]] = &[
    &["recalc", "{}"],
    &["recalc", "--strict", "{}"],
    &["fit-pattern", "{}", "--out", "out.toml"],
    &[
        "render",
        "--pattern",
        "{}",
        "--out",
        "out.png",
        "--size",
        "16x16",
    ],
    &[
        "render",
        "--samples",
        "{}",
        "--out",
        "out.png",
        "--size",
        "16x16",
    ],
    &[
        "render", "--mesh", "{}", "--out", "out.png", "--size", "16x16",
    ],
    &["render", "--camera", "{}", "--out", "out.png"],
    &["classify", "--pattern", "{}"],
    &["classify", "--samples", "{}"],
    &[
        "voxelize", "--mesh", "{}", "--res", "8", "--out", "out.nrrd",
    ],
    &["export-mesh", "--pattern", "{}", "--out", "out.ply"],
    &["export-mesh", "--samples", "{}", "--out", "out.obj"],
    &["view", "--pattern", "{}"],
    &["view", "--camera", "{}"],
    &["bench", "--mesh", "{}"],
];

#[test]
fn every_subcommand_names_the_bad_file_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (what, path) in bad_inputs(dir.path()) {
        let shown = path.to_str().unwrap().to_owned();
        for cmd in COMMANDS {
            let args: Vec<&str> = cmd
                .iter()
                .map(|a| if *a == "{}" { shown.as_str() } else { a })
                .collect();
            let (code, stderr) = prismview(&args, dir.path());
            let named = stderr.contains(path.file_name().unwrap().to_str().unwrap());
            if code != 1 || !named || stderr.contains("panicked") {
                failures.push(format!("{what}: {args:?} → exit {code}, stderr: {stderr}"));
            }
        }
    }
    for out in ["out.toml", "out.png", "out.nrrd", "out.ply", "out.obj"] {
        assert!(
            !dir.path().join(out).exists(),
            "{out} written despite the error"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn bad_usage_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["--bogus"][..],
        &["render"],
        &["render", "--out", "x.png", "--size", "0x10"],
        &["render", "--out", "x.png", "--mode", "sideways"],
        &["voxelize", "--out", "x.nrrd"],
        &["recalc"],
    ] {
        let (code, stderr) = prismview(args, dir.path());
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(!stderr.is_empty());
    }
}

#[test]
fn bench_names_a_missing_peers_folder_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr) = prismview(&["bench", "--peers", "no-such-peers"], dir.path());
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no-such-peers/setup.sh"), "{stderr}");
    assert!(!stderr.contains("panicked"));
}

#[test]
fn help_lists_every_subcommand() {
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for sub in [
        "view",
        "render",
        "recalc",
        "classify",
        "voxelize",
        "export-mesh",
        "fit-pattern",
        "bench",
    ] {
        assert!(text.contains(sub), "--help lacks {sub}");
    }
}

const DEMO_PATTERN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-pattern.toml");

#[test]
fn a_sample_file_without_a_usable_row_names_the_first_reasons() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("outr.csv"),
        "Cr#,Fe3#,Mg#\n1.5,0.1,0.5\n0.5,-0.1,0.5\n0.5,0.1,x\n,,\n0.5,0.1,inf\n",
    )
    .unwrap();
    let want = "outr.csv: no usable sample rows, 5 skipped:\n  \
                outr.csv:2:1: Cr#: 1.5 is outside [0, 1]\n  \
                outr.csv:3:2: Fe3#: -0.1 is outside [0, 1]\n  \
                outr.csv:4:3: Mg#: 'x' is not a number\n  \
                … and 2 more\n";
    for cmd in [
        &[
            "classify",
            "--pattern",
            DEMO_PATTERN,
            "--samples",
            "outr.csv",
        ][..],
        &["render", "--samples", "outr.csv", "--out", "o.png"],
    ] {
        let (code, stderr) = prismview(cmd, dir.path());
        assert_eq!(code, 1, "{cmd:?}: {stderr}");
        assert!(stderr.ends_with(want), "{cmd:?}: {stderr}");
    }
    std::fs::write(dir.path().join("header.csv"), "Cr#,Fe3#,Mg#\n").unwrap();
    let (code, stderr) = prismview(&["classify", "--samples", "header.csv"], dir.path());
    assert_eq!(code, 1);
    assert!(
        stderr.ends_with("header.csv: no usable sample rows (no data rows)\n"),
        "{stderr}"
    );
}

#[test]
fn pattern_file_errors_name_their_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("folder.toml")).unwrap();
    std::fs::write(
        dir.path().join("latin1.toml"),
        b"name = \"trend\"\nsource = \"K\xf6ln\"\n",
    )
    .unwrap();
    for (file, want) in [
        (
            "folder.toml",
            "prismview: folder.toml: cannot read the pattern file: Is a directory (os error 21)\n",
        ),
        (
            "missing.toml",
            "prismview: missing.toml: cannot read the pattern file: No such file or directory \
             (os error 2)\n",
        ),
        (
            "latin1.toml",
            "prismview: latin1.toml:2:12: not UTF-8 text: a pattern file is UTF-8 TOML\n",
        ),
    ] {
        let (code, stderr) = prismview(&["classify", "--pattern", file], dir.path());
        assert_eq!((code, stderr.as_str()), (1, want));
    }
}

#[test]
fn a_mesh_file_without_faces_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("novert.ply"),
        "ply\nformat ascii 1.0\nend_header\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("one.csv"), "Cr#,Fe3#,Mg#\n0.5,0.1,0.5\n").unwrap();
    let want = "prismview: novert.ply: the header declares no vertex element: a PLY scene needs \
                vertices and faces\n";
    for cmd in [
        &["classify", "--mesh", "novert.ply", "--samples", "one.csv"][..],
        &["export-mesh", "--mesh", "novert.ply", "--out", "out.ply"],
    ] {
        let (code, stderr) = prismview(cmd, dir.path());
        assert_eq!((code, stderr.as_str()), (1, want), "{cmd:?}");
    }
    assert!(!dir.path().join("out.ply").exists());
}
