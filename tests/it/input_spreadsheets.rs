//! Spreadsheets read directly (.xlsx, .xls, .ods): the first sheet or `--sheet NAME`, with
//! everything the CSV reader does (column names, text columns, bad rows skipped and named,
//! as `FILE[SHEET]:ROW:COLUMN`, rows counted as the spreadsheet numbers them). The workbooks
//! are written by the test (.xlsx with rust_xlsxwriter, .ods zipped by hand); the .xls, which
//! nothing in Rust writes, is `tests/fixtures/analyses.xls`, made by
//! `scripts/make-xls-fixture.py` from the same table.

use std::fs;
use std::io::Write;
use std::path::Path;

/// A pattern to classify against.
const DEMO_PATTERN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/demo-pattern.toml");

use crate::common::cli::prismview;

/// The table of every workbook here: a header, five analyses, a blank row, a bad cell.
pub const TABLE: &[&[&str]] = &[
    &["Sample", "TiO2", "Al2O3", "Cr2O3", "FeO", "MnO", "MgO"],
    &[
        "SP-1", "0.733", "12.093", "40.875", "35.569", "0.321", "7.946",
    ],
    &[
        "SP-2", "0.817", "13.066", "43.394", "34.298", "0.228", "6.234",
    ],
    &[
        "SP-3", "0.623", "9.894", "42.651", "37.969", "0.298", "6.176",
    ],
    &["", "", "", "", "", "", ""],
    &[
        "SP-5", "0.878", "11.399", "37.298", "41.127", "0.175", "6.665",
    ],
    &["SP-6", "0.51", "n.a.x", "40.1", "36.2", "0.3", "7.1"],
    &["SP-7", "0.6", "14.2", "39.9", "33.1", "0.25", "8.3"],
];

/// The same table as CSV text (the empty row a blank line).
fn csv() -> String {
    let line = |row: &&[&str]| {
        if row.iter().all(|c| c.is_empty()) {
            "\n".to_string()
        } else {
            row.join(",") + "\n"
        }
    };
    TABLE.iter().map(line).collect()
}

/// A second sheet: ratios, so that a run on it is told apart.
const RATIOS: &[&[&str]] = &[&["Cr#", "Fe3#", "Mg#"], &["0.5", "0.1", "0.5"]];

fn write_xlsx(path: &Path) {
    let mut book = rust_xlsxwriter::Workbook::new();
    for (name, table) in [("Analyses", TABLE), ("Ratios", RATIOS)] {
        let sheet = book.add_worksheet().set_name(name).unwrap();
        for (r, row) in table.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let (r, c) = (r as u32, c as u16);
                match cell.parse::<f64>() {
                    Ok(v) => sheet.write_number(r, c, v).map(|_| ()),
                    Err(_) if cell.is_empty() => Ok(()),
                    Err(_) => sheet.write_string(r, c, *cell).map(|_| ()),
                }
                .unwrap();
            }
        }
    }
    book.save(path).unwrap();
}

/// An OpenDocument spreadsheet, zipped by hand: the mimetype first and stored, a manifest,
/// and the table in content.xml (numbers as `office:value-type="float"`).
fn write_ods(path: &Path) {
    let mut tables = String::new();
    for (name, table) in [("Analyses", TABLE), ("Ratios", RATIOS)] {
        tables += &format!("<table:table table:name=\"{name}\">");
        for row in table.iter() {
            tables += "<table:table-row>";
            for cell in row.iter() {
                tables += &match cell.parse::<f64>() {
                    Ok(v) => format!(
                        "<table:table-cell office:value-type=\"float\" office:value=\"{v}\">\
                         <text:p>{cell}</text:p></table:table-cell>"
                    ),
                    Err(_) if cell.is_empty() => "<table:table-cell/>".to_string(),
                    Err(_) => format!(
                        "<table:table-cell office:value-type=\"string\"><text:p>{cell}</text:p>\
                         </table:table-cell>"
                    ),
                };
            }
            tables += "</table:table-row>";
        }
        tables += "</table:table>";
    }
    let content = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
         <office:document-content \
         xmlns:office=\"urn:oasis:names:tc:opendocument:xmlns:office:1.0\" \
         xmlns:table=\"urn:oasis:names:tc:opendocument:xmlns:table:1.0\" \
         xmlns:text=\"urn:oasis:names:tc:opendocument:xmlns:text:1.0\" office:version=\"1.2\">\
         <office:body><office:spreadsheet>{tables}</office:spreadsheet></office:body>\
         </office:document-content>"
    );
    let manifest = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
        <manifest:manifest xmlns:manifest=\"urn:oasis:names:tc:opendocument:xmlns:manifest:1.0\" \
        manifest:version=\"1.2\">\
        <manifest:file-entry manifest:full-path=\"/\" \
        manifest:media-type=\"application/vnd.oasis.opendocument.spreadsheet\"/>\
        <manifest:file-entry manifest:full-path=\"content.xml\" manifest:media-type=\"text/xml\"/>\
        </manifest:manifest>";
    let mut zip = zip::ZipWriter::new(fs::File::create(path).unwrap());
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("mimetype", stored).unwrap();
    zip.write_all(b"application/vnd.oasis.opendocument.spreadsheet")
        .unwrap();
    let deflated = zip::write::SimpleFileOptions::default();
    zip.start_file("META-INF/manifest.xml", deflated).unwrap();
    zip.write_all(manifest.as_bytes()).unwrap();
    zip.start_file("content.xml", deflated).unwrap();
    zip.write_all(content.as_bytes()).unwrap();
    zip.finish().unwrap();
}

