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
