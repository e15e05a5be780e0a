//! Every subcommand fed a missing file, an empty file, a directory and binary garbage: exit
//! code 1 (never a panic's 101), a message on stderr that names the file, and no output file.
//! Outputs: checked before the work, never two onto one file, an old file kept when a run
//! fails; the camera file's size.

use crate::common::cli::listing;
use crate::common::png_size;
use std::path::{Path, PathBuf};
use std::process::Command;

fn prismview(args: &[&str], dir: &Path) -> (i32, String) {
    let (code, _, stderr) = prismview_out(args, dir);
    (code, stderr)
}

/// Exit code, standard output and standard error.
fn prismview_out(args: &[&str], dir: &Path) -> (i32, String, String) {
    let run = crate::common::cli::prismview(args, dir);
    (run.code, run.stdout, run.stderr)
}

#[test]
fn outputs_are_checked_before_the_work_and_a_failed_run_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("v.png"), b"an earlier picture").unwrap();
    let kept = || std::fs::read(d.join("v.png")).unwrap() == b"an earlier picture";
    let render = ["render", "--size", "16x12", "--out", "v.png"];
    for (extra, code, says) in [
        (&["--thickness-out", "v.png"][..], 2, "same file"),
        (&["--stats", "./v.png"][..], 2, "same file"),
        (&["--thickness-out", "no/such/dir/t.npy"][..], 1, "t.npy"),
        (&["--stats", "no/such/dir/s.json"][..], 1, "s.json"),
    ] {
        let args: Vec<&str> = render.iter().chain(extra).copied().collect();
        let (got, stderr) = prismview(&args, d);
        assert_eq!(got, code, "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(kept(), "{args:?} touched v.png");
        assert_eq!(listing(d), ["v.png"], "{args:?} left files behind");
    }
    let (code, stderr) = prismview(&["classify", "--summary", "-"], d);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--summary - needs --out"), "{stderr}");
    for zoom in ["-1", "0", "1e-300", "1e300", "NaN"] {
        let (code, stderr) = prismview(&["render", "--out", "x.png", "--zoom", zoom], d);
        assert_eq!(code, 2, "{zoom}: {stderr}");
        assert!(stderr.contains("is outside 0.001 … 1000"), "{stderr}");
    }
    // A run that succeeds replaces the file, and leaves nothing else.
    let (code, stderr) = prismview(&render, d);
    assert_eq!(code, 0, "{stderr}");
    assert!(!kept());
    assert_eq!(listing(d), ["v.png"]);
}

#[test]
fn render_takes_its_size_from_the_camera_file_unless_told() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("wide.json"),
        r#"{"eye":[2,2,1.5],"target":[0.5,0.3,0.5],"up":[0,0,1],"fov_y_deg":35,
            "width":64,"height":16,"projection":"perspective"}"#,
    )
    .unwrap();
    let size = |name: &str| png_size(&d.join(name));
    let (code, stderr) = prismview(&["render", "--camera", "wide.json", "--out", "a.png"], d);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(size("a.png"), (64, 16));
    let args = [
        "render",
        "--camera",
        "wide.json",
        "--size",
        "20x10",
        "--out",
        "b.png",
    ];
    let (code, stderr) = prismview(&args, d);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(size("b.png"), (20, 10));
}

#[test]
fn the_voxel_engine_counts_its_voxelization_in_the_stats() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "render", "--engine", "voxels", "--size", "16x12", "--out", "v.png", "--stats", "-",
    ];
    let (code, stdout, stderr) = prismview_out(&args, dir.path());
    assert_eq!(code, 0, "{stderr}");
    let stats: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let seconds = |k: &str| stats[k].as_f64().unwrap();
    // Voxelizing the demo at 256 a side takes far longer than casting 192 rays.
    assert!(seconds("tessellate_s") > seconds("composite_s"), "{stats}");
    assert!(seconds("total_s") >= seconds("tessellate_s"), "{stats}");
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

/// Values the library refuses are bad usage too, each checked by one function: the sample
/// solid's margin and coverage by the builder's own checks (before any file is read),
/// `--max-error` by the commands.
#[test]
fn values_the_library_refuses_are_bad_usage() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (
            &["export-mesh", "--out", "x.ply", "--margin", "0"][..],
            "margin must be a positive",
        ),
        (
            &["export-mesh", "--out", "x.ply", "--coverage", "1.5"],
            "coverage must be in (0, 1]",
        ),
        (
            &["export-mesh", "--out", "x.ply", "--max-error", "0"],
            "--max-error 0 is outside 1e-6 … 1",
        ),
        (
            &["render", "--out", "x.png", "--max-error", "-1"],
            "--max-error -1 is outside 1e-6 … 1",
        ),
    ] {
        let (code, stderr) = prismview(args, dir.path());
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    assert!(listing(dir.path()).is_empty());
}

/// `--reach` is checked once for every scene command, before any file is read: positive,
/// finite, at most 0.2 prism units.
#[test]
fn a_bad_reach_is_bad_usage_in_every_scene_command() {
    let dir = tempfile::tempdir().unwrap();
    let commands: [&[&str]; 5] = [
        &["render", "--out", "x.png"],
        &["classify"],
        &["export-mesh", "--out", "x.ply"],
        &["voxelize", "--res", "8", "--out", "x.nrrd"],
        &["view"],
    ];
    for command in commands {
        for reach in ["0", "-0.01", "nan", "inf", "0.5"] {
            let mut args = command.to_vec();
            args.extend(["--samples", "absent.csv", "--reach", reach]);
            let (code, stderr) = prismview(&args, dir.path());
            assert_eq!(code, 2, "{args:?}: {stderr}");
            assert!(stderr.contains("--reach"), "{args:?}: {stderr}");
        }
    }
    assert!(listing(dir.path()).is_empty());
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
