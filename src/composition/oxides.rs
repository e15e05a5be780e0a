//! The oxides a spinel analysis reports and the cations of the spinel formula (DESIGN.md §2).
//!
//! Molar masses are in g/mol, as DESIGN.md §2 lists them. Every oxide brings one kind of cation;
//! vanadium is counted as V³⁺ in the formula whether it was reported as V₂O₃ or V₂O₅, and iron
//! as Fe²⁺ until the Fe³⁺ recalculation splits it.

/// A cation of the spinel formula, in the order of the `*_apfu` output columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cation {
    Si,
    Ti,
    Al,
    Cr,
    V,
    Fe3,
    Fe2,
    Mn,
    Mg,
    Ni,
    Zn,
    Co,
    Ca,
}

impl Cation {
    /// How many kinds of cation the formula has.
    pub const COUNT: usize = 13;

    /// Every cation, in output order (`si_apfu … ca_apfu`).
    pub const ALL: [Cation; Cation::COUNT] = [
        Cation::Si,
        Cation::Ti,
        Cation::Al,
        Cation::Cr,
        Cation::V,
        Cation::Fe3,
        Cation::Fe2,
        Cation::Mn,
        Cation::Mg,
        Cation::Ni,
        Cation::Zn,
        Cation::Co,
        Cation::Ca,
    ];

    /// Position in [`Cation::ALL`] and in [`crate::composition::Formula::apfu`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The output column name, e.g. `fe3_apfu`.
    pub const fn apfu_column(self) -> &'static str {
        match self {
            Cation::Si => "si_apfu",
            Cation::Ti => "ti_apfu",
            Cation::Al => "al_apfu",
            Cation::Cr => "cr_apfu",
            Cation::V => "v_apfu",
            Cation::Fe3 => "fe3_apfu",
            Cation::Fe2 => "fe2_apfu",
            Cation::Mn => "mn_apfu",
            Cation::Mg => "mg_apfu",
            Cation::Ni => "ni_apfu",
            Cation::Zn => "zn_apfu",
            Cation::Co => "co_apfu",
            Cation::Ca => "ca_apfu",
        }
    }

    /// Oxygens per cation of this valence: half its charge (2 for Si⁴⁺, 1.5 for Al³⁺, 1 for Mg²⁺).
    pub const fn oxygens(self) -> f64 {
        match self {
            Cation::Si | Cation::Ti => 2.0,
            Cation::Al | Cation::Cr | Cation::V | Cation::Fe3 => 1.5,
            Cation::Fe2
            | Cation::Mn
            | Cation::Mg
            | Cation::Ni
            | Cation::Zn
            | Cation::Co
            | Cation::Ca => 1.0,
        }
    }
}

/// An oxide as reported in an analysis, in weight percent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Oxide {
    SiO2,
    TiO2,
    Al2O3,
    Cr2O3,
    V2O3,
    V2O5,
    /// Measured ferric iron, or total iron given as Fe₂O₃ (see [`crate::composition::Analysis`]).
    Fe2O3,
    /// Ferrous iron, or total iron given as FeO.
    FeO,
    MnO,
    MgO,
    NiO,
    ZnO,
    CoO,
    CaO,
}

impl Oxide {
    /// How many oxides an analysis can hold.
    pub const COUNT: usize = 14;

    /// Every oxide, in the order of [`crate::composition::Analysis::wt`].
    pub const ALL: [Oxide; Oxide::COUNT] = [
        Oxide::SiO2,
        Oxide::TiO2,
        Oxide::Al2O3,
        Oxide::Cr2O3,
        Oxide::V2O3,
        Oxide::V2O5,
        Oxide::Fe2O3,
        Oxide::FeO,
        Oxide::MnO,
        Oxide::MgO,
        Oxide::NiO,
        Oxide::ZnO,
        Oxide::CoO,
        Oxide::CaO,
    ];

    /// Position in [`Oxide::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The formula as a column name would spell it (`Al2O3`).
    pub const fn name(self) -> &'static str {
        match self {
            Oxide::SiO2 => "SiO2",
            Oxide::TiO2 => "TiO2",
            Oxide::Al2O3 => "Al2O3",
            Oxide::Cr2O3 => "Cr2O3",
            Oxide::V2O3 => "V2O3",
            Oxide::V2O5 => "V2O5",
            Oxide::Fe2O3 => "Fe2O3",
            Oxide::FeO => "FeO",
            Oxide::MnO => "MnO",
            Oxide::MgO => "MgO",
            Oxide::NiO => "NiO",
            Oxide::ZnO => "ZnO",
            Oxide::CoO => "CoO",
            Oxide::CaO => "CaO",
        }
    }

    /// Molar mass in g/mol (DESIGN.md §2).
    pub const fn molar_mass(self) -> f64 {
        match self {
            Oxide::SiO2 => 60.083,
            Oxide::TiO2 => 79.865,
            Oxide::Al2O3 => 101.961,
            Oxide::Cr2O3 => 151.990,
            Oxide::V2O3 => 149.881,
            Oxide::V2O5 => 181.880,
            Oxide::Fe2O3 => 159.687,
            Oxide::FeO => 71.844,
            Oxide::MnO => 70.937,
            Oxide::MgO => 40.304,
            Oxide::NiO => 74.692,
            Oxide::ZnO => 81.38,
            Oxide::CoO => 74.932,
            Oxide::CaO => 56.077,
        }
    }

    /// Cations per oxide formula unit: 1 for RO and RO₂, 2 for R₂O₃ and R₂O₅.
    pub const fn cations(self) -> f64 {
        match self {
            Oxide::Al2O3 | Oxide::Cr2O3 | Oxide::V2O3 | Oxide::V2O5 | Oxide::Fe2O3 => 2.0,
            _ => 1.0,
        }
    }

    /// The cation this oxide brings to the formula. Fe₂O₃ brings Fe³⁺ only when it was measured;
    /// [`crate::composition::Analysis`] decides.
    pub const fn cation(self) -> Cation {
        match self {
            Oxide::SiO2 => Cation::Si,
            Oxide::TiO2 => Cation::Ti,
            Oxide::Al2O3 => Cation::Al,
            Oxide::Cr2O3 => Cation::Cr,
            Oxide::V2O3 | Oxide::V2O5 => Cation::V,
            Oxide::Fe2O3 => Cation::Fe3,
            Oxide::FeO => Cation::Fe2,
            Oxide::MnO => Cation::Mn,
            Oxide::MgO => Cation::Mg,
            Oxide::NiO => Cation::Ni,
            Oxide::ZnO => Cation::Zn,
            Oxide::CoO => Cation::Co,
            Oxide::CaO => Cation::Ca,
        }
    }

    /// Moles of cation per 100 g of sample for `wt` weight percent of this oxide.
    pub fn cation_moles(self, wt: f64) -> f64 {
        wt / self.molar_mass() * self.cations()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_in_index_order() {
        for (i, c) in Cation::ALL.iter().enumerate() {
            assert_eq!(c.index(), i);
        }
        for (i, o) in Oxide::ALL.iter().enumerate() {
            assert_eq!(o.index(), i);
        }
    }
}
