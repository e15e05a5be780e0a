//! What prismview says on stderr: every path and every piece of user text in a message reaches
//! the terminal without its escape sequences, control characters or bidi controls (a file
//! named `x\e]0;T\a.csv` must not retitle the window); every skipped row is named.

use std::fs;

use crate::common::cli::{prismview, Run};

/// Whether `c` must never reach the terminal raw: C0 controls but the line feed, DEL, C1
/// controls, and the bidirectional controls that reorder what follows.
fn unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n')
        || matches!(c, '\u{061C}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
}

#[track_caller]
fn assert_clean(what: &str, run: &Run) {
    let bad: Vec<char> = run.stderr.chars().filter(|&c| unsafe_char(c)).collect();
    assert!(
        bad.is_empty(),
        "{what}: {bad:?} reached stderr raw: {:?}",
        run.stderr
    );
}

#[test]
fn paths_and_user_text_in_messages_lose_their_escapes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let shown = d.display().to_string();
    // The two: a missing input and an output in a folder that does not exist.
    let run = prismview(&["recalc", "x\x1b]0;T\x07.csv"], d);
    assert_eq!(run.code, 1, "{}", run.stderr);
    assert_clean("recalc", &run);
    assert!(run.stderr.contains("x]0;T.csv"), "{}", run.stderr);
    let out = format!("{shown}/no\x1b[2J/x.png");
    let run = prismview(&["render", "--size", "8x8", "--out", &out], d);
    assert_eq!(run.code, 1, "{}", run.stderr);
    assert_clean("render --out", &run);
    assert!(run.stderr.contains("no[2J/x.png"), "{}", run.stderr);
    // Warnings: skipped rows of a file with an escape and a bidi override in its name.
    let samples = "s\x1b[31m\u{202E}.csv";
    fs::write(
        d.join(samples),
        "Cr#,Fe3#,Mg#\n0.5,0.1,0.5\n0.6,0.1,0.5\n0.5,0.2,0.6\n0.55,0.1,0.4\nx,0.1,0.5\n",
    )
    .unwrap();
    let run = prismview(
        &[
            "render",
            "--samples",
            samples,
            "--size",
            "8x8",
            "--out",
            "o.png",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_clean("warnings", &run);
    assert!(run.stderr.contains("s[31m.csv:6:1: Cr#"), "{}", run.stderr);
    // User text from a file: a pattern's name in classify's summary.
    let pattern = fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/demo-pattern.toml"
    ))
    .unwrap();
    let name_line = pattern.lines().find(|l| l.starts_with("name = ")).unwrap();
    let evil = pattern.replace(
        name_line,
        "name = \"trend\\u001b]0;owned\\u0007 \\u009b2J\"",
    );
    fs::write(d.join("evil.toml"), evil).unwrap();
    let run = prismview(
        &[
            "classify",
            "--pattern",
            "evil.toml",
            "--samples",
            samples,
            "--out",
            "c.csv",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_clean("classify", &run);
    assert!(run.stderr.contains("trend]0;owned 2J"), "{}", run.stderr);
    // The command line's own errors (clap's) quote the value given.
    let run = prismview(&["render", "--out", "o.png", "--zoom", "\x1b[2J"], d);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert_clean("a bad --zoom", &run);
    assert!(run.stderr.contains("[2J"), "{}", run.stderr);
}

#[test]
fn every_skipped_row_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut text = String::from("Cr#,Fe3#,Mg#\n0.5,0.1,0.5\n0.6,0.1,0.5\n0.5,0.2,0.6\n");
    for i in 0..30 {
        text += &format!("0.5,bad{i},0.5\n");
    }
    fs::write(d.join("many.csv"), text).unwrap();
    let run = prismview(
        &[
            "render",
            "--samples",
            "many.csv",
            "--size",
            "8x8",
            "--out",
            "o.png",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    for i in 0..30 {
        let line = 5 + i;
        let want =
            format!("prismview: warning: many.csv:{line}:2: Fe3#: 'bad{i}' is not a number\n");
        assert!(
            run.stderr.contains(&want),
            "{want:?} missing: {}",
            run.stderr
        );
    }
    assert!(!run.stderr.contains("more warnings"), "{}", run.stderr);
}