const XLS_FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/analyses.xls");

#[test]
fn spreadsheets_read_as_their_csv_does() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("a.csv"), csv()).unwrap();
    write_xlsx(&d.join("a.xlsx"));
    write_ods(&d.join("a.ods"));
    fs::copy(XLS_FIXTURE, d.join("a.xls")).unwrap();
    let plain = prismview(&["recalc", "a.csv"], d);
    assert_eq!(plain.code, 0, "{}", plain.stderr);
    assert!(
        plain
            .stderr
            .contains("a.csv:7:3: Al2O3: 'n.a.x' is not a number"),
        "{}",
        plain.stderr
    );
    for book in ["a.xlsx", "a.ods", "a.xls"] {
        let run = prismview(&["recalc", book], d);
        assert_eq!(run.code, 0, "{book}: {}", run.stderr);
        assert_eq!(run.stdout, plain.stdout, "{book}");
        let source = format!("{book}[Analyses]");
        assert_eq!(run.stderr, plain.stderr.replace("a.csv", &source), "{book}");
        // Another sheet by name.
        let run = prismview(&["recalc", book, "--sheet", "Ratios"], d);
        assert_eq!(run.code, 0, "{book}: {}", run.stderr);
        assert!(
            run.stderr
                .contains(&format!("{book}[Ratios]: 1 rows recalculated, 0 skipped")),
            "{book}: {}",
            run.stderr
        );
        // A sheet it does not have: the message lists those it has.
        let run = prismview(&["recalc", book, "--sheet", "Nope"], d);
        assert_eq!(run.code, 1, "{book}: {}", run.stderr);
        assert!(
            run.stderr.contains(&format!(
                "{book}: no sheet \"Nope\"; its sheets: \"Analyses\", \"Ratios\""
            )),
            "{book}: {}",
            run.stderr
        );
    }
    // Scene commands: every spreadsheet among --samples, its first sheet or --sheet.
    let run = prismview(
        &[
            "classify",
            "--pattern",
            DEMO_PATTERN,
            "--samples",
            "a.xlsx",
            "--samples",
            "a.ods",
            "--out",
            "rows.csv",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    for book in ["a.xlsx", "a.ods"] {
        assert!(
            run.stderr
                .contains(&format!("warning: {book}[Analyses]:7:3: Al2O3")),
            "{}",
            run.stderr
        );
    }
    let rows = fs::read_to_string(d.join("rows.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 2 * 5, "{rows}");
    assert!(rows.lines().nth(1).unwrap().contains("SP-1"), "{rows}");
    // Beside a text file, --sheet names the spreadsheets' sheet; the text file is read as it is.
    let run = prismview(
        &[
            "classify",
            "--pattern",
            DEMO_PATTERN,
            "--samples",
            "a.csv",
            "--samples",
            "a.xlsx",
            "--sheet",
            "Ratios",
            "--out",
            "mixed.csv",
        ],
        d,
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    let rows = fs::read_to_string(d.join("mixed.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 5 + 1, "{rows}");
    assert!(rows.contains("a.xlsx[Ratios]"), "{rows}");
    // --sheet where no sample file is a spreadsheet says so.
    let run = prismview(&["recalc", "a.csv", "--sheet", "Ratios"], d);
    assert_eq!(run.code, 1, "{}", run.stderr);
    assert!(
        run.stderr
            .contains("a.csv: --sheet Ratios: a text file has no sheets"),
        "{}",
        run.stderr
    );
}

#[test]
fn a_file_that_is_not_a_workbook_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A zip that is no workbook, and a workbook cut short.
    let mut zip = zip::ZipWriter::new(fs::File::create(d.join("other.xlsx")).unwrap());
    zip.start_file("hello.txt", zip::write::SimpleFileOptions::default())
        .unwrap();
    zip.write_all(b"hello").unwrap();
    zip.finish().unwrap();
    write_xlsx(&d.join("whole.xlsx"));
    let bytes = fs::read(d.join("whole.xlsx")).unwrap();
    fs::write(d.join("cut.xlsx"), &bytes[..bytes.len() / 2]).unwrap();
    for book in ["other.xlsx", "cut.xlsx"] {
        let run = prismview(&["recalc", book], d);
        assert_eq!(run.code, 1, "{book}: {}", run.stderr);
        assert!(
            run.stderr
                .starts_with(&format!("prismview: {book}: cannot read the workbook")),
            "{book}: {}",
            run.stderr
        );
        assert!(!run.stderr.contains("PK"), "{book}: {}", run.stderr);
    }
}
