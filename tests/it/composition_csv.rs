//! The sample CSV reader: dialects, line numbers, text columns, ratio files, bad rows, and
//! inputs that must never panic.

use prismview::composition::{
    read_samples, read_samples_from_reader, read_samples_str, Cation, CompositionError,
    ReadOptions, SampleTable, PRISM,
};
use proptest::prelude::*;

fn read(text: &str) -> SampleTable {
    read_samples_str("t.csv", text, &ReadOptions::default()).unwrap()
}

/// (line, field, reason) of every skipped row.
fn skipped(t: &SampleTable) -> Vec<(u64, Option<usize>, String)> {
    t.skipped
        .iter()
        .map(|s| (s.line, s.column, s.reason.clone()))
        .collect()
}

#[test]
fn bom_crlf_semicolons_and_decimal_commas() {
    let t = read("\u{FEFF}Sample;MgO;Al2O3\r\nA;40,304;101,961\r\nB;40.304;101.961\r\n");
    assert_eq!(t.text_headers, ["Sample"]);
    assert_eq!(t.rows.len(), 2, "{:?}", t.skipped);
    for (row, name, line) in [(&t.rows[0], "A", 2), (&t.rows[1], "B", 3)] {
        assert_eq!(row.text, [name]);
        assert_eq!(row.line, line);
        assert!((row.prism - PRISM.corners[0].position).length() < 1e-12);
    }
}

#[test]
fn tabs_and_quoted_fields_spanning_lines() {
    let t = read("Ref\tMgO\tCr2O3\tFeO\n\"Barnes and\nKunilov, \"\"2000\"\"\"\t10\t50\t30\nplain\t10\t50\tx\n");
    assert_eq!(t.rows.len(), 1);
    assert_eq!(t.rows[0].text, ["Barnes and Kunilov, \"2000\""]);
    assert_eq!(t.rows[0].line, 2);
    // The next row starts on physical line 4, after the field that spans lines 2 and 3.
    assert_eq!(
        skipped(&t),
        [(4, Some(4), "FeO: 'x' is not a number".to_string())]
    );
}

#[test]
fn blank_and_below_detection_cells_count_as_zero() {
    let t = read("MgO,Al2O3,Cr2O3,TiO2\n10,50,,\n10,50,0,0\n10,50,bdl,<0.01\n");
    assert_eq!(t.rows.len(), 3);
    assert_eq!(t.rows[0].prism, t.rows[1].prism);
    assert_eq!(t.rows[0].prism, t.rows[2].prism);
    assert_eq!(t.rows[0].formula, t.rows[1].formula);
}

#[test]
fn text_columns_are_everything_else_and_are_sanitized() {
    let t = read(
        "Sample,Total_pct,Mg_apfu,MgO,Al2O3,Note\n\
         \"\x1b[2J\x1b]0;pwned\x07S1\u{202E}\",100.1,0.99,28,72,ok\u{85}\n",
    );
    assert_eq!(t.text_headers, ["Sample", "Total_pct", "Mg_apfu", "Note"]);
    let text = &t.rows[0].text;
    assert_eq!(text, &["[2J]0;pwnedS1", "100.1", "0.99", "ok"]);
    assert!(text.iter().flat_map(|s| s.chars()).all(|c| !c.is_control()));
}

#[test]
fn invalid_utf8_in_text_is_replaced_not_fatal() {
    let bytes = b"Name,MgO,Al2O3\nMin\xe9ral,28,72\n".to_vec();
    let t = read_samples_from_reader("t.csv", &bytes[..], &ReadOptions::default()).unwrap();
    assert_eq!(t.rows[0].text, ["Min\u{FFFD}ral"]);
}

#[test]
fn measured_iron_unless_recalculation_is_asked() {
    // An iron oxide more oxidised than magnetite: Fe3+/Fe = 0.783, not 2/3.
    let csv = "FeO,Fe2O3\n20,80\n";
    let measured = read(csv);
    let f = measured.rows[0].formula.unwrap();
    assert_eq!(f.fe3_unclamped, None);
    let (fe2, fe3) = (20.0 / 71.844, 2.0 * 80.0 / 159.687);
    assert!((f[Cation::Fe3] / (f[Cation::Fe2] + f[Cation::Fe3]) - fe3 / (fe2 + fe3)).abs() < 1e-12);
    let opts = ReadOptions {
        recalculate_fe3: true,
        ..ReadOptions::default()
    };
    let recalculated = read_samples_str("t.csv", csv, &opts).unwrap();
    let g = recalculated.rows[0].formula.unwrap();
    assert!(g.fe3_unclamped.is_some());
    // Recalculated from total iron alone, any iron-only spinel is magnetite.
    assert!((g[Cation::Fe3] - 2.0).abs() < 1e-9 && (g[Cation::Fe2] - 1.0).abs() < 1e-9);
}

