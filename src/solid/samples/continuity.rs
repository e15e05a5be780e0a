//! Continuity of the fit of a sample solid (DESIGN.md §4): DMS basis functions whose
//! coefficients every polynomial of the spline's degree makes equal, which the fit ties to
//! one unknown ([`super::fit`]), so the polynomial pieces of neighbouring triangles hold
//! together.
//!
//! Why: a DMS function over small knot clouds changes from one triangle's piece to the next
//! within narrow knot-line bundles along the edges, which no smoothing quadrature resolves, and
//! a fit left free there hid steps and creases in them that the tessellation then had to chase.
//!
//! With b the blossom of a polynomial, the coefficient of basis function (I, β) is b at the
//! arguments tᵢ₀,₀..β₀−1, tᵢ₁,₀..β₁−1, tᵢ₂,₀..β₂−1 ([`DmsSpace::blossom_arguments`]), so
//! functions of different triangles with the same arguments (drawn from a shared edge's or
//! vertex's clouds only) have equal coefficients, cₖ = cₗ. For degree 2 every function is
//! such (its β has a zero), so tying leaves one unknown per vertex and per edge, as many as
//! a quadratic Lagrange element, and a third of the coefficients. (These were once penalty
//! rows, weighted 100 times the thin-plate term: the tied fit is as smooth and its system a
//! third the size, factored about three times as fast. Rows for first derivatives across
//! edges, the analogue of Bézier C1 conditions, were tried too: strong, they left C1
//! piecewise quadratics, nearly one polynomial, and the fit wiggled; weak, they saved under a
//! tenth of the triangles.)

use std::collections::BTreeMap;

use crate::spline::dms::DmsSpace;

/// Pairs (k, l) of basis functions with equal blossom arguments (cₖ = cₗ for every
/// polynomial), chained per group of equal arguments in basis order.
pub(super) fn continuity_pairs(space: &DmsSpace) -> Vec<(u32, u32)> {
    // Arguments as (vertex, how many of its cloud's first knots), sorted.
    let mut groups: BTreeMap<Vec<(u32, usize)>, Vec<u32>> = BTreeMap::new();
    for k in 0..space.len() {
        let (t, beta) = space.basis_id(k);
        if beta.iter().all(|&b| b > 0) {
            continue; // arguments from all three clouds: only this triangle has them
        }
        let tri = space.triangles()[t];
        let mut key: Vec<(u32, usize)> = (0..3)
            .filter(|&s| beta[s] > 0)
            .map(|s| (tri[s], beta[s]))
            .collect();
        key.sort_unstable();
        groups.entry(key).or_default().push(k as u32);
    }
    groups
        .values()
        .flat_map(|members| members.windows(2).map(|p| (p[0], p[1])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// The blossom of Σ (αx + βy + γ)ⁿ over a few linear forms: Σ Πₖ (α xₖ + β yₖ + γ).
    fn blossom(args: &[DVec2]) -> f64 {
        [(1.0, 0.5, -0.2), (-0.3, 2.0, 0.7), (0.8, -1.1, 0.1)]
            .iter()
            .map(|&(a, b, c)| args.iter().map(|p| a * p.x + b * p.y + c).product::<f64>())
            .sum()
    }

    #[test]
    fn rows_vanish_on_polynomials() {
        let vertices: Vec<DVec2> = (0..25)
            .map(|k| {
                let (i, j) = ((k % 5) as f64, (k / 5) as f64);
                DVec2::new(
                    i + 0.3 * (k as f64 * 1.7).sin(),
                    j + 0.3 * (k as f64 * 2.3).cos(),
                )
            })
            .collect();
        for degree in 2..=3 {
            let space = DmsSpace::new(vertices.clone(), degree, None).unwrap();
            let c: Vec<f64> = (0..space.len())
                .map(|k| blossom(&space.blossom_arguments(k)))
                .collect();
            let pairs = continuity_pairs(&space);
            assert!(
                pairs.len() > space.triangles().len(),
                "{} rows",
                pairs.len()
            );
            let worst = pairs
                .iter()
                .map(|&(k, l)| (c[k as usize] - c[l as usize]).abs())
                .fold(0.0, f64::max);
            let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(worst < 1e-14 * scale, "degree {degree}: residual {worst:e}");
        }
    }
}
