//! No stray files: an output's hidden temporary (`.NAME.PID.partial`, see `io::output`) is
//! removed when the run fails at the end (the path cannot be replaced), and when SIGINT,
//! SIGTERM or SIGHUP stop it midway; the run then ends by that signal, as it would have.

use std::fs;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::cli::listing;

fn spawn(args: &[&str], dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_prismview"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Waits until a `.partial` file is in `dir` (the command has started its work).
fn wait_for_partial(child: &mut Child, dir: &Path) {
    let start = Instant::now();
    while !listing(dir).iter().any(|n| n.ends_with(".partial")) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the command ended before its temporary file was seen"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// A render slow enough to be stopped midway: the exact reference engine, ray by ray.
const SLOW_RENDER: &[&str] = &[
    "render",
    "--engine",
    "reference",
    "--size",
    "1200x900",
    "--out",
    "big.png",
];

#[test]
fn a_signal_midway_leaves_no_temporary_file() {
    for (name, number) in [("INT", 2), ("TERM", 15), ("HUP", 1)] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = spawn(SLOW_RENDER, dir.path());
        wait_for_partial(&mut child, dir.path());
        std::thread::sleep(Duration::from_millis(200));
        assert!(
            child.try_wait().unwrap().is_none(),
            "{name}: finished too soon"
        );
        signal(&child, name);
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "SIG{name}: {status:?}");
        assert!(
            listing(dir.path()).is_empty(),
            "SIG{name}: {:?}",
            listing(dir.path())
        );
    }
}

#[test]
fn a_killed_fit_pattern_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Enough samples that the fit takes seconds.
    let mut rng = crate::common::Rng(7);
    let mut csv = String::from("Cr#,Fe3#,Mg#\n");
    for _ in 0..40_000 {
        let t = rng.next();
        csv += &format!(
            "{:.4},{:.4},{:.4}\n",
            0.3 + 0.4 * t + 0.05 * rng.next(),
            0.05 + 0.05 * rng.next(),
            0.3 + 0.3 * t + 0.05 * rng.next()
        );
    }
    fs::write(d.join("many.csv"), csv).unwrap();
    let mut child = spawn(&["fit-pattern", "many.csv", "--out", "trend.toml"], d);
    wait_for_partial(&mut child, d);
    signal(&child, "TERM");
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(15), "{status:?}");
    assert_eq!(listing(d), ["many.csv"]);
}

/// The render cannot put its PNG in place (an immutable file, when root can make one; a
/// folder that took the name during the render, always): exit 1, and only what was there.
#[test]
fn an_output_that_cannot_be_replaced_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut child = spawn(SLOW_RENDER, d);
    wait_for_partial(&mut child, d);
    fs::create_dir(d.join("big.png")).unwrap();
    fs::write(d.join("big.png/inside"), "x").unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("big.png: cannot write"), "{stderr}");
    assert_eq!(listing(d), ["big.png"]);

    let immutable = d.join("kept.png");
    fs::write(&immutable, "an earlier picture").unwrap();
    let made = Command::new("chattr").arg("+i").arg(&immutable).output();
    if !made.is_ok_and(|o| o.status.success()) {
        eprintln!("skipped the immutable file: chattr +i is not allowed here");
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_prismview"))
        .args(["render", "--size", "16x12", "--out", "kept.png"])
        .current_dir(d)
        .output()
        .unwrap();
    let _ = Command::new("chattr").arg("-i").arg(&immutable).status();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("kept.png: cannot write"), "{stderr}");
    assert_eq!(listing(d), ["big.png", "kept.png"]);
    assert_eq!(fs::read(&immutable).unwrap(), b"an earlier picture");
}