#[test]
fn ratio_files_as_fractions_and_percent() {
    let t = read("name,Cr#,Fe3#,Mg#\na,0.6,0.1,0.7\nb,0.2,0,1\n");
    let r = t.rows[0].ratios;
    assert_eq!((r.cr_num, r.fe3_num), (0.6, 0.1));
    assert!((r.fe2_num - 0.3).abs() < 1e-15 && t.rows[0].mg_num == 0.7);
    assert!(t.rows[0].formula.is_none());
    // Percent per column: the largest Cr# is 60 > 1.5, so the 1 below is 1 %, not 100 %; the
    // Fe2# column stays in fractions (largest 0.3).
    let t = read("Cr#,Fe3#,Fe2#\n60,10,0.3\n1,0.5,0.2\n");
    assert_eq!(t.rows[1].ratios.cr_num, 0.01);
    assert_eq!(t.rows[1].ratios.fe3_num, 0.005);
    assert_eq!(t.rows[0].ratios.fe3_num, 0.1);
    assert_eq!(t.rows[0].prism.z, 0.3);
}

#[test]
fn ratio_file_bad_rows() {
    let t = read("Cr#,Fe3#,Mg#\n120,10,30\n50,,30\n,100,40\n,0.5,40\n50,abc,40\n");
    assert_eq!(t.rows.len(), 1);
    assert_eq!(t.rows[0].line, 4);
    assert!(!t.rows[0].cr_num_defined);
    assert_eq!(
        skipped(&t),
        [
            (
                2,
                Some(1),
                "Cr#: 120 is outside [0, 100] (the column is in percent)".to_string()
            ),
            (3, Some(2), "Fe3#: blank".to_string()),
            (
                5,
                Some(1),
                "Cr#: blank, but Fe3# is 0.005 (Cr# is undefined only where Cr + Al = 0, at Fe3# = 1)"
                    .to_string()
            ),
            (6, Some(2), "Fe3#: 'abc' is not a number".to_string()),
        ]
    );
}

#[test]
fn oxide_file_bad_rows_name_line_field_and_reason() {
    let csv = "Sample,MgO,Al2O3,FeO\n\
               neg,-1,50,20\n\
               nan,NaN,50,20\n\
               inf,1,inf,20\n\
               short,1,50\n\
               long,1,50,20,7\n\
               trailing,10,50,20,,\n\
               ,,,\n\
               no divalent,0,50,0\n\
               no trivalent,30,0,0\n";
    let t = read(csv);
    assert_eq!(t.rows.len(), 1);
    assert_eq!(t.rows[0].text, ["trailing"]);
    let s = |line, col: Option<usize>, r: &str| (line, col, r.to_string());
    assert_eq!(
        skipped(&t),
        [
            s(2, Some(2), "MgO: -1 is negative"),
            s(3, Some(2), "MgO: 'NaN' is not finite"),
            s(4, Some(3), "Al2O3: 'inf' is not finite"),
            s(5, None, "has 3 fields, the header has 4"),
            s(6, Some(5), "has 5 fields, the header has 4"),
            s(8, None, "the row is empty"),
            s(9, None, "Mg + Fe2+ is 0, so Fe2# is undefined"),
            s(
                10,
                None,
                "Cr + Al + Fe3+ is 0, so Cr# and Fe3# are undefined"
            ),
        ]
    );
}

