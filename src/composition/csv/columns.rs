//! Matching a CSV header to composition columns (DESIGN.md §2) and deciding, once per file,
//! which columns give the composition and which are passed through as text.

use super::error::CompositionError;
use crate::composition::oxides::Oxide;
use crate::text::sanitized;

/// A ratio a file may give directly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RatioColumn {
    /// Cr/(Cr+Al).
    Cr,
    /// Fe³⁺/(Fe³⁺+Cr+Al).
    Fe3,
    /// Mg/(Mg+Fe²⁺); the prism height is 1 − Mg#.
    Mg,
    /// Fe²⁺/(Fe²⁺+Mg), the prism height.
    Fe2,
}

/// What a recognised header means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Quantity {
    Oxide(Oxide),
    /// Total iron as FeO, explicitly (`FeOT`).
    TotalFeO,
    /// Total iron as Fe₂O₃ (`Fe2O3T`).
    TotalFe2O3,
    Ratio(RatioColumn),
}

/// Accepted spellings of each quantity. A header matches a spelling when both are equal after
/// [`normalize`]; the first spelling names the quantity in messages.
const SPELLINGS: &[(Quantity, &[&str])] = &[
    (Quantity::Oxide(Oxide::SiO2), &["SiO2"]),
    (Quantity::Oxide(Oxide::TiO2), &["TiO2"]),
    (Quantity::Oxide(Oxide::Al2O3), &["Al2O3"]),
    (Quantity::Oxide(Oxide::Cr2O3), &["Cr2O3"]),
    (Quantity::Oxide(Oxide::V2O3), &["V2O3"]),
    (Quantity::Oxide(Oxide::V2O5), &["V2O5"]),
    (Quantity::Oxide(Oxide::FeO), &["FeO"]),
    (Quantity::Oxide(Oxide::Fe2O3), &["Fe2O3"]),
    (
        Quantity::TotalFeO,
        &["FeOT", "FeOt", "FeO*", "FeOtot", "FeOtotal", "TFeO", "ΣFeO"],
    ),
    (
        Quantity::TotalFe2O3,
        &[
            "Fe2O3T",
            "Fe2O3*",
            "Fe2O3tot",
            "Fe2O3total",
            "TFe2O3",
            "ΣFe2O3",
        ],
    ),
    (Quantity::Oxide(Oxide::MnO), &["MnO"]),
    (Quantity::Oxide(Oxide::MgO), &["MgO"]),
    (Quantity::Oxide(Oxide::NiO), &["NiO"]),
    (Quantity::Oxide(Oxide::ZnO), &["ZnO"]),
    (Quantity::Oxide(Oxide::CoO), &["CoO"]),
    (Quantity::Oxide(Oxide::CaO), &["CaO"]),
    (
        Quantity::Ratio(RatioColumn::Cr),
        &["Cr#", "Crno", "cr_num", "Cr_number"],
    ),
    (
        Quantity::Ratio(RatioColumn::Fe3),
        &["Fe3#", "Fe3+#", "Fe3no", "Fe3+no", "fe3_num", "Fe3_number"],
    ),
    (
        Quantity::Ratio(RatioColumn::Mg),
        &["Mg#", "Mgno", "mg_num", "Mg_number"],
    ),
    (
        Quantity::Ratio(RatioColumn::Fe2),
        &["Fe2#", "Fe2+#", "Fe2no", "Fe2+no", "fe2_num", "Fe2_number"],
    ),
];

/// Unit and phase suffixes ignored at the end of a header (after [`normalize`] has lower-cased
/// it and dropped separators, so `_pct`, `(wt%)`, ` wt.%` and `_Sp` all end up here).
const SUFFIXES: [&str; 8] = ["wt%", "wt", "pct", "percent", "mass%", "%", "spinel", "sp"];

