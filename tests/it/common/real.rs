//! The Schoneveld2020 samples in prism coordinates from the authors' apfu columns.

use glam::DVec3;
use prismview::composition::Ratios;

/// The file's name in `../shared/data` ([`super::shared_data`]).
pub const SCHONEVELD: &str = "Schoneveld2020.csv";

/// Prism points from the authors' own apfu columns (an input independent of our
/// recalculation): Cr# = Cr/(Cr+Al), Fe3# = Fe3/(Fe3+Cr+Al), Fe2# = Fe2/(Fe2+Mg), or `None`
/// ([`super::skip_without`]) when the file is absent. Rows with a blank, non-numeric, NaN or
/// negative cation (15 have a negative published Fe³⁺) are left out.
pub fn schoneveld_points() -> Option<Vec<DVec3>> {
    let mut reader = csv::Reader::from_path(super::shared_data(SCHONEVELD)?).expect("readable");
    let headers = reader.headers().expect("header").clone();
    let col = |name: &str| headers.iter().position(|h| h == name).expect(name);
    let [cr, al, fe3, fe2, mg] = ["Cr_apfu", "Al_apfu", "Fe3_apfu", "Fe2_apfu", "Mg_apfu"].map(col);
    let mut points = Vec::new();
    for record in reader.records() {
        let r = record.expect("row");
        let v: Option<Vec<f64>> = [cr, al, fe3, fe2, mg]
            .iter()
            .map(|&k| r.get(k).and_then(|s| s.trim().parse::<f64>().ok()))
            .collect();
        let Some(v) = v else { continue };
        let [cr, al, fe3, fe2, mg] = [v[0], v[1], v[2], v[3], v[4]];
        if v.iter().any(|&x| x.is_nan() || x < 0.0) || cr + al == 0.0 || fe2 + mg == 0.0 {
            continue;
        }
        points.push(
            Ratios {
                cr_num: cr / (cr + al),
                fe3_num: fe3 / (fe3 + cr + al),
                fe2_num: fe2 / (fe2 + mg),
            }
            .to_prism(),
        );
    }
    Some(points)
}

/// The folder of the real data (`../shared/data` beside the crate), or `None` with a message
/// when it is absent; absent under CI (the `CI` variable set) is a failure.
pub fn real_data_dir() -> Option<std::path::PathBuf> {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    if dir.join("Schoneveld2020.csv").is_file() {
        return Some(dir.to_path_buf());
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{}: the real data must be there under CI",
        dir.display()
    );
    println!("skipped: {} is not there", dir.display());
    None
}

/// The real sample sets as README's example makes them, by name and CSV text: the whole
/// Schoneveld2020 file, its Barnes & Kunilov rows (`Reference` exactly "Barnes and Kunilov,
/// 2000") and the rest ("new"), and ObesoKelemen2019_spinel.
pub fn real_sample_sets(dir: &std::path::Path) -> Vec<(String, String)> {
    let whole = std::fs::read_to_string(dir.join(SCHONEVELD)).expect("readable");
    let old = |r: &str| r == "Barnes and Kunilov, 2000";
    let historical = rows_where(dir, "Reference", old);
    let new = rows_where(dir, "Reference", |r| !old(r));
    let obeso = std::fs::read_to_string(dir.join("ObesoKelemen2019_spinel.csv")).expect("readable");
    vec![
        ("Schoneveld2020".into(), whole),
        ("historical".into(), historical),
        ("new".into(), new),
        ("ObesoKelemen2019".into(), obeso),
    ]
}

/// The rows of `dir`'s Schoneveld2020.csv whose column `column` passes `keep`, as CSV text
/// with the header.
pub fn rows_where(dir: &std::path::Path, column: &str, keep: impl Fn(&str) -> bool) -> String {
    let mut reader = csv::Reader::from_path(dir.join(SCHONEVELD)).expect("readable");
    let headers = reader.headers().expect("header").clone();
    let k = headers.iter().position(|h| h == column).expect(column);
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&headers).expect("header");
    for record in reader.records() {
        let r = record.expect("row");
        if r.get(k).is_some_and(&keep) {
            out.write_record(&r).expect("row");
        }
    }
    String::from_utf8(out.into_inner().expect("flushed")).expect("utf-8")
}
