//! Every subcommand fed a missing file, an empty file, a directory and binary garbage: exit
//! code 1 (never a panic's 101), a message on stderr that names the file, and no output file.
//! Outputs: checked before the work, never two onto one file, an old file kept when a run
//! fails; the camera file's size.

use std::path::{Path, PathBuf};
use std::process::Command;

fn prismview(args: &[&str], dir: &Path) -> (i32, String) {
    let (code, _, stderr) = prismview_out(args, dir);
    (code, stderr)
}

/// Exit code, standard output and standard error.
fn prismview_out(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .args(args)
        .current_dir(dir)
        .env("TERM", "dumb")
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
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
        assert!(stderr.contains("must lie in [0.001, 1000]"), "{stderr}");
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
    let size = |name: &str| image::image_dimensions(d.join(name)).unwrap();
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
