//! `prismview recalc` as a library call: the output columns, their values, and the file
//! handling of `--out`.

use std::fs;

use crate::common::real::SCHONEVELD;
use crate::common::shared_data;
use prismview::commands::recalc::{recalculate, run, RecalcArgs};
use prismview::commands::UsageError;
use prismview::composition::{read_samples, read_samples_str, ReadOptions, SampleReader, PRISM};

const APFU: &str = "si_apfu,ti_apfu,al_apfu,cr_apfu,v_apfu,fe3_apfu,fe2_apfu,mn_apfu,mg_apfu,\
                    ni_apfu,zn_apfu,co_apfu,ca_apfu";

fn recalc_str(text: &str) -> (String, Vec<String>) {
    let mut reader = SampleReader::new("in.csv", text.as_bytes(), &ReadOptions::default()).unwrap();
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    recalculate(&mut reader, &mut out, false, |i| {
        skipped.push(i.in_file("in.csv").to_string())
    })
    .unwrap();
    (String::from_utf8(out).unwrap(), skipped)
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn output_has_exactly_the_documented_columns() {
    let (out, skipped) = recalc_str(
        "Sample,Location,MgO,Al2O3,Cr2O3,FeO,x\n\
         sp,\"Norilsk, I\",40.304,101.961,,,a\n\
         bad,here,oops,1,1,1,b\n\
         mt,Talnakh,,,,215.532,c\n",
    );
    let (header, rows) = parse_csv(&out);
    let want = format!(
        "line,Sample,Location,input_x,{APFU},fe3_unclamped,cr_num,fe3_num,fe2_num,mg_num,x,y,z"
    );
    assert_eq!(header.join(","), want);
    assert_eq!(rows.len(), 2);
    assert_eq!(skipped, ["in.csv:3:3: MgO: 'oops' is not a number"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let spinel = &rows[0];
    assert_eq!(spinel[col("line")], "2");
    assert_eq!(spinel[col("Location")], "Norilsk, I");
    assert_eq!(spinel[col("input_x")], "a");
    assert_eq!(spinel[col("mg_apfu")].parse::<f64>().unwrap(), 1.0);
    assert_eq!(spinel[col("al_apfu")].parse::<f64>().unwrap(), 2.0);
    assert_eq!(spinel[col("cr_num")].parse::<f64>().unwrap(), 0.0);
    let magnetite = &rows[1];
    assert_eq!(magnetite[col("line")], "4");
    assert_eq!(magnetite[col("cr_num")], "", "Cr + Al = 0: Cr# is empty");
    let xyz: Vec<f64> = ["x", "y", "z"]
        .iter()
        .map(|c| magnetite[col(c)].parse().unwrap())
        .collect();
    let corner = PRISM.corners[5].position;
    assert!((xyz[0] - corner.x).abs() < 1e-9 && (xyz[1] - corner.y).abs() < 1e-9);
    assert!((xyz[2] - corner.z).abs() < 1e-9);
    let fe3: f64 = magnetite[col("fe3_unclamped")].parse().unwrap();
    assert!((fe3 - 2.0).abs() < 1e-9);
}

#[test]
fn numbers_round_trip_exactly() {
    let Some(path) = schoneveld() else { return };
    let table = read_samples(&path, &ReadOptions::default()).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    let (out, skipped) = recalc_str(&text);
    assert_eq!(skipped.len(), table.skipped.len());
    let (header, rows) = parse_csv(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let authors_cr = table
        .text_headers
        .iter()
        .position(|h| h == "Cr_apfu")
        .unwrap();
    assert_eq!(rows.len(), table.rows.len());
    for (out_row, row) in rows.iter().zip(&table.rows) {
        assert_eq!(out_row[col("line")], row.line.to_string());
        let f = row.formula.unwrap();
        assert_eq!(out_row[col("cr_apfu")].parse::<f64>().unwrap(), f.apfu[3]);
        assert_eq!(
            out_row[col("fe3_unclamped")].parse::<f64>().unwrap(),
            f.fe3_unclamped.unwrap()
        );
        assert_eq!(
            out_row[col("fe2_num")].parse::<f64>().unwrap(),
            row.ratios.fe2_num
        );
        assert_eq!(out_row[col("x")].parse::<f64>().unwrap(), row.prism.x);
        assert_eq!(out_row[col("z")].parse::<f64>().unwrap(), row.prism.z);
        // The input's text columns come back unchanged, the authors' apfu among them (renamed,
        // as Cr_apfu clashes with cr_apfu when case is ignored).
        assert_eq!(out_row[col("input_Cr_apfu")], row.text[authors_cr]);
    }
}

#[test]
fn the_output_reads_back_as_a_ratio_file_at_the_same_points() {
    let input = "Sample,MgO,Al2O3,Cr2O3,FeO,TiO2\n\
                 a,12,20,45,21,0.5\n\
                 b,,,,93,\n\
                 c,20,60,5,15,0.1\n";
    let (out, _) = recalc_str(input);
    assert_reads_back(input, &out);
}

/// Reads `out` back as a sample file and checks it gives the rows of `input` at the same
/// points, without skipping any.
fn assert_reads_back(input: &str, out: &str) {
    let first = read_samples_str("in.csv", input, &ReadOptions::default()).unwrap();
    let again = read_samples_str("out.csv", out, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("the output does not read back: {e}"));
    assert!(again.skipped.is_empty(), "{:?}", again.skipped);
    assert_eq!(again.rows.len(), first.rows.len());
    for (a, b) in first.rows.iter().zip(&again.rows) {
        assert!(b.formula.is_none(), "read back as ratios");
        assert_eq!(a.prism, b.prism);
        assert_eq!(a.cr_num_defined, b.cr_num_defined);
    }
}

#[test]
fn passed_through_ratio_and_oxide_columns_are_renamed_so_the_output_reads_back() {
    // The oxides are used, so the authors' Mgno and Fe3no are text, and so is FeO (Fe2O3T
    // is the iron source): written as they are, each would clash with (or, FeO, override)
    // the columns recalc writes when the output is read back.
    let input = "Sample,MgO,Al2O3,Cr2O3,FeO,Fe2O3T,Mgno,Fe3no\n\
                 a,12,20,45,19,23,0.52,0.1\n\
                 b,20,60,5,13,16,0.72,0.05\n";
    let (out, skipped) = recalc_str(input);
    assert!(skipped.is_empty(), "{skipped:?}");
    let (header, rows) = parse_csv(&out);
    assert_eq!(
        header[..5].join(","),
        "line,Sample,input_FeO,input_Mgno,input_Fe3no"
    );
    assert_eq!(rows[0][3], "0.52", "the text is passed through unchanged");
    assert_reads_back(input, &out);
}

#[test]
fn the_real_output_reads_back() {
    let Some(path) = schoneveld() else { return };
    let text = fs::read_to_string(&path).unwrap();
    let (out, _) = recalc_str(&text);
    assert_reads_back(&text, &out);
}

#[test]
fn ratio_files_leave_the_formula_columns_empty() {
    let (out, _) = recalc_str("Cr#,Fe3#,Mg#\n0.6,0.1,0.7\n");
    let (header, rows) = parse_csv(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for c in APFU.split(',').chain(["fe3_unclamped"]) {
        assert_eq!(rows[0][col(c)], "", "{c}");
    }
    assert_eq!(rows[0][col("cr_num")], "0.6");
    assert_eq!(rows[0][col("mg_num")], "0.7");
}

fn schoneveld() -> Option<std::path::PathBuf> {
    shared_data(SCHONEVELD)
}

#[test]
fn out_replaces_a_file_only_when_everything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    let out = dir.path().join("out.csv");
    fs::write(&input, "MgO,Al2O3\n28,72\n28,x\n").unwrap();
    fs::write(&out, "old").unwrap();
    let args = RecalcArgs {
        input: input.clone(),
        out: Some(out.clone()),
        strict: true,
        sheet: None,
    };
    let err = run(&args).unwrap_err();
    let message = format!("{err:#}");
    let expected = format!("{}:3:2: Al2O3: 'x' is not a number", input.display());
    assert!(message.starts_with(&expected), "{message}");
    assert_eq!(fs::read_to_string(&out).unwrap(), "old");
    let listing = || -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        listing(),
        ["in.csv", "out.csv"],
        "no temporary file is left"
    );
    run(&RecalcArgs {
        strict: false,
        ..args
    })
    .unwrap();
    let written = fs::read_to_string(&out).unwrap();
    assert!(written.starts_with("line,si_apfu,"), "{written}");
    assert_eq!(written.lines().count(), 2);
    assert_eq!(listing(), ["in.csv", "out.csv"]);
}

#[test]
fn bad_usage_and_unreadable_inputs_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    fs::write(&input, "MgO,Al2O3\n28,72\n").unwrap();
    let same = run(&RecalcArgs {
        input: input.clone(),
        out: Some(input.clone()),
        strict: false,
        sheet: None,
    })
    .unwrap_err();
    assert!(same.downcast_ref::<UsageError>().is_some(), "{same:#}");
    assert!(same.to_string().contains("is the input file"));
    let to_dir = run(&RecalcArgs {
        input: input.clone(),
        out: Some(dir.path().to_path_buf()),
        strict: false,
        sheet: None,
    })
    .unwrap_err();
    assert!(to_dir.downcast_ref::<UsageError>().is_some(), "{to_dir:#}");
    for bad in [dir.path().join("missing.csv"), dir.path().to_path_buf()] {
        let err = run(&RecalcArgs {
            input: bad.clone(),
            out: Some(dir.path().join("o.csv")),
            strict: false,
            sheet: None,
        })
        .unwrap_err();
        assert!(err.downcast_ref::<UsageError>().is_none());
        assert!(
            format!("{err:#}").starts_with(&bad.display().to_string()),
            "{err:#}"
        );
        assert!(!dir.path().join("o.csv").exists());
    }
    let unusable = dir.path().join("names.csv");
    fs::write(&unusable, "Sample,Total\nA,100\n").unwrap();
    let err = run(&RecalcArgs {
        input: unusable.clone(),
        out: None,
        strict: false,
        sheet: None,
    })
    .unwrap_err();
    assert!(
        format!("{err:#}").contains("no usable composition columns"),
        "{err:#}"
    );
}

/// A file of `rows` analyses with a bad row every `bad_every` rows (0: none).
fn many_rows(rows: usize, bad_every: usize) -> String {
    let mut text = String::from("Sample,MgO,Al2O3,Cr2O3,FeO,TiO2\n");
    for i in 0..rows {
        let f = (i % 97) as f64 / 97.0;
        if bad_every > 0 && i % bad_every == bad_every - 1 {
            text.push_str(&format!("s{i},{},x,1,1,1\n", 10.0 * f));
        } else {
            text.push_str(&format!(
                "\"s{i}, grain\",{},{},{},{},{}\n",
                5.0 + 10.0 * f,
                50.0 * (1.0 - f),
                50.0 * f,
                20.0 + 10.0 * f,
                0.01 * i as f64 % 1.0
            ));
        }
    }
    text
}

fn recalc_with_threads(text: &str, threads: usize, strict: bool) -> (Vec<u8>, Vec<String>, bool) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut reader =
            SampleReader::new("many.csv", text.as_bytes(), &ReadOptions::default()).unwrap();
        let mut out = Vec::new();
        let mut skipped = Vec::new();
        let ok = recalculate(&mut reader, &mut out, strict, |i| {
            skipped.push(i.to_string())
        })
        .is_ok();
        (out, skipped, ok)
    })
}

