//! The domain plane of a sample solid: an orthonormal, right-handed frame (e₁, e₂, n) at an
//! origin, so prism point p = origin + u₁e₁ + u₂e₂ + s·n (DESIGN.md §4).

use glam::{DMat3, DVec2, DVec3};

/// Which plane the samples are projected onto.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Domain {
    /// The plane of the two largest principal axes of the sample cloud (the default).
    #[default]
    PrincipalAxes,
    /// The prism base (x, y), with s along the prism's z (Fe2#).
    Base,
}

/// An orthonormal right-handed frame; distances are the same in domain and prism units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomainFrame {
    pub origin: DVec3,
    /// e₁, e₂ (the domain plane) and n = e₁ × e₂ (the offset direction s).
    pub axes: [DVec3; 3],
}

/// A cluster whose spread (standard deviation) along an axis is below this many reaches is
/// flat along it: a set on a line, or at a point, for the envelope's purposes (its thickness
/// is about half a reach).
pub const FLAT_SPREAD: f64 = 0.1;

impl DomainFrame {
    /// The frame for `points` (finite, at least one): origin at their centroid; axes from
    /// the principal axes (largest variance first; each axis signed so that its largest
    /// component is positive, n completing a right-handed frame) or the prism axes.
    pub fn new(points: &[DVec3], domain: Domain) -> DomainFrame {
        let origin = centroid(points);
        let axes = match domain {
            Domain::Base => [DVec3::X, DVec3::Y, DVec3::Z],
            Domain::PrincipalAxes => principal_axes(covariance(points, origin)).0,
        };
        DomainFrame { origin, axes }
    }

    /// The frame of one cluster of a sample set with reach `reach` (DESIGN.md §4, one plane
    /// per cluster): [`DomainFrame::new`], except that under [`Domain::PrincipalAxes`] a
    /// cluster flat along two axes (a single sample, duplicates, a tight clump: spread below
    /// [`FLAT_SPREAD`] reaches) gets the plane through its centroid parallel to the base, and
    /// one flat along its second axis (a line) the plane through its axis and the prism's z
    /// (or its x, for a line along z). Those planes are well defined where the principal
    /// axes are not.
    pub fn for_cluster(points: &[DVec3], domain: Domain, reach: f64) -> DomainFrame {
        let origin = centroid(points);
        if domain == Domain::Base {
            return DomainFrame::new(points, domain);
        }
        let (axes, variances) = principal_axes(covariance(points, origin));
        let spread = variances.map(|v| (v.max(0.0) / points.len() as f64).sqrt());
        let flat = FLAT_SPREAD * reach;
        let axes = if spread[0] < flat {
            [DVec3::X, DVec3::Y, DVec3::Z]
        } else if spread[1] < flat {
            let e1 = axes[0];
            let across = if e1.cross(DVec3::Z).length() > 0.1 {
                DVec3::Z
            } else {
                DVec3::X
            };
            let n = e1.cross(across).normalize();
            [e1, n.cross(e1), n]
        } else {
            axes
        };
        DomainFrame { origin, axes }
    }

    /// (u, s) of a prism point.
    pub fn to_domain(&self, p: DVec3) -> (DVec2, f64) {
        let d = p - self.origin;
        (
            DVec2::new(d.dot(self.axes[0]), d.dot(self.axes[1])),
            d.dot(self.axes[2]),
        )
    }

    /// The domain components (u, s) of a prism direction.
    pub fn vector_to_domain(&self, v: DVec3) -> (DVec2, f64) {
        (
            DVec2::new(v.dot(self.axes[0]), v.dot(self.axes[1])),
            v.dot(self.axes[2]),
        )
    }

    /// The prism point at (u, s).
    pub fn to_prism(&self, u: DVec2, s: f64) -> DVec3 {
        self.origin + self.vector_to_prism(u, s)
    }

    /// The prism direction with domain components (u, s).
    pub fn vector_to_prism(&self, u: DVec2, s: f64) -> DVec3 {
        self.axes[0] * u.x + self.axes[1] * u.y + self.axes[2] * s
    }
}

fn centroid(points: &[DVec3]) -> DVec3 {
    points.iter().copied().sum::<DVec3>() / points.len().max(1) as f64
}