/// A header reduced to what identifies it: lower case, sub- and superscript digits and ⁺ made
/// plain, whitespace and the separators `_ - . ( ) [ ] { }` removed, then the [`SUFFIXES`]
/// stripped (repeatedly, never down to nothing).
fn normalize(header: &str) -> String {
    let mut s = String::with_capacity(header.len());
    for c in header.chars() {
        let c = match c {
            '\u{2080}'..='\u{2089}' => char::from(b'0' + (c as u32 - 0x2080) as u8),
            '\u{2070}' => '0',
            '\u{00B9}' => '1',
            '\u{00B2}' => '2',
            '\u{00B3}' => '3',
            '\u{2074}'..='\u{2079}' => char::from(b'4' + (c as u32 - 0x2074) as u8),
            '\u{207A}' => '+',
            c => c,
        };
        if c.is_whitespace() || "_-.()[]{}".contains(c) {
            continue;
        }
        s.extend(c.to_lowercase());
    }
    while let Some(suffix) = SUFFIXES
        .iter()
        .find(|x| s.len() > x.len() && s.ends_with(*x))
    {
        s.truncate(s.len() - suffix.len());
    }
    s
}

fn recognise(header: &str) -> Option<Quantity> {
    let key = normalize(header);
    SPELLINGS
        .iter()
        .find(|(_, names)| names.iter().any(|n| normalize(n) == key))
        .map(|&(q, _)| q)
}

/// Whether the sample reader would read a column called `header` as part of a composition
/// (an oxide, a total-iron column or a ratio), whichever basis a file ends up using.
pub fn is_composition_column(header: &str) -> bool {
    recognise(header).is_some()
}

fn quantity_name(q: Quantity) -> &'static str {
    SPELLINGS
        .iter()
        .find(|(x, _)| *x == q)
        .map_or("?", |(_, names)| names[0])
}

/// Every accepted column name with its aliases, for messages and docs.
pub fn accepted_names() -> Vec<String> {
    SPELLINGS
        .iter()
        .map(|(_, names)| names.join(" / "))
        .collect()
}

/// How the rows of a file give their composition.
#[derive(Debug, Clone, PartialEq)]
pub enum Basis {
    /// Oxide weight percent, recalculated with Droop (1987).
    Oxides {
        /// 0-based field index and the oxide slot it fills. Total-iron columns fill the FeO or
        /// Fe₂O₃ slot with `fe3_measured` false.
        columns: Vec<(usize, Oxide)>,
        /// FeO and Fe₂O₃ are both given and used as measured.
        fe3_measured: bool,
    },
    /// Ratios given directly (fractions, or percent per column).
    Ratios {
        cr: usize,
        fe3: usize,
        /// The height column: Fe2# or, when `z_is_mg`, Mg#.
        z: usize,
        z_is_mg: bool,
    },
}

/// The decision for one file's header.
///
/// # Guarantees
/// Every field index below `width` is either in the basis or in `text`, never both; `text` is
/// in header order and `text_headers` has one sanitized name per entry of `text`.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnPlan {
    pub basis: Basis,
    /// 0-based field indices of the columns passed through as text.
    pub text: Vec<usize>,
    pub text_headers: Vec<String>,
    /// Number of header fields.
    pub width: usize,
    /// Sanitized names of all header fields, for messages.
    pub names: Vec<String>,
}

impl ColumnPlan {
    /// Plans the columns of a file whose header fields are `header`; `recalculate_fe3` makes a
    /// measured FeO + Fe₂O₃ pair count as total iron. `path` names the file in errors.
    pub fn new(
        path: &str,
        header: &[&[u8]],
        recalculate_fe3: bool,
    ) -> Result<ColumnPlan, CompositionError> {
        let names: Vec<String> = header.iter().map(|h| sanitized(h)).collect();
        let mut found: Vec<(Quantity, usize)> = Vec::new();
        for (i, name) in names.iter().enumerate() {
            let Some(q) = recognise(name) else { continue };
            if let Some(&(_, first)) = found.iter().find(|(x, _)| *x == q) {
                return Err(CompositionError::DuplicateColumn {
                    path: path.to_string(),
                    quantity: quantity_name(q).to_string(),
                    first: first + 1,
                    first_name: names[first].clone(),
                    second: i + 1,
                    second_name: name.clone(),
                });
            }
            found.push((q, i));
        }
        let col = |q: Quantity| found.iter().find(|(x, _)| *x == q).map(|&(_, i)| i);
        let basis = oxide_basis(&col, recalculate_fe3)
            .or_else(|| ratio_basis(&col))
            .ok_or_else(|| CompositionError::NoUsableColumns {
                path: path.to_string(),
                found: names.clone(),
                accepted: accepted_names(),
                detail: "oxides need MgO or an iron oxide and Al2O3, Cr2O3 or an iron oxide; \
                         ratios need Cr#, Fe3# and Mg# or Fe2#"
                    .to_string(),
            })?;
        let used: Vec<usize> = match &basis {
            Basis::Oxides { columns, .. } => columns.iter().map(|&(i, _)| i).collect(),
            Basis::Ratios { cr, fe3, z, .. } => vec![*cr, *fe3, *z],
        };
        let text: Vec<usize> = (0..names.len()).filter(|i| !used.contains(i)).collect();
        Ok(ColumnPlan {
            basis,
            text_headers: text.iter().map(|&i| names[i].clone()).collect(),
            text,
            width: names.len(),
            names,
        })
    }
}