#[test]
fn output_does_not_depend_on_the_thread_count_and_keeps_file_order() {
    // More rows than one batch, so batches and pieces are stitched together.
    let text = many_rows(20_000, 3_001);
    let (one, skipped_one, _) = recalc_with_threads(&text, 1, false);
    let (four, skipped_four, _) = recalc_with_threads(&text, 4, false);
    assert_eq!(one, four);
    assert_eq!(skipped_one, skipped_four);
    let table = read_samples_str("many.csv", &text, &ReadOptions::default()).unwrap();
    assert_eq!(skipped_one.len(), table.skipped.len());
    assert_eq!(skipped_one.len(), 6);
    let (_, rows) = parse_csv(std::str::from_utf8(&one).unwrap());
    assert_eq!(rows.len(), table.rows.len());
    for (out, row) in rows.iter().zip(&table.rows) {
        assert_eq!(out[0], row.line.to_string());
        assert_eq!(out[1], row.text[0]);
        assert_eq!(out[out.len() - 1].parse::<f64>().unwrap(), row.prism.z);
    }
}

#[test]
fn strict_output_stops_right_before_the_first_bad_row() {
    let text = many_rows(20_000, 18_000);
    for threads in [1, 3] {
        let (out, skipped, ok) = recalc_with_threads(&text, threads, true);
        assert!(!ok && skipped.is_empty());
        let (_, rows) = parse_csv(std::str::from_utf8(&out).unwrap());
        // Row 17 999 (0-based) is bad and sits on line 18 001, in the second batch.
        assert_eq!(rows.len(), 17_999);
        assert_eq!(rows.last().unwrap()[0], "18000");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

    #[test]
    fn recalc_of_any_bytes_never_panics_and_writes_rectangular_csv(
        bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300),
        prefix in proptest::sample::select(vec!["", "MgO,Al2O3,Name\n", "Cr#;Fe3#;Mg#\n"]),
    ) {
        let mut input = prefix.as_bytes().to_vec();
        input.extend_from_slice(&bytes);
        let Ok(mut reader) = SampleReader::new("p.csv", &input[..], &ReadOptions::default()) else {
            return Ok(());
        };
        let mut out = Vec::new();
        let summary = recalculate(&mut reader, &mut out, false, |_| {}).unwrap();
        let text = String::from_utf8(out).unwrap();
        let (header, rows) = parse_csv(&text);
        proptest::prop_assert_eq!(rows.len() as u64, summary.written);
        for row in &rows {
            proptest::prop_assert_eq!(row.len(), header.len());
        }
        proptest::prop_assert!(!text.chars().any(|c| c.is_control() && c != '\n'));
    }
}