#[test]
fn strict_makes_the_first_bad_row_fatal() {
    let opts = ReadOptions {
        strict: true,
        ..ReadOptions::default()
    };
    let csv = "MgO,Al2O3\n28,72\n28,x\n-1,72\n";
    match read_samples_str("s.csv", csv, &opts) {
        Err(e @ CompositionError::Strict { .. }) => {
            assert!(
                e.to_string()
                    .starts_with("s.csv:3:2: Al2O3: 'x' is not a number"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(read_samples_str("s.csv", "MgO,Al2O3\n28,72\n", &opts).is_ok());
}

#[test]
fn files_without_usable_columns() {
    for text in [
        "",
        "\u{FEFF}",
        "Sample,Total\nA,100\n",
        "SiO2,TiO2\n1,2\n",
        "Cr#,Mg#\n0.5,0.5\n",
    ] {
        match read_samples_str("u.csv", text, &ReadOptions::default()) {
            Err(e @ CompositionError::NoUsableColumns { .. }) => {
                let msg = e.to_string();
                assert!(
                    msg.starts_with("u.csv: no usable composition columns"),
                    "{msg}"
                );
                assert!(
                    msg.contains("MgO") && msg.contains("Fe3# / Fe3+# / Fe3no"),
                    "{msg}"
                );
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    // A header alone has no rows to use: an error that says so, not an empty table.
    let e = read_samples_str("h.csv", "MgO,Al2O3\n", &ReadOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "h.csv: no usable sample rows (no data rows)");
}

#[test]
fn io_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.csv");
    for path in [missing.as_path(), dir.path()] {
        match read_samples(path, &ReadOptions::default()) {
            Err(e @ CompositionError::Io { .. }) => {
                assert!(
                    e.to_string().starts_with(&path.display().to_string()),
                    "{e}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
}

/// Every good row's guarantees hold.
fn check_table(t: &SampleTable) -> Result<(), TestCaseError> {
    for row in &t.rows {
        prop_assert_eq!(row.text.len(), t.text_headers.len());
        let r = row.ratios;
        for v in [r.cr_num, r.fe3_num, r.fe2_num, row.mg_num] {
            prop_assert!((0.0..=1.0).contains(&v));
        }
        prop_assert!(PRISM.contains(row.prism, 1e-12));
        prop_assert!(row.line >= 2);
        prop_assert!(row
            .text
            .iter()
            .flat_map(|s| s.chars())
            .all(|c| !c.is_control()));
    }
    for s in &t.skipped {
        prop_assert!(s.line >= 2 && !s.reason.is_empty());
    }
    Ok(())
}

/// CSV-like text from the pieces that matter: oxide and ratio names, numbers, junk, quotes,
/// delimiters, line ends and control bytes.
fn csv_like() -> impl Strategy<Value = Vec<u8>> {
    let token = prop_oneof![
        Just(b"MgO".to_vec()),
        Just(b"Al2O3_pct".to_vec()),
        Just(b"FeO".to_vec()),
        Just(b"Fe2O3".to_vec()),
        Just(b"Cr#".to_vec()),
        Just(b"Fe3#".to_vec()),
        Just(b"Mg#".to_vec()),
        Just(b",".to_vec()),
        Just(b";".to_vec()),
        Just(b"\t".to_vec()),
        Just(b"\"".to_vec()),
        Just(b"\n".to_vec()),
        Just(b"\r\n".to_vec()),
        Just(b"\xEF\xBB\xBF".to_vec()),
        Just(b"\x1b[0m".to_vec()),
        Just(b"NaN".to_vec()),
        Just(b"-".to_vec()),
        (0.0..150.0f64).prop_map(|v| format!("{v}").into_bytes()),
        (-5.0..5.0f64).prop_map(|v| format!("{v:e}").into_bytes()),
        proptest::collection::vec(any::<u8>(), 0..4),
    ];
    proptest::collection::vec(token, 0..60).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        for strict in [false, true] {
            let opts = ReadOptions { strict, ..ReadOptions::default() };
            if let Ok(t) = read_samples_from_reader("r.csv", &bytes[..], &opts) {
                check_table(&t)?;
            }
        }
    }

    #[test]
    fn malformed_csv_never_panics(bytes in csv_like(), recalc in any::<bool>()) {
        let opts = ReadOptions { recalculate_fe3: recalc, ..ReadOptions::default() };
        match read_samples_from_reader("m.csv", &bytes[..], &opts) {
            Ok(t) => check_table(&t)?,
            Err(e) => prop_assert!(e.to_string().starts_with("m.csv")),
        }
    }
}

#[test]
fn lines_are_physical_after_blank_lines_and_crlf() {
    let t = read("MgO,Al2O3\r\n\r\n28,72\r\n\r\n\r\n28,x\r\n\n28,72");
    let lines: Vec<u64> = t.rows.iter().map(|r| r.line).collect();
    assert_eq!(lines, [3, 8]);
    assert_eq!(skipped(&t)[0].0, 6);
}

#[test]
fn blank_lines_are_not_rows_but_rows_of_empty_fields_are_named() {
    let t = read("MgO,Al2O3,Cr2O3\n10,50,30\n\n,,\n10,50,30\n");
    assert_eq!(t.rows.len(), 2);
    assert_eq!(skipped(&t), [(4, None, "the row is empty".to_string())]);
}

#[test]
fn a_quote_left_open_at_the_end_of_the_file_is_named() {
    let csv = "MgO,Al2O3,Cr2O3\n10,50,30\n10,50,\"30";
    let t = read(csv);
    assert_eq!(t.rows.len(), 1);
    let issues: Vec<String> = t
        .skipped
        .iter()
        .map(|i| i.in_file("t.csv").to_string())
        .collect();
    assert_eq!(
        issues,
        ["t.csv:3:3: a quoted field is not closed: the file ends inside it (a missing closing \")"]
    );
    // Opened earlier, the quote swallows the rows after it: still one row, named where it
    // starts.
    let t = read("MgO,Al2O3,Cr2O3\n10,50,30\n10,\"50,30\n10,50,30\n");
    assert_eq!(
        (t.rows.len(), skipped(&t)[0].0, skipped(&t)[0].1),
        (1, 3, Some(2))
    );
    let strict = ReadOptions {
        strict: true,
        ..ReadOptions::default()
    };
    assert!(matches!(
        read_samples_str("t.csv", csv, &strict),
        Err(CompositionError::Strict { .. })
    ));
    match read_samples_str("h.csv", "MgO,Al2O3,\"Cr2O3\n10,50,30\n", &strict) {
        Err(e @ CompositionError::UnclosedHeaderQuote { .. }) => assert!(
            e.to_string()
                .starts_with("h.csv:1:3: the header: a quoted field is not closed"),
            "{e}"
        ),
        other => panic!("{other:?}"),
    }
}
