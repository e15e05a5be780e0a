//! Droop (1987) Fe³⁺ recalculation on 4 oxygens and 3 cations, and the ratios that place a
//! formula in the prism (DESIGN.md §2).
//!
//! Per oxide, moles of cation = wt% / M × cations per oxide. With all iron as Fe²⁺ the cations
//! are scaled to sum 3; the oxygens of that formula are counted (2 per Si, Ti; 1.5 per Al, Cr,
//! V; 1 per Fe²⁺, Mn, Mg, Ni, Zn, Co, Ca) and the missing charge is ferric iron:
//! Fe³⁺ = 2(4 − O), clamped to [0, Fe_total]; Fe²⁺ = Fe_total − Fe³⁺. The unclamped value is
//! kept for quality control.

use std::ops::Index;

use glam::DVec3;

use super::oxides::{Cation, Oxide};
use super::prism::Ratios;

/// Cations in the spinel formula unit.
pub const CATIONS_PER_FORMULA: f64 = 3.0;
/// Oxygens in the spinel formula unit.
pub const OXYGENS_PER_FORMULA: f64 = 4.0;

/// One analysis in oxide weight percent.
///
/// # Guarantees expected by [`Analysis::formula`]
/// Every `wt` entry is finite and ≥ 0 (the sample reader rejects other rows before they get
/// here); a blank cell is 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Analysis {
    /// Weight percent per oxide, indexed by [`Oxide::index`].
    pub wt: [f64; Oxide::COUNT],
    /// Whether the FeO and Fe₂O₃ entries are measured Fe²⁺ and Fe³⁺. When false, their iron
    /// together is the total iron and the charge balance decides the split; that is the case
    /// for total-iron columns (`FeO`, `FeOT`, `Fe2O3T`, …).
    pub fe3_measured: bool,
}

/// Why an analysis has no usable formula or ratios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FormulaError {
    #[error("every formula oxide is 0, so there are no cations")]
    NoCations,
    #[error("the oxide amounts are too large or too small to normalise")]
    OutOfRange,
    #[error("Cr + Al + Fe3+ is 0, so Cr# and Fe3# are undefined")]
    NoTrivalent,
    #[error("Mg + Fe2+ is 0, so Fe2# is undefined")]
    NoDivalent,
}

/// A spinel formula in atoms per formula unit (3 cations, 4 oxygens).
///
/// # Guarantees
/// Every entry of `apfu` is finite and ≥ 0 and they sum to 3 (to rounding);
/// 0 ≤ Fe³⁺ ≤ Fe²⁺ + Fe³⁺ as found in the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Formula {
    /// Atoms per formula unit, indexed by [`Cation::index`].
    pub apfu: [f64; Cation::COUNT],
    /// Fe³⁺ from the charge balance before clamping to [0, Fe_total]; `None` when Fe³⁺ was
    /// measured. Negative or above Fe_total flags an analysis that does not fit a stoichiometric
    /// spinel (missing oxides, a poor total, or a mixed analysis).
    pub fe3_unclamped: Option<f64>,
}

impl Index<Cation> for Formula {
    type Output = f64;
    fn index(&self, c: Cation) -> &f64 {
        &self.apfu[c.index()]
    }
}

impl Analysis {
    /// The analysis with `wt` weight percent of oxide `o` (replacing what was there).
    pub fn with(mut self, o: Oxide, wt: f64) -> Analysis {
        self.wt[o.index()] = wt;
        self
    }

    /// The Droop (1987) formula of this analysis, or the reason it has none.
    pub fn formula(&self) -> Result<Formula, FormulaError> {
        let mut moles = [0.0; Cation::COUNT];
        for o in Oxide::ALL {
            // Unmeasured Fe2O3 is total iron: counted as Fe2+ until the charge balance.
            let cation = match o.cation() {
                Cation::Fe3 if !self.fe3_measured => Cation::Fe2,
                c => c,
            };
            moles[cation.index()] += o.cation_moles(self.wt[o.index()]);
        }
        let sum: f64 = moles.iter().sum();
        if sum == 0.0 {
            return Err(FormulaError::NoCations);
        }
        let scale = CATIONS_PER_FORMULA / sum;
        if !sum.is_finite() || !scale.is_normal() {
            return Err(FormulaError::OutOfRange);
        }
        let mut apfu = moles.map(|m| m * scale);
        if self.fe3_measured {
            return Ok(Formula {
                apfu,
                fe3_unclamped: None,
            });
        }
        let oxygens: f64 = Cation::ALL
            .iter()
            .map(|&c| apfu[c.index()] * c.oxygens())
            .sum();
        let fe3_unclamped = 2.0 * (OXYGENS_PER_FORMULA - oxygens);
        let fe_total = apfu[Cation::Fe2.index()];
        let fe3 = fe3_unclamped.max(0.0).min(fe_total);
        apfu[Cation::Fe3.index()] = fe3;
        apfu[Cation::Fe2.index()] = fe_total - fe3;
        Ok(Formula {
            apfu,
            fe3_unclamped: Some(fe3_unclamped),
        })
    }
}

