//! Tensor-product B-spline surfaces S(u, v) = Σᵢ Σⱼ Pᵢⱼ Nᵢ(u) Nⱼ(v) over [0, 1]², with a
//! [`Basis`] in each direction, and grid evaluation through precomputed row and column bases.

use glam::DVec3;

use super::bspline::{Basis, BasisValues};

/// A point of the surface with its first derivatives and the mixed second derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub position: DVec3,
    /// ∂S/∂u
    pub du: DVec3,
    /// ∂S/∂v
    pub dv: DVec3,
    /// ∂²S/∂u∂v (gives the limit normal where ∂S/∂u vanishes, at a collapsed ring).
    pub duv: DVec3,
}

/// A tensor-product B-spline surface.
///
/// # Guarantees
/// `net.len() == u.count() * v.count()`; control point (i, j) (i along u, j along v) is
/// `net[j * u.count() + i]`, so each row j is one ring of constant v.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorSurface {
    u: Basis,
    v: Basis,
    net: Vec<DVec3>,
}

impl TensorSurface {
    /// `None` when the net's size does not match the two bases.
    pub fn new(u: Basis, v: Basis, net: Vec<DVec3>) -> Option<TensorSurface> {
        (net.len() == u.count() * v.count()).then_some(TensorSurface { u, v, net })
    }

    pub fn u_basis(&self) -> &Basis {
        &self.u
    }

    pub fn v_basis(&self) -> &Basis {
        &self.v
    }

    /// Control points, ring by ring (rows of constant v).
    pub fn net(&self) -> &[DVec3] {
        &self.net
    }

    fn control(&self, i: usize, j: usize) -> DVec3 {
        self.net[j * self.u.count() + i]
    }

    /// The control points of the u-curve at one v: Qᵢ = Σⱼ Pᵢⱼ N⁽ᵏ⁾ⱼ(v) for derivative order k.
    /// This is the row half of a grid evaluation; the u basis then finishes each point.
    pub fn row_curve(&self, bv: &BasisValues, order: usize, out: &mut Vec<DVec3>) {
        let (m, n, q) = (self.u.count(), self.v.count(), self.v.degree());
        out.clear();
        out.resize(m, DVec3::ZERO);
        for s in 0..=q {
            let w = bv.values[order][s];
            if w == 0.0 {
                continue;
            }
            let j = (bv.first + s) % n;
            for (i, o) in out.iter_mut().enumerate() {
                *o += self.control(i, j) * w;
            }
        }
    }

    /// Σᵢ Qᵢ N⁽ᵏ⁾ᵢ(u) over a row curve's control points.
    pub fn finish(&self, row: &[DVec3], bu: &BasisValues, order: usize) -> DVec3 {
        let m = self.u.count();
        (0..=self.u.degree()).fold(DVec3::ZERO, |acc, r| {
            acc + row[(bu.first + r) % m] * bu.values[order][r]
        })
    }

    /// S(u, v).
    pub fn eval(&self, u: f64, v: f64) -> DVec3 {
        self.eval_with(&self.u.eval(u, 0), &self.v.eval(v, 0), false)
            .position
    }

    /// S and its derivatives at (u, v).
    pub fn eval_derivs(&self, u: f64, v: f64) -> SurfacePoint {
        self.eval_with(&self.u.eval(u, 1), &self.v.eval(v, 1), true)
    }

    /// Evaluation from precomputed basis values (with first derivatives when `derivs`).
    pub fn eval_with(&self, bu: &BasisValues, bv: &BasisValues, derivs: bool) -> SurfacePoint {
        let (m, n) = (self.u.count(), self.v.count());
        let mut out = SurfacePoint {
            position: DVec3::ZERO,
            du: DVec3::ZERO,
            dv: DVec3::ZERO,
            duv: DVec3::ZERO,
        };
        for s in 0..=self.v.degree() {
            let j = (bv.first + s) % n;
            for r in 0..=self.u.degree() {
                let p = self.control((bu.first + r) % m, j);
                let (nu, nv) = (bu.values[0][r], bv.values[0][s]);
                out.position += p * (nu * nv);
                if derivs {
                    let (du, dv) = (bu.values[1][r], bv.values[1][s]);
                    out.du += p * (du * nv);
                    out.dv += p * (nu * dv);
                    out.duv += p * (du * dv);
                }
            }
        }
        out
    }

    /// S on the grid `us × vs`, row by row (index `j * us.len() + i`), through one u-basis
    /// table shared by every row and one row curve per v.
    pub fn eval_grid(&self, us: &[f64], vs: &[f64]) -> Vec<DVec3> {
        let tu = self.u.table(us, 0);
        let mut row = Vec::new();
        let mut out = Vec::with_capacity(us.len() * vs.len());
        for &v in vs {
            self.row_curve(&self.v.eval(v, 0), 0, &mut row);
            out.extend(tu.iter().map(|bu| self.finish(&row, bu, 0)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::bspline::KnotKind;

    fn surface(p: usize, q: usize) -> TensorSurface {
        let (m, n) = (7, 6);
        let net = (0..n)
            .flat_map(|j| {
                (0..m).map(move |i| {
                    let a = i as f64 / m as f64 * std::f64::consts::TAU;
                    DVec3::new(a.cos() * (1.0 + 0.1 * j as f64), a.sin(), j as f64 * 0.3)
                })
            })
            .collect();
        TensorSurface::new(
            Basis::new(KnotKind::Periodic, p, m).unwrap(),
            Basis::new(KnotKind::Clamped, q, n).unwrap(),
            net,
        )
        .unwrap()
    }

    #[test]
    fn grid_matches_pointwise() {
        let s = surface(3, 2);
        let us: Vec<f64> = (0..13).map(|i| i as f64 / 13.0).collect();
        let vs: Vec<f64> = (0..=9).map(|j| j as f64 / 9.0).collect();
        let g = s.eval_grid(&us, &vs);
        for (j, &v) in vs.iter().enumerate() {
            for (i, &u) in us.iter().enumerate() {
                assert!((g[j * us.len() + i] - s.eval(u, v)).length() < 1e-14);
            }
        }
    }

    #[test]
    fn derivatives_match_differences() {
        let s = surface(3, 3);
        let (u, v, h) = (0.31, 0.47, 1e-6);
        let d = s.eval_derivs(u, v);
        let fu = (s.eval(u + h, v) - s.eval(u - h, v)) / (2.0 * h);
        let fv = (s.eval(u, v + h) - s.eval(u, v - h)) / (2.0 * h);
        let fuv = (s.eval(u + h, v + h) - s.eval(u + h, v - h) - s.eval(u - h, v + h)
            + s.eval(u - h, v - h))
            / (4.0 * h * h);
        assert!((d.du - fu).length() < 1e-6);
        assert!((d.dv - fv).length() < 1e-6);
        assert!((d.duv - fuv).length() < 1e-3);
    }

    #[test]
    fn net_size_is_checked() {
        let b = Basis::new(KnotKind::Clamped, 1, 2).unwrap();
        assert!(TensorSurface::new(b.clone(), b, vec![DVec3::ZERO; 3]).is_none());
    }
}
