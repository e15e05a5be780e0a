//! `fit-pattern` (DESIGN.md §3): a pattern solid around a cloud of prism points.
//!
//! Method: the principal axis of the points; rings at equal-count slabs along it, each an
//! ellipse from its slab's spread (mean and covariance across the axis) scaled to enclose the
//! requested fraction of the slab; poles on the axis at the ends, with cap rings in the pole
//! planes so the ends are smooth. Then the rings are scaled about their centres until the
//! *surface* encloses the requested fraction of all the points, counted with the exact inside
//! test ([`Surface::contains`]) and found by bisection on the scale.

use glam::{DMat3, DVec2, DVec3};

use super::file::{Coordinates, PatternSpec, DEFAULT_DEGREE};
use super::{check, PatternGeometryError, PatternSolid};
use crate::solid::Surface;

/// Options of [`fit_pattern`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Fraction of the points the surface encloses, in (0, 1]. Default 0.9 (Barnes & Roeder's
    /// 90 % contours).
    pub coverage: f64,
    /// Control rings along the axis, the two poles and the two cap rings beside them
    /// included (so `rings − 4` come from slabs of the data); at least 5. Default 8.
    pub rings: usize,
    /// Control points around each ring. Default 8.
    pub around: usize,
    /// `[around, along]`. Default [3, 3].
    pub degree: [usize; 2],
}

pub const DEFAULT_COVERAGE: f64 = 0.9;
pub const DEFAULT_RINGS: usize = 8;
/// Two poles, two cap rings and one ring from the data.
pub const MIN_RINGS: usize = 5;
pub const DEFAULT_AROUND: usize = 8;
/// Fewer points than this have no meaningful spread.
pub const MIN_POINTS: usize = 4;

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            coverage: DEFAULT_COVERAGE,
            rings: DEFAULT_RINGS,
            around: DEFAULT_AROUND,
            degree: DEFAULT_DEGREE,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("coverage {0} is not a fraction in (0, 1]")]
    Coverage(f64),
    #[error("{rings} rings: degree {degree} along needs {needed} … {MAX_RINGS} (two poles, two cap rings and one from the data)")]
    Rings {
        rings: usize,
        degree: usize,
        needed: usize,
    },
    #[error("{around} points around: degree {degree} needs {needed} … {MAX_AROUND}")]
    Around {
        around: usize,
        degree: usize,
        needed: usize,
    },
    #[error("degree {0:?} is outside 1..=5")]
    Degree([usize; 2]),
    #[error("{0} points are too few to fit a pattern (at least {MIN_POINTS})")]
    TooFewPoints(usize),
    #[error("point {0} is not finite")]
    NonFinite(usize),
    #[error("all {count} points coincide at {at}: they have no axis to fit along")]
    Coincident { count: usize, at: DVec3 },
    #[error("no scale of the rings encloses {wanted} of the points (at most {reached})")]
    Unreachable { wanted: usize, reached: usize },
    /// The loader would refuse the file: the fit is not written.
    #[error(
        "the fitted surface passes through itself near ({:.3}, {:.3}, {:.3}): the points do not \
         lie along one axis closely enough for rings around it",
        at.x, at.y, at.z
    )]
    SelfCrossing { at: DVec3 },
    /// The cause is the source, not repeated in this message.
    #[error("the fitted net is not a solid")]
    Geometry(#[from] PatternGeometryError),
}

/// What the fit achieved.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Points inside the fitted surface (exact inside test).
    pub inside: usize,
    pub total: usize,
    /// The scale applied to the rings about their centres.
    pub scale: f64,
}

impl FitReport {
    pub fn coverage(&self) -> f64 {
        self.inside as f64 / self.total as f64
    }
}

/// Fits a pattern to `points` (prism coordinates); see the module doc for the method.
pub fn fit_pattern(points: &[DVec3], opts: &FitOptions) -> Result<PatternSpec, FitError> {
    fit_pattern_report(points, opts).map(|(spec, _)| spec)
}