/// The oxide basis, when the header has enough oxides to define the ratios.
///
/// Iron: a plain FeO and a plain Fe₂O₃ are used together (measured, unless `recalculate_fe3`);
/// otherwise exactly one iron column is total iron, the first present of FeOT (and aliases),
/// Fe2O3T, FeO, Fe2O3. Iron columns not used stay text.
fn oxide_basis(col: &dyn Fn(Quantity) -> Option<usize>, recalculate_fe3: bool) -> Option<Basis> {
    let feo = col(Quantity::Oxide(Oxide::FeO));
    let fe2o3 = col(Quantity::Oxide(Oxide::Fe2O3));
    let iron: Vec<(usize, Oxide)> = match (feo, fe2o3) {
        (Some(a), Some(b)) => vec![(a, Oxide::FeO), (b, Oxide::Fe2O3)],
        _ => [
            col(Quantity::TotalFeO).map(|i| (i, Oxide::FeO)),
            col(Quantity::TotalFe2O3).map(|i| (i, Oxide::Fe2O3)),
            feo.map(|i| (i, Oxide::FeO)),
            fe2o3.map(|i| (i, Oxide::Fe2O3)),
        ]
        .into_iter()
        .flatten()
        .take(1)
        .collect(),
    };
    let fe3_measured = iron.len() == 2 && !recalculate_fe3;
    let has = |o: Oxide| col(Quantity::Oxide(o)).is_some();
    let has_iron = !iron.is_empty();
    let trivalent = has(Oxide::Al2O3) || has(Oxide::Cr2O3) || has_iron;
    let divalent = has(Oxide::MgO) || has_iron;
    if !(trivalent && divalent) {
        return None;
    }
    let mut columns: Vec<(usize, Oxide)> = Oxide::ALL
        .iter()
        .filter(|o| !matches!(o, Oxide::FeO | Oxide::Fe2O3))
        .filter_map(|&o| col(Quantity::Oxide(o)).map(|i| (i, o)))
        .chain(iron)
        .collect();
    columns.sort_unstable_by_key(|&(i, _)| i);
    Some(Basis::Oxides {
        columns,
        fe3_measured,
    })
}

