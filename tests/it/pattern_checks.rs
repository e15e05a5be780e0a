//! Patterns checked on their surface, not on their control net: a surface that passes
//! through itself (as rings folding back along the axis can make it) is refused, naming the ring and point of the
//! control net nearest the fold; a warning about the prism comes only when the surface itself
//! leaves the prism (control points may lie outside by design), saying by how much.

use std::fmt::Write;
use std::fs;

use crate::common::cli::prismview;

const DEMO_PATTERN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-pattern.toml");

/// A pattern file in prism coordinates: circular rings of 8 points about (0.5, 0.29) at the
/// heights and radii given, between poles at the first and last height.
fn tube(z: &[f64], r: &[f64]) -> String {
    tube_at(0.29, z, r)
}

/// [`tube`] about (0.5, `cy`).
fn tube_at(cy: f64, z: &[f64], r: &[f64]) -> String {
    let mut text = String::from("name = \"tube\"\ncoordinates = \"prism\"\nrings = [\n");
    let cx = 0.5;
    let _ = writeln!(text, "  [[{cx}, {cy}, {}]],", z[0]);
    for (&zj, &rj) in z[1..z.len() - 1].iter().zip(&r[1..r.len() - 1]) {
        let points: Vec<String> = (0..8)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 8.0;
                format!("[{}, {}, {zj}]", cx + rj * a.cos(), cy + rj * a.sin())
            })
            .collect();
        let _ = writeln!(text, "  [{}],", points.join(", "));
    }
    let _ = writeln!(text, "  [[{cx}, {cy}, {}]],", z[z.len() - 1]);
    text + "]\n"
}

#[test]
fn a_surface_that_folds_back_along_its_axis_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Rings 4 and 5 go back down the axis, wider than the rings they pass, and ring 6 goes up
    // again inside them: the surface crosses itself.
    let z = [0.2, 0.2, 0.3, 0.6, 0.25, 0.25, 0.7, 0.75, 0.75];
    let r = [0.0, 0.08, 0.1, 0.1, 0.16, 0.16, 0.04, 0.04, 0.0];
    fs::write(d.join("folded.toml"), tube(&z, &r)).unwrap();
    // The same rings in order along the axis: a good pattern.
    let z_ok = [0.2, 0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.7, 0.7];
    fs::write(d.join("straight.toml"), tube(&z_ok, &r)).unwrap();
    // Folded back but over the top, outside what it passes: an overhang, not a crossing, so
    // a solid (its mesh volume and thickness integral agree), and accepted.
    let z_over = [0.2, 0.2, 0.3, 0.5, 0.32, 0.3, 0.6, 0.7, 0.7];
    let r_over = [0.0, 0.08, 0.1, 0.1, 0.16, 0.16, 0.1, 0.08, 0.0];
    fs::write(d.join("overhang.toml"), tube(&z_over, &r_over)).unwrap();
    fs::write(d.join("s.csv"), "Cr#,Fe3#,Mg#\n0.5,0.1,0.5\n").unwrap();
    let run = prismview(
        &[
            "classify",
            "--pattern",
            "overhang.toml",
            "--samples",
            "s.csv",
            "--out",
            "o.csv",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    let volumes = run.stderr.split("volume ").nth(1).unwrap();
    let mesh = volumes.split(' ').next().unwrap();
    let integral = volumes
        .split("), ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    assert_eq!(mesh, integral, "{}", run.stderr);
    for command in [
        &["export-mesh", "--out", "m.ply", "--pattern"][..],
        &[
            "classify",
            "--out",
            "c.csv",
            "--samples",
            "s.csv",
            "--pattern",
        ],
    ] {
        let mut args = command.to_vec();
        args.push("folded.toml");
        let run = prismview(&args, d);
        assert_eq!(run.code, 1, "{args:?}: {}", run.stderr);
        // Named at a control point of the rings that fold (lines 7–9 of the file).
        let at = run
            .stderr
            .split("folded.toml:")
            .nth(1)
            .and_then(|rest| rest.split(':').next())
            .and_then(|line| line.parse::<usize>().ok());
        assert!(
            matches!(at, Some(7..=9)),
            "{args:?}: the message names no fold ring: {}",
            run.stderr
        );
        assert!(
            run.stderr.contains("the surface passes through itself"),
            "{}",
            run.stderr
        );
        assert!(run.stderr.contains("near ring "), "{}", run.stderr);
        *args.last_mut().unwrap() = "straight.toml";
        let run = prismview(&args, d);
        assert_eq!(run.code, 0, "{args:?}: {}", run.stderr);
    }
}

#[test]
fn only_a_surface_outside_the_prism_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A net with points outside (the lowest of each ring at y = −0.005) whose surface stays
    // inside (at y ≥ 0.007): no warning.
    let z = [0.2, 0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.7, 0.7];
    let r = [0.0, 0.1, 0.125, 0.125, 0.125, 0.125, 0.125, 0.1, 0.0];
    fs::write(d.join("net.toml"), tube_at(0.12, &z, &r)).unwrap();
    let run = prismview(
        &["export-mesh", "--pattern", "net.toml", "--out", "m.ply"],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(!run.stderr.contains("warning"), "{}", run.stderr);
    // fit-pattern's own output (here the demo pattern), whose net lies outside in 21 points:
    // the warning is about its surface, which does reach above Fe2# = 1, by 0.043 (the
    // exported mesh's vertices say the same).
    let run = prismview(
        &["export-mesh", "--pattern", DEMO_PATTERN, "--out", "m.ply"],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(!run.stderr.contains("control point(s)"), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("the surface leaves the prism by up to 0.043 prism units"),
        "{}",
        run.stderr
    );
    // A tube whose lower end dips below the base (Fe2# < 0): named, with how far.
    let z = [-0.06, -0.05, 0.1, 0.3, 0.4, 0.5, 0.6, 0.7, 0.7];
    let r = [0.0, 0.08, 0.1, 0.1, 0.1, 0.1, 0.1, 0.08, 0.0];
    fs::write(d.join("low.toml"), tube(&z, &r)).unwrap();
    let run = prismview(
        &["export-mesh", "--pattern", "low.toml", "--out", "m.ply"],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stderr.contains("warning: low.toml:4:")
            && run
                .stderr
                .contains("the surface leaves the prism by up to 0.0"),
        "{}",
        run.stderr
    );
}
