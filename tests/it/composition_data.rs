//! The recalculation on published analyses (../shared/data; skipped with a message if absent,
//! failed in CI).

use crate::common::shared_data;
use prismview::composition::{read_samples, Cation, ReadOptions, SampleTable};

fn load(name: &str) -> Option<SampleTable> {
    let path = shared_data(name)?;
    Some(read_samples(&path, &ReadOptions::default()).unwrap())
}

fn column(t: &SampleTable, name: &str) -> usize {
    t.text_headers
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no text column {name}"))
}

#[test]
fn schoneveld_cr_number_matches_the_authors_apfu() {
    let Some(t) = load("Schoneveld2020.csv") else {
        return;
    };
    // Bad rows: three have a slightly negative minor oxide (a background-subtracted value
    // below detection), three are Ti-magnetites without Cr or Al whose charge balance leaves no
    // Fe3+, and 43 have text but no oxide at all.
    assert_eq!(t.rows.len() + t.skipped.len(), 550);
    let with_reason = |r: &str| -> Vec<u64> {
        t.skipped
            .iter()
            .filter(|s| s.reason.contains(r))
            .map(|s| s.line)
            .collect()
    };
    assert_eq!(with_reason("is negative"), [153, 184, 205]);
    assert_eq!(with_reason("Cr + Al + Fe3+ is 0"), [469, 471, 472]);
    assert_eq!(with_reason("no cations").len(), 43);
    assert_eq!(t.skipped.len(), 49);
    assert_eq!(
        t.skipped[0].in_file("S.csv").to_string(),
        "S.csv:153:16: V2O5_pct: -0.003730824 is negative"
    );
    let (cr_col, al_col) = (column(&t, "Cr_apfu"), column(&t, "Al_apfu"));
    let mut compared = 0;
    for row in &t.rows {
        let (Ok(cr), Ok(al)) = (
            row.text[cr_col].parse::<f64>(),
            row.text[al_col].parse::<f64>(),
        ) else {
            continue;
        };
        if cr + al <= 0.0 {
            continue;
        }
        let theirs = cr / (cr + al);
        assert!(row.cr_num_defined);
        assert!(
            (row.ratios.cr_num - theirs).abs() < 1e-5,
            "line {}: Cr# {} vs {theirs}",
            row.line,
            row.ratios.cr_num
        );
        let f = row.formula.unwrap();
        assert!((f.total() - 3.0).abs() < 1e-12);
        compared += 1;
    }
    // 470 rows have both apfu columns; two of them are skipped above for a negative oxide.
    assert_eq!(compared, 468);
    // Text columns keep the sample's description.
    assert_eq!(t.rows[0].text[column(&t, "Mineral")], "spinel");
    assert_eq!(
        t.rows[0].text[column(&t, "Reference")],
        "Barnes and Kunilov, 2000"
    );
    assert_eq!(t.rows[0].line, 2);
}

#[test]
fn obeso_kelemen_magnetite_and_al_spinel_fall_where_they_belong() {
    let Some(t) = load("ObesoKelemen2019_spinel.csv") else {
        return;
    };
    assert_eq!(t.rows.len(), 9);
    let mineral = column(&t, "mineral");
    let mut magnetites = 0;
    for row in &t.rows {
        let r = row.ratios;
        let f = row.formula.unwrap();
        match row.text[mineral].as_str() {
            "magnetite" => {
                // Near the Fe3O4 corner: almost all trivalent iron, almost no Mg.
                assert!(r.fe3_num > 0.98, "line {}: {r:?}", row.line);
                assert!(r.fe2_num > 0.99, "line {}: {r:?}", row.line);
                assert!((f[Cation::Fe3] - 2.0).abs() < 0.1, "{f:?}");
                magnetites += 1;
            }
            "spinel" => {
                // Al-spinel (hercynite-rich): little Cr, little Fe3+, Fe2+ over Mg.
                assert!(r.cr_num < 0.01, "line {}: {r:?}", row.line);
                assert!(r.fe3_num < 0.1, "line {}: {r:?}", row.line);
                assert!(
                    r.fe2_num > 0.7 && r.fe2_num < 0.85,
                    "line {}: {r:?}",
                    row.line
                );
                assert!(f[Cation::Al] > 1.8, "{f:?}");
            }
            other => panic!("unexpected mineral {other}"),
        }
    }
    assert_eq!(magnetites, 3);
    // The first Al-spinel, recalculated independently (a short Python script with the same
    // molar masses): Cr# 0.0053, Fe3# 0.0632, Fe2# 0.7487, raw Fe3+ 0.1263 apfu.
    let first = &t.rows[3];
    assert_eq!(first.line, 5);
    let r = first.ratios;
    assert!((r.cr_num - 0.0053).abs() < 5e-5 && (r.fe3_num - 0.0632).abs() < 5e-5);
    assert!((r.fe2_num - 0.7487).abs() < 5e-5);
    assert!((first.formula.unwrap().fe3_unclamped.unwrap() - 0.1263).abs() < 5e-5);
}
