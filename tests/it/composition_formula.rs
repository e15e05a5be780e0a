//! Droop recalculation: end-members by hand and properties of every formula.

use prismview::composition::{
    read_samples_str, Analysis, Cation, Formula, Oxide, ReadOptions, PRISM,
};
use proptest::prelude::*;

fn formula(oxides: &[(Oxide, f64)]) -> Formula {
    oxides
        .iter()
        .fold(Analysis::default(), |a, &(o, w)| a.with(o, w))
        .formula()
        .unwrap()
}

/// Checks `f` has exactly the cations `expected` (others 0) to 1e-9.
fn assert_formula(f: &Formula, expected: &[(Cation, f64)]) {
    for c in Cation::ALL {
        let want = expected
            .iter()
            .find(|(x, _)| *x == c)
            .map_or(0.0, |&(_, v)| v);
        assert!((f[c] - want).abs() < 1e-9, "{c:?}: {} vs {want}", f[c]);
    }
}

/// Weight percent of the oxides of a formula unit, from the molar masses: `parts` are
/// (oxide, oxide formula units per spinel formula unit).
fn wt_percent(parts: &[(Oxide, f64)]) -> Vec<(Oxide, f64)> {
    let mass: f64 = parts.iter().map(|&(o, n)| n * o.molar_mass()).sum();
    parts
        .iter()
        .map(|&(o, n)| (o, 100.0 * n * o.molar_mass() / mass))
        .collect()
}

#[test]
fn spinel_mgal2o4() {
    let f = formula(&wt_percent(&[(Oxide::MgO, 1.0), (Oxide::Al2O3, 1.0)]));
    assert_formula(&f, &[(Cation::Mg, 1.0), (Cation::Al, 2.0)]);
    let p = f.placement().unwrap();
    assert!((p.prism - PRISM.corners[0].position).length() < 1e-9);
    assert!(p.cr_num_defined && (p.mg_num - 1.0).abs() < 1e-12);
}

#[test]
fn chromite_fecr2o4() {
    let f = formula(&wt_percent(&[(Oxide::FeO, 1.0), (Oxide::Cr2O3, 1.0)]));
    assert_formula(&f, &[(Cation::Fe2, 1.0), (Cation::Cr, 2.0)]);
    assert!(f.fe3_unclamped.unwrap().abs() < 1e-9);
    let p = f.placement().unwrap();
    assert!((p.prism - PRISM.corners[4].position).length() < 1e-9);
}

#[test]
fn magnetite_from_total_feo() {
    // Fe3O4 = FeO·Fe2O3 reported as total FeO: 3 FeO per formula unit.
    let f = formula(&wt_percent(&[(Oxide::FeO, 3.0)]));
    assert_formula(&f, &[(Cation::Fe2, 1.0), (Cation::Fe3, 2.0)]);
    assert!((f.fe3_unclamped.unwrap() - 2.0).abs() < 1e-9);
    let p = f.placement().unwrap();
    assert!(!p.cr_num_defined, "Cr + Al = 0");
    assert!((p.prism - PRISM.corners[5].position).length() < 1e-9);
}

#[test]
fn magnesioferrite_from_total_feo() {
    let f = formula(&wt_percent(&[(Oxide::MgO, 1.0), (Oxide::FeO, 2.0)]));
    assert_formula(&f, &[(Cation::Mg, 1.0), (Cation::Fe3, 2.0)]);
    let p = f.placement().unwrap();
    assert!((p.prism - PRISM.corners[2].position).length() < 1e-9);
}

#[test]
fn total_iron_as_fe2o3_gives_the_same_formula() {
    // Magnetite's iron as Fe2O3T (1.5 Fe2O3 per formula unit) or as FeO: same formula.
    let from_fe2o3 = read_samples_str(
        "m.csv",
        &format!("Fe2O3T\n{}\n", 1.5 * Oxide::Fe2O3.molar_mass()),
        &ReadOptions::default(),
    )
    .unwrap();
    let f = from_fe2o3.rows[0].formula.unwrap();
    assert_formula(&f, &[(Cation::Fe2, 1.0), (Cation::Fe3, 2.0)]);
}