/// [`fit_pattern`], with the coverage it achieved.
pub fn fit_pattern_report(
    points: &[DVec3],
    opts: &FitOptions,
) -> Result<(PatternSpec, FitReport), FitError> {
    validate(points, opts)?;
    let shape = Shape::new(points, opts)?;
    let wanted = ((opts.coverage * points.len() as f64).round() as usize).clamp(1, points.len());
    let count = |s: f64| -> Result<usize, FitError> {
        let solid = PatternSolid::new(opts.degree, &shape.rings(s))?;
        Ok(points.iter().filter(|&&p| solid.contains(p)).count())
    };
    // Bracket the scale: `hi` encloses enough points, `lo` too few (unless it is the
    // thinnest the rings go).
    let (mut lo, mut hi) = (1.0, 1.0);
    let mut at_hi = count(hi)?;
    if at_hi >= wanted {
        while lo > shape.thinnest_scale {
            lo = (lo * 0.5).max(shape.thinnest_scale);
            let n = count(lo)?;
            if n < wanted {
                break;
            }
            (hi, at_hi) = (lo, n);
        }
    } else {
        while at_hi < wanted {
            if hi > 1e3 {
                return Err(FitError::Unreachable {
                    wanted,
                    reached: at_hi,
                });
            }
            (lo, hi) = (hi, hi * 2.0);
            at_hi = count(hi)?;
        }
    }
    for _ in 0..30 {
        if at_hi == wanted || hi == lo {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let n = count(mid)?;
        if n >= wanted {
            (hi, at_hi) = (mid, n);
        } else {
            lo = mid;
        }
    }
    let rings = shape.rings(hi);
    if let Some(at) = check::self_crossing(&PatternSolid::new(opts.degree, &rings)?) {
        return Err(FitError::SelfCrossing { at });
    }
    let spec = PatternSpec {
        name: "Fitted pattern".to_string(),
        source: format!(
            "fit-pattern: {} of {} points inside (coverage {:.4}, asked {})",
            at_hi,
            points.len(),
            at_hi as f64 / points.len() as f64,
            opts.coverage
        ),
        color: None,
        density: None,
        degree: opts.degree,
        coordinates: Coordinates::Prism,
        rings: rings
            .iter()
            .map(|r| r.iter().map(|p| p.to_array()).collect())
            .collect(),
    };
    let report = FitReport {
        inside: at_hi,
        total: points.len(),
        scale: hi,
    };
    Ok((spec, report))
}

/// The most rings along and points around a fit takes: 64 × 64 control points is far finer
/// than any trend of analyses, and the fit's time grows with their product (the command line
/// refuses more before any file is read).
pub const MAX_RINGS: usize = 64;
pub const MAX_AROUND: usize = 64;

/// A coverage the fit accepts: a fraction in (0, 1].
pub fn check_coverage(coverage: f64) -> Result<f64, FitError> {
    if coverage > 0.0 && coverage <= 1.0 {
        Ok(coverage)
    } else {
        Err(FitError::Coverage(coverage))
    }
}

/// A ring count the fit of degree `degree` along accepts: enough for the poles, the cap
/// rings and the degree, at most [`MAX_RINGS`].
pub fn check_rings(rings: usize, degree: usize) -> Result<usize, FitError> {
    let needed = MIN_RINGS.max(degree + 1);
    if (needed..=MAX_RINGS).contains(&rings) {
        Ok(rings)
    } else {
        Err(FitError::Rings {
            rings,
            degree,
            needed,
        })
    }
}

/// A count of points around each ring that the fit of degree `degree` around accepts: at
/// least degree + 1 (and 3), at most [`MAX_AROUND`].
pub fn check_around(around: usize, degree: usize) -> Result<usize, FitError> {
    let needed = (degree + 1).max(3);
    if (needed..=MAX_AROUND).contains(&around) {
        Ok(around)
    } else {
        Err(FitError::Around {
            around,
            degree,
            needed,
        })
    }
}

fn validate(points: &[DVec3], opts: &FitOptions) -> Result<(), FitError> {
    check_coverage(opts.coverage)?;
    if !opts.degree.iter().all(|d| (1..=5).contains(d)) {
        return Err(FitError::Degree(opts.degree));
    }
    check_rings(opts.rings, opts.degree[1])?;
    check_around(opts.around, opts.degree[0])?;
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(FitError::NonFinite(i));
    }
    if points.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints(points.len()));
    }
    Ok(())
}

