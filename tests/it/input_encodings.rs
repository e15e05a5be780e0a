//! Sample files as spreadsheets save them: UTF-16 (Excel's "Unicode text", little- or
//! big-endian, with a byte-order mark) and UTF-8 with a mark read as the same text; a file
//! whose every row is skipped is a failure (exit 1) that says why, in every command that reads
//! samples.

use std::fs;

/// A pattern to classify against.
const DEMO_PATTERN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-pattern.toml");

use crate::common::cli::{listing, prismview};

const DEMO: &str = include_str!("../../data/demo-samples.csv");

fn utf16(text: &str, big_endian: bool) -> Vec<u8> {
    let mut bytes = if big_endian {
        vec![0xFE, 0xFF]
    } else {
        vec![0xFF, 0xFE]
    };
    for unit in text.encode_utf16() {
        let pair = if big_endian {
            unit.to_be_bytes()
        } else {
            unit.to_le_bytes()
        };
        bytes.extend_from_slice(&pair);
    }
    bytes
}

#[test]
fn utf16_and_utf8_with_a_mark_read_as_the_same_text() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Tabs, as Excel's "Unicode text" has them, CRLF line ends, and a name beyond ASCII (a
    // surrogate pair in UTF-16) in a text column.
    let text = DEMO
        .replace(',', "\t")
        .replace('\n', "\r\n")
        .replacen("DEMO-A01", "Norilsk-𝔸01", 1);
    fs::write(d.join("plain.csv"), &text).unwrap();
    fs::write(d.join("le.csv"), utf16(&text, false)).unwrap();
    fs::write(d.join("be.csv"), utf16(&text, true)).unwrap();
    fs::write(
        d.join("bom8.csv"),
        [&b"\xEF\xBB\xBF"[..], text.as_bytes()].concat(),
    )
    .unwrap();
    let plain = prismview(&["recalc", "plain.csv"], d);
    assert_eq!(plain.code, 0, "{}", plain.stderr);
    assert!(
        plain.stderr.contains("96 rows recalculated, 0 skipped"),
        "{}",
        plain.stderr
    );
    assert!(plain.stdout.contains("Norilsk-𝔸01"));
    for file in ["le.csv", "be.csv", "bom8.csv"] {
        let run = prismview(&["recalc", file], d);
        assert_eq!(run.code, 0, "{file}: {}", run.stderr);
        assert_eq!(run.stdout, plain.stdout, "{file}");
        assert_eq!(
            run.stderr,
            plain.stderr.replace("plain.csv", file),
            "{file}"
        );
    }
    // A scene command reads them too.
    let run = prismview(
        &[
            "classify",
            "--pattern",
            DEMO_PATTERN,
            "--samples",
            "le.csv",
            "--out",
            "rows.csv",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    let rows = fs::read_to_string(d.join("rows.csv")).unwrap();
    assert_eq!(rows.lines().count(), 97, "{rows}");
}

#[test]
fn a_file_whose_every_row_is_skipped_fails_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Decimal points where the reader expects numbers: every row is bad in the same way.
    let bad: String = DEMO
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                format!("{l}\n")
            } else {
                format!("{}\n", l.replace('.', "·"))
            }
        })
        .collect();
    fs::write(d.join("bad.csv"), &bad).unwrap();
    let commands: [&[&str]; 5] = [
        &["recalc", "bad.csv"],
        &["recalc", "bad.csv", "--out", "out.csv"],
        &["fit-pattern", "bad.csv", "--out", "out.toml"],
        &[
            "classify",
            "--pattern",
            DEMO_PATTERN,
            "--samples",
            "bad.csv",
            "--out",
            "out.csv",
        ],
        &["render", "--samples", "bad.csv", "--out", "out.png"],
    ];
    for args in commands {
        let run = prismview(args, d);
        assert_eq!(run.code, 1, "{args:?}: {}", run.stderr);
        assert!(
            run.stderr
                .contains("bad.csv: no usable sample rows, 96 skipped"),
            "{args:?}: {}",
            run.stderr
        );
        assert!(
            run.stderr
                .contains("bad.csv:2:3: TiO2: '0·733' is not a number"),
            "{args:?}: {}",
            run.stderr
        );
        assert_eq!(listing(d), ["bad.csv"], "{args:?} left a file");
    }
    // A header and no rows: nothing to recalculate is a failure too.
    fs::write(d.join("header.csv"), "Cr#,Fe3#,Mg#\n").unwrap();
    let run = prismview(&["recalc", "header.csv"], d);
    assert_eq!(run.code, 1, "{}", run.stderr);
    assert!(
        run.stderr
            .ends_with("header.csv: no usable sample rows (no data rows)\n"),
        "{}",
        run.stderr
    );
}