fn ratio_basis(col: &dyn Fn(Quantity) -> Option<usize>) -> Option<Basis> {
    let cr = col(Quantity::Ratio(RatioColumn::Cr))?;
    let fe3 = col(Quantity::Ratio(RatioColumn::Fe3))?;
    // Fe2# is the height itself; Mg# only when Fe2# is absent.
    let (z, z_is_mg) = match col(Quantity::Ratio(RatioColumn::Fe2)) {
        Some(i) => (i, false),
        None => (col(Quantity::Ratio(RatioColumn::Mg))?, true),
    };
    Some(Basis::Ratios {
        cr,
        fe3,
        z,
        z_is_mg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(header: &str) -> Result<ColumnPlan, CompositionError> {
        let fields: Vec<&[u8]> = header.split(',').map(str::as_bytes).collect();
        ColumnPlan::new("t.csv", &fields, false)
    }

    #[test]
    fn suffixes_and_spellings() {
        for h in [
            "MgO",
            "mgo",
            "MgO_pct",
            "MgO (wt%)",
            "MgO wt.%",
            "MgO_wt",
            "MgO_Sp",
            "MGO_WT%",
        ] {
            assert_eq!(recognise(h), Some(Quantity::Oxide(Oxide::MgO)), "{h}");
        }
        assert_eq!(recognise("Al₂O₃"), Some(Quantity::Oxide(Oxide::Al2O3)));
        assert_eq!(recognise("FeO*"), Some(Quantity::TotalFeO));
        assert_eq!(recognise("FeO(T)"), Some(Quantity::TotalFeO));
        assert_eq!(recognise("Fe2O3T_pct"), Some(Quantity::TotalFe2O3));
        assert_eq!(recognise("Fe³⁺#"), Some(Quantity::Ratio(RatioColumn::Fe3)));
        assert_eq!(recognise("Mgno"), Some(Quantity::Ratio(RatioColumn::Mg)));
        for h in [
            "Mg_apfu",
            "Total_pct",
            "Sumox",
            "MgO_ol",
            "Na2O_pct",
            "%",
            "",
        ] {
            assert_eq!(recognise(h), None, "{h}");
        }
    }

    #[test]
    fn oxides_win_and_everything_else_is_text() {
        let p = plan("Sample,MgO_pct,Al2O3_pct,FeO_pct,Total_pct,Mgno,Fe3no,Cr#").unwrap();
        assert_eq!(
            p.basis,
            Basis::Oxides {
                columns: vec![(1, Oxide::MgO), (2, Oxide::Al2O3), (3, Oxide::FeO)],
                fe3_measured: false
            }
        );
        assert_eq!(p.text, vec![0, 4, 5, 6, 7]);
        assert_eq!(
            p.text_headers,
            ["Sample", "Total_pct", "Mgno", "Fe3no", "Cr#"]
        );
    }

    #[test]
    fn iron_columns() {
        let measured = plan("MgO,Al2O3,FeO,Fe2O3,FeOT").unwrap();
        assert!(matches!(
            measured.basis,
            Basis::Oxides {
                fe3_measured: true,
                ..
            }
        ));
        assert_eq!(measured.text, vec![4]);
        let fields: Vec<&[u8]> = vec![b"MgO", b"FeO", b"Fe2O3"];
        let recalc = ColumnPlan::new("t.csv", &fields, true).unwrap();
        assert!(matches!(
            recalc.basis,
            Basis::Oxides {
                fe3_measured: false,
                ..
            }
        ));
        // An explicit total beats a plain FeO; the plain one stays text.
        let total = plan("MgO,FeO,FeOtot").unwrap();
        assert_eq!(
            total.basis,
            Basis::Oxides {
                columns: vec![(0, Oxide::MgO), (2, Oxide::FeO)],
                fe3_measured: false
            }
        );
        assert_eq!(total.text, vec![1]);
        let as_fe2o3 = plan("MgO,Cr2O3,Fe2O3T").unwrap();
        assert_eq!(
            as_fe2o3.basis,
            Basis::Oxides {
                columns: vec![(0, Oxide::MgO), (1, Oxide::Cr2O3), (2, Oxide::Fe2O3)],
                fe3_measured: false
            }
        );
    }

    #[test]
    fn ratio_files() {
        let p = plan("name,Cr#,Fe3#,Mg#").unwrap();
        assert_eq!(
            p.basis,
            Basis::Ratios {
                cr: 1,
                fe3: 2,
                z: 3,
                z_is_mg: true
            }
        );
        let p = plan("cr_num,fe3_num,fe2_num,mg_num,x").unwrap();
        assert_eq!(
            p.basis,
            Basis::Ratios {
                cr: 0,
                fe3: 1,
                z: 2,
                z_is_mg: false
            }
        );
        assert_eq!(p.text_headers, ["mg_num", "x"]);
        // Oxides too few to define the ratios: the ratio columns are used.
        let p = plan("SiO2,Cr#,Fe3#,Fe2#").unwrap();
        assert!(matches!(p.basis, Basis::Ratios { .. }));
    }

    #[test]
    fn unusable_and_ambiguous_headers() {
        match plan("Sample,SiO2,Cr#,Mg#") {
            Err(CompositionError::NoUsableColumns {
                found, accepted, ..
            }) => {
                assert_eq!(found, ["Sample", "SiO2", "Cr#", "Mg#"]);
                assert!(accepted.iter().any(|a| a.starts_with("FeOT / ")));
            }
            other => panic!("{other:?}"),
        }
        match plan("MgO,FeO,MgO_pct") {
            Err(e @ CompositionError::DuplicateColumn { .. }) => {
                assert_eq!(
                    e.to_string(),
                    "t.csv:1: columns 1 (MgO) and 3 (MgO_pct) both give MgO"
                );
            }
            other => panic!("{other:?}"),
        }
    }
}