/// Σ (p − origin)(p − origin)ᵀ.
fn covariance(points: &[DVec3], origin: DVec3) -> DMat3 {
    let mut cov = DMat3::ZERO;
    for p in points {
        let d = *p - origin;
        cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    cov
}

/// Eigenvectors of a symmetric 3×3 matrix by cyclic Jacobi rotations, by decreasing
/// eigenvalue, signed and completed to a right-handed frame as [`DomainFrame::new`] says,
/// with the eigenvalues. Degenerate spectra (collinear, coincident points) still give an
/// orthonormal frame.
fn principal_axes(mut a: DMat3) -> ([DVec3; 3], [f64; 3]) {
    let mut v = DMat3::IDENTITY;
    for _sweep in 0..50 {
        let off = a.x_axis.y.powi(2) + a.x_axis.z.powi(2) + a.y_axis.z.powi(2);
        let scale = a.x_axis.x.powi(2) + a.y_axis.y.powi(2) + a.z_axis.z.powi(2);
        if off <= 1e-30 * scale || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = a.col(q)[p];
            if apq == 0.0 {
                continue;
            }
            let (app, aqq) = (a.col(p)[p], a.col(q)[q]);
            let theta = (aqq - app) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut r = DMat3::IDENTITY;
            *r.col_mut(p) = DVec3::ZERO;
            *r.col_mut(q) = DVec3::ZERO;
            r.col_mut(p)[p] = c;
            r.col_mut(p)[q] = -s;
            r.col_mut(q)[p] = s;
            r.col_mut(q)[q] = c;
            a = r.transpose() * a * r;
            v *= r;
        }
    }
    let mut pairs: Vec<(f64, DVec3)> = (0..3).map(|i| (a.col(i)[i], v.col(i))).collect();
    // Largest variance first; equal variances keep the prism axes' order.
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    let sign = |e: DVec3| {
        let m = e.abs().max_element();
        let k = if e.x.abs() == m {
            e.x
        } else if e.y.abs() == m {
            e.y
        } else {
            e.z
        };
        if k < 0.0 {
            -e
        } else {
            e
        }
    };
    let e1 = sign(pairs[0].1).normalize();
    let e2 = sign(pairs[1].1 - e1 * pairs[1].1.dot(e1)).normalize();
    ([e1, e2, e1.cross(e2)], [pairs[0].0, pairs[1].0, pairs[2].0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_axes_of_an_elongated_cloud() {
        let dir = DVec3::new(1.0, 2.0, 0.5).normalize();
        let side = dir.cross(DVec3::Z).normalize();
        let pts: Vec<DVec3> = (0..50)
            .map(|i| {
                let t = i as f64 / 49.0 - 0.5;
                DVec3::splat(0.3) + dir * t + side * (0.2 * (i as f64 * 1.7).sin())
            })
            .collect();
        let f = DomainFrame::new(&pts, Domain::PrincipalAxes);
        assert!(f.axes[0].dot(dir).abs() > 0.999);
        assert!((f.axes[0].cross(f.axes[1]).dot(f.axes[2]) - 1.0).abs() < 1e-12);
        let p = DVec3::new(0.1, 0.7, 0.4);
        let (u, s) = f.to_domain(p);
        assert!((f.to_prism(u, s) - p).length() < 1e-14);
    }

    #[test]
    fn clusters_on_a_point_or_a_line_get_well_defined_planes() {
        let reach = 0.03;
        // One sample, or a clump far tighter than the reach: parallel to the base.
        for pts in [
            vec![DVec3::new(0.4, 0.3, 0.5)],
            vec![DVec3::new(0.4, 0.3, 0.5), DVec3::new(0.401, 0.3, 0.5)],
        ] {
            let f = DomainFrame::for_cluster(&pts, Domain::PrincipalAxes, reach);
            assert_eq!(f.axes, [DVec3::X, DVec3::Y, DVec3::Z]);
        }
        // A line: the plane through it and the prism's z, or its x for a line along z.
        for dir in [DVec3::new(1.0, 1.0, 0.3).normalize(), DVec3::Z] {
            let pts: Vec<DVec3> = (0..10)
                .map(|i| DVec3::splat(0.3) + dir * (0.02 * i as f64))
                .collect();
            let f = DomainFrame::for_cluster(&pts, Domain::PrincipalAxes, reach);
            assert!(f.axes[0].dot(dir).abs() > 1.0 - 1e-12);
            let across = if dir == DVec3::Z { DVec3::X } else { DVec3::Z };
            assert!(f.axes[2].dot(across).abs() < 1e-12, "{:?}", f.axes);
            assert!((f.axes[0].cross(f.axes[1]).dot(f.axes[2]) - 1.0).abs() < 1e-12);
        }
        // Spread in two directions: its principal axes, as `new` gives them.
        let plane: Vec<DVec3> = (0..25)
            .map(|k| {
                DVec3::new(
                    0.2 + 0.02 * (k % 5) as f64,
                    0.2 + 0.015 * (k / 5) as f64,
                    0.5,
                )
            })
            .collect();
        let f = DomainFrame::for_cluster(&plane, Domain::PrincipalAxes, reach);
        assert_eq!(f, DomainFrame::new(&plane, Domain::PrincipalAxes));
    }

    #[test]
    fn degenerate_clouds_give_a_frame() {
        for pts in [
            vec![DVec3::splat(0.5)],
            vec![DVec3::ZERO, DVec3::X],
            vec![DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0)],
        ] {
            let f = DomainFrame::new(&pts, Domain::PrincipalAxes);
            for i in 0..3 {
                assert!((f.axes[i].length() - 1.0).abs() < 1e-12);
                assert!(f.axes[i].dot(f.axes[(i + 1) % 3]).abs() < 1e-12);
            }
            assert!(f.axes[0].cross(f.axes[1]).dot(f.axes[2]) > 0.999);
        }
    }
}