/// One ring before scaling: an ellipse across the axis.
struct Ellipse {
    t: f64,
    centre: DVec2,
    /// Semi-axes as vectors in the (e2, e3) plane.
    axes: [DVec2; 2],
}

/// The unscaled fit: a frame along the principal axis and the ellipses.
struct Shape {
    mean: DVec3,
    frame: [DVec3; 3],
    ellipses: Vec<Ellipse>,
    /// Pole positions along the axis.
    ends: [f64; 2],
    around: usize,
    /// Smallest semi-axis any ring keeps, whatever the scale (prism units).
    floor: f64,
    /// The scale at which every ring is down to `floor`.
    thinnest_scale: f64,
}

impl Shape {
    fn new(points: &[DVec3], opts: &FitOptions) -> Result<Shape, FitError> {
        let n = points.len() as f64;
        let mean = points.iter().copied().sum::<DVec3>() / n;
        let cov = points.iter().fold(DMat3::ZERO, |c, &p| {
            let d = p - mean;
            c + DMat3::from_cols(d * d.x, d * d.y, d * d.z)
        }) * (1.0 / n);
        let spread = (cov.x_axis.x + cov.y_axis.y + cov.z_axis.z).sqrt();
        if spread.is_nan() || spread < 1e-9 {
            return Err(FitError::Coincident {
                count: points.len(),
                at: mean,
            });
        }
        let frame = principal_frame(cov);
        let mut ts: Vec<(f64, DVec2)> = points
            .iter()
            .map(|&p| {
                let d = p - mean;
                (
                    d.dot(frame[0]),
                    DVec2::new(d.dot(frame[1]), d.dot(frame[2])),
                )
            })
            .collect();
        ts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let c = opts.coverage;
        let quantile =
            |q: f64| ts[((q * (ts.len() - 1) as f64).round() as usize).min(ts.len() - 1)].0;
        let (t0, t1) = (quantile((1.0 - c) / 4.0), quantile(1.0 - (1.0 - c) / 4.0));
        let length = (t1 - t0).max(1e-3 * spread);
        let pad = 0.05 * length;
        let ends = [t0 - pad, t1 + pad];
        let floor = (0.01 * length).max(1e-4);
        let inner: Vec<&(f64, DVec2)> = ts
            .iter()
            .filter(|x| x.0 >= ends[0] && x.0 <= ends[1])
            .collect();
        let rings = (opts.rings - 4).min(inner.len()).max(1);
        // Equal-count slabs (rings ≤ inner.len(), so none is empty).
        let ellipses: Vec<Ellipse> = (0..rings)
            .map(|r| {
                let slab = &inner[r * inner.len() / rings..(r + 1) * inner.len() / rings];
                slab_ellipse(slab, c, floor)
            })
            .collect();
        let widest = ellipses
            .iter()
            .map(|e| e.axes[0].length().max(e.axes[1].length()))
            .fold(0.0, f64::max);
        Ok(Shape {
            mean,
            frame,
            ellipses,
            ends,
            around: opts.around,
            floor,
            thinnest_scale: (floor / widest).min(0.5),
        })
    }

    fn point(&self, t: f64, q: DVec2) -> DVec3 {
        self.mean + self.frame[0] * t + self.frame[1] * q.x + self.frame[2] * q.y
    }

    /// The control rings with every ellipse scaled by `s` about its centre (semi-axes kept
    /// at least `floor`): pole, cap ring, the ellipses, cap ring, pole.
    fn rings(&self, s: f64) -> Vec<Vec<DVec3>> {
        let ring = |e: &Ellipse, t: f64, factor: f64| -> Vec<DVec3> {
            let [a, b] = e
                .axes
                .map(|x| x * (s * factor).max(self.floor / x.length().max(1e-300)));
            (0..self.around)
                .map(|i| {
                    let th = std::f64::consts::TAU * i as f64 / self.around as f64;
                    self.point(t, e.centre + a * th.cos() + b * th.sin())
                })
                .collect()
        };
        let (first, last) = (&self.ellipses[0], self.ellipses.last().expect("a ring"));
        let mut out = vec![vec![self.point(self.ends[0], first.centre)]];
        out.push(ring(first, self.ends[0], 0.5));
        out.extend(self.ellipses.iter().map(|e| ring(e, e.t, 1.0)));
        out.push(ring(last, self.ends[1], 0.5));
        out.push(vec![self.point(self.ends[1], last.centre)]);
        out
    }
}