/// Where a composition sits: its three prism ratios, Mg#, and prism xyz.
///
/// # Guarantees
/// All ratios are in [0, 1]; `mg_num` = 1 − `ratios.fe2_num`; `prism` = `ratios.to_prism()`.
/// When `cr_num_defined` is false (Cr + Al = 0) `ratios.cr_num` is 0 and `ratios.fe3_num` is 1,
/// so the point is the Fe³⁺ edge whatever Cr# would be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub ratios: Ratios,
    pub cr_num_defined: bool,
    /// Mg/(Mg + Fe²⁺), a fraction.
    pub mg_num: f64,
    pub prism: DVec3,
}

impl Placement {
    /// The placement of ratios given directly; `cr_num` = None where Cr# is undefined.
    pub fn from_ratios(cr_num: Option<f64>, fe3_num: f64, fe2_num: f64) -> Placement {
        let ratios = Ratios {
            cr_num: cr_num.unwrap_or(0.0),
            fe3_num,
            fe2_num,
        };
        Placement {
            ratios,
            cr_num_defined: cr_num.is_some(),
            mg_num: 1.0 - fe2_num,
            prism: ratios.to_prism(),
        }
    }
}

impl Formula {
    /// Sum of all cations (3 for a formula made by [`Analysis::formula`]).
    pub fn total(&self) -> f64 {
        self.apfu.iter().sum()
    }

    /// Cr# = Cr/(Cr+Al), Fe3# = Fe³⁺/(Fe³⁺+Cr+Al), Fe2# = Fe²⁺/(Fe²⁺+Mg) and the prism point.
    /// V, Ti, Mn, Zn, Ni, Co, Ca and Si count in the formula but not in the ratios
    /// (Barnes & Roeder 2001).
    pub fn placement(&self) -> Result<Placement, FormulaError> {
        let (al, cr, fe3) = (self[Cation::Al], self[Cation::Cr], self[Cation::Fe3]);
        let (mg, fe2) = (self[Cation::Mg], self[Cation::Fe2]);
        let trivalent = al + cr + fe3;
        if trivalent <= 0.0 {
            return Err(FormulaError::NoTrivalent);
        }
        let divalent = mg + fe2;
        if divalent <= 0.0 {
            return Err(FormulaError::NoDivalent);
        }
        let cr_al = cr + al;
        let ratios = Ratios {
            cr_num: if cr_al > 0.0 { cr / cr_al } else { 0.0 },
            fe3_num: fe3 / trivalent,
            fe2_num: fe2 / divalent,
        };
        Ok(Placement {
            ratios,
            cr_num_defined: cr_al > 0.0,
            mg_num: mg / divalent,
            prism: ratios.to_prism(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measured_iron_is_kept() {
        // FeO and Fe2O3 of magnetite, measured: no charge balance, so no unclamped value.
        let a = Analysis {
            fe3_measured: true,
            ..Analysis::default()
        }
        .with(Oxide::FeO, 31.03)
        .with(Oxide::Fe2O3, 68.97);
        let f = a.formula().unwrap();
        assert_eq!(f.fe3_unclamped, None);
        assert!((f.total() - 3.0).abs() < 1e-12);
        let ratio = f[Cation::Fe3] / f[Cation::Fe2];
        let expected = (68.97 / 159.687 * 2.0) / (31.03 / 71.844);
        assert!((ratio - expected).abs() < 1e-12);
    }

    #[test]
    fn excess_oxygen_clamps_to_no_ferric_iron() {
        // Quartz-rich mix: O > 4, so the raw Fe3+ is negative and clamps to 0.
        let a = Analysis::default()
            .with(Oxide::SiO2, 30.0)
            .with(Oxide::FeO, 40.0)
            .with(Oxide::Al2O3, 30.0);
        let f = a.formula().unwrap();
        assert!(f.fe3_unclamped.unwrap() < 0.0);
        assert_eq!(f[Cation::Fe3], 0.0);
    }

    #[test]
    fn degenerate_analyses_are_named() {
        assert_eq!(Analysis::default().formula(), Err(FormulaError::NoCations));
        let mgo_only = Analysis::default()
            .with(Oxide::MgO, 10.0)
            .formula()
            .unwrap();
        assert_eq!(mgo_only.placement(), Err(FormulaError::NoTrivalent));
        let al_only = Analysis::default()
            .with(Oxide::Al2O3, 10.0)
            .formula()
            .unwrap();
        assert_eq!(al_only.placement(), Err(FormulaError::NoDivalent));
        // Subnormal amounts: 3/sum overflows.
        let tiny = Analysis::default()
            .with(Oxide::MgO, 1e-310)
            .with(Oxide::Al2O3, 1e-310);
        assert_eq!(tiny.formula(), Err(FormulaError::OutOfRange));
        // The largest amounts still normalise (each oxide divides by M > 20).
        let huge = Analysis::default()
            .with(Oxide::MgO, f64::MAX)
            .with(Oxide::Al2O3, f64::MAX);
        assert!((huge.formula().unwrap().total() - 3.0).abs() < 1e-12);
    }
}