#[test]
fn end_members_through_the_reader() {
    let csv = "\
name,MgO,Al2O3,Cr2O3,FeO
spinel,40.304,101.961,,
chromite,,,151.990,71.844
magnetite,,,,215.532
magnesioferrite,40.304,,,143.688
hercynite,,101.961,,71.844
magnesiochromite,40.304,,151.990,
";
    let t = read_samples_str("ends.csv", csv, &ReadOptions::default()).unwrap();
    assert!(t.skipped.is_empty(), "{:?}", t.skipped);
    let corner = [0, 4, 5, 2, 3, 1];
    for (row, &k) in t.rows.iter().zip(&corner) {
        assert!(
            (row.prism - PRISM.corners[k].position).length() < 1e-9,
            "{}: {:?}",
            row.text[0],
            row.prism
        );
        assert!((row.formula.unwrap().total() - 3.0).abs() < 1e-12);
    }
}

/// An analysis with random amounts of every oxide, many of them zero.
fn any_analysis() -> impl Strategy<Value = Analysis> {
    let amount = prop_oneof![Just(0.0), 0.0..100.0f64, 0.0..1e-3f64];
    (
        proptest::collection::vec(amount, Oxide::COUNT),
        any::<bool>(),
    )
        .prop_map(|(wt, measured)| {
            let mut a = Analysis {
                fe3_measured: measured,
                ..Analysis::default()
            };
            a.wt.copy_from_slice(&wt);
            a
        })
}

proptest! {
    #[test]
    fn every_formula_has_three_cations_and_bounded_ferric_iron(a in any_analysis()) {
        let Ok(f) = a.formula() else {
            // Only an analysis without any formula oxide has no formula.
            prop_assert!(a.wt.iter().all(|&w| w == 0.0));
            return Ok(());
        };
        prop_assert!((f.total() - 3.0).abs() < 1e-12, "total {}", f.total());
        prop_assert!(f.apfu.iter().all(|&x| x.is_finite() && x >= 0.0));
        // Total iron in the formula: Fe2O3 and FeO cations scaled like every other cation.
        let fe_moles = Oxide::FeO.cation_moles(a.wt[Oxide::FeO.index()])
            + Oxide::Fe2O3.cation_moles(a.wt[Oxide::Fe2O3.index()]);
        let all_moles: f64 = Oxide::ALL.iter().map(|o| o.cation_moles(a.wt[o.index()])).sum();
        let fe_total = 3.0 * fe_moles / all_moles;
        prop_assert!((f[Cation::Fe2] + f[Cation::Fe3] - fe_total).abs() < 1e-12);
        prop_assert!(f[Cation::Fe3] >= 0.0 && f[Cation::Fe3] <= fe_total + 1e-15);
        if let Ok(p) = f.placement() {
            let r = p.ratios;
            for v in [r.cr_num, r.fe3_num, r.fe2_num, p.mg_num] {
                prop_assert!((0.0..=1.0).contains(&v), "{r:?}");
            }
            prop_assert!((p.mg_num + r.fe2_num - 1.0).abs() < 1e-12);
            prop_assert!(PRISM.contains(p.prism, 1e-12));
        }
    }

    #[test]
    fn droop_restores_the_charge_balance(a in any_analysis()) {
        // When nothing was clamped, the formula has exactly 4 oxygens.
        let mut a = a;
        a.fe3_measured = false;
        let Ok(f) = a.formula() else { return Ok(()) };
        let raw = f.fe3_unclamped.unwrap();
        let fe_total = f[Cation::Fe2] + f[Cation::Fe3];
        if raw >= 0.0 && raw <= fe_total {
            let oxygens: f64 = Cation::ALL.iter().map(|&c| f[c] * c.oxygens()).sum();
            prop_assert!((oxygens - 4.0).abs() < 1e-12, "O = {oxygens}");
        }
    }
}
