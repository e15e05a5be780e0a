//! The spinel prism: an affine map between compositional ratios and prism xyz.
//!
//! The base is the trivalent triangle, equilateral with side 1: Al at (0, 0), Cr at (1, 0),
//! Fe³⁺ at (½, √3⁄2). Height z = Fe2# = Fe²⁺/(Fe²⁺+Mg): 0 at the Mg end, 1 at the Fe²⁺ end.
//! Prism units are these lengths; the prism is 1 high.

use glam::{DVec2, DVec3};

/// Compositional ratios, each a fraction in [0, 1].
///
/// `cr_num` = Cr/(Cr+Al), `fe3_num` = Fe³⁺/(Fe³⁺+Cr+Al), `fe2_num` = Fe²⁺/(Fe²⁺+Mg) = 1 − Mg#.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratios {
    pub cr_num: f64,
    pub fe3_num: f64,
    pub fe2_num: f64,
}

const SQRT3_2: f64 = 0.866_025_403_784_438_6;

/// Base-triangle corners (z = 0): Al, Cr, Fe³⁺.
pub const AL: DVec2 = DVec2::new(0.0, 0.0);
pub const CR: DVec2 = DVec2::new(1.0, 0.0);
pub const FE3: DVec2 = DVec2::new(0.5, SQRT3_2);

impl Ratios {
    /// Prism xyz of this composition: `X_Al·Al + X_Cr·Cr + X_Fe3·Fe3` in the base, z = Fe2#.
    pub fn to_prism(self) -> DVec3 {
        let x_fe3 = self.fe3_num;
        let x_cr = self.cr_num * (1.0 - self.fe3_num);
        let x_al = (1.0 - self.cr_num) * (1.0 - self.fe3_num);
        let b = AL * x_al + CR * x_cr + FE3 * x_fe3;
        DVec3::new(b.x, b.y, self.fe2_num)
    }

    /// The inverse of [`Ratios::to_prism`]. At the Fe³⁺ apex (fe3_num = 1) Cr# is undefined and
    /// returned as 0.
    pub fn from_prism(p: DVec3) -> Ratios {
        let fe3_num = p.y / SQRT3_2;
        let rest = 1.0 - fe3_num;
        // x = X_Cr + ½·X_Fe3, so X_Cr = x − ½·fe3_num.
        let x_cr = p.x - 0.5 * fe3_num;
        let cr_num = if rest.abs() > 1e-15 { x_cr / rest } else { 0.0 };
        Ratios {
            cr_num,
            fe3_num,
            fe2_num: p.z,
        }
    }
}

/// An end-member corner of the prism, with its formula for labels.
#[derive(Debug, Clone, Copy)]
pub struct Corner {
    pub formula: &'static str,
    pub name: &'static str,
    pub position: DVec3,
}

/// The prism's fixed geometry: six labelled corners and nine edges.
pub struct Prism {
    pub corners: [Corner; 6],
    /// Index pairs into `corners`.
    pub edges: [(usize, usize); 9],
}

/// The spinel prism. Corners 0–2 are the Mg face (z = 0): Al, Cr, Fe³⁺; 3–5 the Fe²⁺ face.
pub const PRISM: Prism = Prism {
    corners: [
        Corner {
            formula: "MgAl₂O₄",
            name: "spinel",
            position: DVec3::new(0.0, 0.0, 0.0),
        },
        Corner {
            formula: "MgCr₂O₄",
            name: "magnesiochromite",
            position: DVec3::new(1.0, 0.0, 0.0),
        },
        Corner {
            formula: "MgFe₂O₄",
            name: "magnesioferrite",
            position: DVec3::new(0.5, SQRT3_2, 0.0),
        },
        Corner {
            formula: "FeAl₂O₄",
            name: "hercynite",
            position: DVec3::new(0.0, 0.0, 1.0),
        },
        Corner {
            formula: "FeCr₂O₄",
            name: "chromite",
            position: DVec3::new(1.0, 0.0, 1.0),
        },
        Corner {
            formula: "Fe₃O₄",
            name: "magnetite",
            position: DVec3::new(0.5, SQRT3_2, 1.0),
        },
    ],
    edges: [
        (0, 1),
        (1, 2),
        (2, 0),
        (3, 4),
        (4, 5),
        (5, 3),
        (0, 3),
        (1, 4),
        (2, 5),
    ],
};

impl Prism {
    /// Centre of the prism (centroid of the corners).
    pub fn centre(&self) -> DVec3 {
        DVec3::new(0.5, SQRT3_2 / 3.0, 0.5)
    }

    /// Whether `p` lies inside the closed prism, allowing `tolerance` prism units outside.
    pub fn contains(&self, p: DVec3, tolerance: f64) -> bool {
        let r = Ratios::from_prism(p);
        let x_fe3 = r.fe3_num;
        let x_cr = p.x - 0.5 * x_fe3;
        let x_al = 1.0 - x_fe3 - x_cr;
        let t = tolerance;
        x_fe3 >= -t && x_cr >= -t && x_al >= -t && p.z >= -t && p.z <= 1.0 + t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_come_from_their_ratios() {
        let cases = [
            ((0.0, 0.0, 0.0), 0),
            ((1.0, 0.0, 0.0), 1),
            ((0.3, 1.0, 0.0), 2),
            ((0.0, 0.0, 1.0), 3),
            ((1.0, 0.0, 1.0), 4),
            ((0.7, 1.0, 1.0), 5),
        ];
        for ((c, f3, f2), k) in cases {
            let p = Ratios {
                cr_num: c,
                fe3_num: f3,
                fe2_num: f2,
            }
            .to_prism();
            assert!((p - PRISM.corners[k].position).length() < 1e-15, "{k}");
        }
    }

    #[test]
    fn round_trip() {
        for i in 0..=10 {
            for j in 0..10 {
                let r = Ratios {
                    cr_num: i as f64 / 10.0,
                    fe3_num: j as f64 / 10.0,
                    fe2_num: 0.37,
                };
                let back = Ratios::from_prism(r.to_prism());
                assert!((back.cr_num - r.cr_num).abs() < 1e-14);
                assert!((back.fe3_num - r.fe3_num).abs() < 1e-14);
                assert!(PRISM.contains(r.to_prism(), 1e-12));
            }
        }
        assert!(!PRISM.contains(DVec3::new(-0.1, 0.0, 0.5), 1e-3));
        assert!(!PRISM.contains(DVec3::new(0.5, 0.2, 1.2), 1e-3));
    }
}