/// The ellipse of a slab: its mean across the axis, principal directions of its covariance,
/// scaled so that the fraction `c` of the slab's points lie within (Mahalanobis quantile).
fn slab_ellipse(slab: &[&(f64, DVec2)], c: f64, floor: f64) -> Ellipse {
    let n = slab.len() as f64;
    let t = slab[slab.len() / 2].0;
    let centre = slab.iter().map(|x| x.1).sum::<DVec2>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for x in slab {
        let d = x.1 - centre;
        (sxx, sxy, syy) = (
            sxx + d.x * d.x / n,
            sxy + d.x * d.y / n,
            syy + d.y * d.y / n,
        );
    }
    // Eigen-decomposition of [[sxx, sxy], [sxy, syy]].
    let half_trace = 0.5 * (sxx + syy);
    let root = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let (l1, l2) = (half_trace + root, (half_trace - root).max(0.0));
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let dirs = [
        DVec2::new(angle.cos(), angle.sin()),
        DVec2::new(-angle.sin(), angle.cos()),
    ];
    let sd = [l1.sqrt().max(floor), l2.sqrt().max(floor)];
    let mut d: Vec<f64> = slab
        .iter()
        .map(|x| {
            let q = x.1 - centre;
            (q.dot(dirs[0]) / sd[0]).hypot(q.dot(dirs[1]) / sd[1])
        })
        .collect();
    d.sort_by(f64::total_cmp);
    let k = ((c * (d.len() - 1) as f64).round() as usize).min(d.len() - 1);
    let radius = d[k].max(1.0);
    Ellipse {
        t,
        centre,
        axes: [dirs[0] * sd[0] * radius, dirs[1] * sd[1] * radius],
    }
}

/// Orthonormal eigenvectors of a symmetric 3×3 matrix by cyclic Jacobi rotations, ordered by
/// decreasing eigenvalue (the first is the principal axis), right-handed.
fn principal_frame(m: DMat3) -> [DVec3; 3] {
    let mut a = m.to_cols_array_2d();
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        if off <= 1e-30 * (a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2)) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Gᵀ A G and V ← V G for the rotation G in the (p, q) plane.
            for row in a.iter_mut().chain(v.iter_mut()) {
                let (xp, xq) = (row[p], row[q]);
                row[p] = c * xp - s * xq;
                row[q] = s * xp + c * xq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
        }
    }
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let col = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]).normalize();
    let e0 = col(order[0]);
    let e1 = col(order[1]);
    [e0, e1, e0.cross(e1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapped_error_is_the_source_and_not_repeated() {
        let inner = PatternGeometryError::PoleNotPoint { ring: 0, points: 2 };
        let e = FitError::from(inner.clone());
        let chain = format!("{:#}", anyhow::Error::from(e));
        assert_eq!(chain, format!("the fitted net is not a solid: {inner}"));
    }

    #[test]
    fn principal_frame_diagonalises() {
        let r = DMat3::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
        let m = r * DMat3::from_diagonal(DVec3::new(2.0, 5.0, 0.5)) * r.transpose();
        let f = principal_frame(m);
        let lambdas = f.map(|e| e.dot(m * e));
        assert!((lambdas[0] - 5.0).abs() < 1e-12 && (lambdas[1] - 2.0).abs() < 1e-12);
        assert!((lambdas[2] - 0.5).abs() < 1e-12);
        for i in 0..3 {
            assert!((m * f[i] - f[i] * lambdas[i]).length() < 1e-12);
        }
        assert!((f[0].cross(f[1]).dot(f[2]) - 1.0).abs() < 1e-12);
    }
}
