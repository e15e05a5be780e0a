//! One-dimensional B-spline bases (Piegl & Tiller, *The NURBS Book*, §2): knot vectors, span
//! search, basis functions and their derivatives, for degrees 1 to [`MAX_DEGREE`].
//!
//! Two kinds of knot vector, both uniform over the parameter domain [0, 1]:
//! - **clamped**: p+1 knots at each end, so the curve starts at the first control point and ends
//!   at the last (used along a pattern, v);
//! - **periodic**: uniform knots and p control points wrapped around, so the curve closes with
//!   C^(p−1) continuity (used around a pattern, u). Parameters are taken modulo 1.
//!
//! A [`Basis`] hides the wrapping: [`Basis::eval`] returns the index of the first non-zero
//! function in the *caller's* control numbering (0..count) and the p+1 values that start there;
//! index `first + r` is to be read modulo `count`.

/// The highest degree supported (fixed-size arrays hold p+1 ≤ 6 values).
pub const MAX_DEGREE: usize = 5;
/// The highest derivative order [`Basis::eval`] computes.
pub const MAX_DERIVATIVE: usize = 2;

/// How the ends of the parameter domain are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KnotKind {
    /// End knots of multiplicity p+1: interpolates the end control points.
    Clamped,
    /// Uniform knots with p wrapped control points: a closed, smooth curve.
    Periodic,
}

/// Why a basis cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BasisError {
    #[error("degree {0} is outside 1..={MAX_DEGREE}")]
    Degree(usize),
    #[error("{count} control points are too few for a {kind} basis of degree {degree} (at least {needed})")]
    TooFewControlPoints {
        count: usize,
        degree: usize,
        needed: usize,
        kind: &'static str,
    },
}

/// The non-zero basis functions (and derivatives) at one parameter.
///
/// `values[k][r]` is the k-th derivative of the function of control index `first + r`
/// (modulo the control count for a periodic basis), for r in 0..=degree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasisValues {
    pub first: usize,
    pub values: [[f64; MAX_DEGREE + 1]; MAX_DERIVATIVE + 1],
}

/// A uniform B-spline basis over [0, 1] for `count` control points.
///
/// # Guarantees
/// - `1 <= degree <= MAX_DEGREE`;
/// - clamped: `count >= degree + 1`; periodic: `count >= degree + 1` distinct control points;
/// - the values at any parameter are non-negative and sum to one (partition of unity).
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    degree: usize,
    count: usize,
    kind: KnotKind,
    /// The full knot vector: `count + degree + 1` knots for clamped, `count + 2·degree + 1`
    /// for periodic (over the extended, wrapped control polygon).
    knots: Vec<f64>,
}

impl Basis {
    pub fn new(kind: KnotKind, degree: usize, count: usize) -> Result<Basis, BasisError> {
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(BasisError::Degree(degree));
        }
        let needed = degree + 1;
        if count < needed {
            return Err(BasisError::TooFewControlPoints {
                count,
                degree,
                needed,
                kind: match kind {
                    KnotKind::Clamped => "clamped",
                    KnotKind::Periodic => "periodic",
                },
            });
        }
        let knots = match kind {
            KnotKind::Clamped => clamped_knots(degree, count),
            KnotKind::Periodic => periodic_knots(degree, count),
        };
        Ok(Basis {
            degree,
            count,
            kind,
            knots,
        })
    }

    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of (distinct) control points.
    pub fn count(&self) -> usize {
        self.count
    }

    pub fn kind(&self) -> KnotKind {
        self.kind
    }

    /// Number of basis functions over the knot vector (with wrapped ones for periodic).
    fn extended_count(&self) -> usize {
        match self.kind {
            KnotKind::Clamped => self.count,
            KnotKind::Periodic => self.count + self.degree,
        }
    }

    /// The parameter mapped into the domain: wrapped modulo 1 (periodic) or clamped to [0, 1].
    pub fn normalize(&self, t: f64) -> f64 {
        match self.kind {
            KnotKind::Clamped => t.clamp(0.0, 1.0),
            KnotKind::Periodic => {
                let w = t.rem_euclid(1.0);
                // rem_euclid can return 1.0 for tiny negative inputs.
                if w >= 1.0 {
                    0.0
                } else {
                    w
                }
            }
        }
    }

    /// Values and derivatives up to order `ders` (≤ [`MAX_DERIVATIVE`]) at parameter `t`.
    /// Derivatives are with respect to `t` over the domain [0, 1].
    pub fn eval(&self, t: f64, ders: usize) -> BasisValues {
        let t = self.normalize(t);
        let span = find_span(&self.knots, self.degree, self.extended_count(), t);
        let values = ders_basis_funs(span, t, self.degree, ders.min(MAX_DERIVATIVE), &self.knots);
        BasisValues {
            first: (span - self.degree) % self.count,
            values,
        }
    }

    /// Basis values at each parameter of `ts`: the row (or column) half of a grid evaluation.
    pub fn table(&self, ts: &[f64], ders: usize) -> Vec<BasisValues> {
        ts.iter().map(|&t| self.eval(t, ders)).collect()
    }
}

/// Clamped uniform knots: p+1 zeros, `count − p − 1` interior knots at i/(count − p), p+1 ones.
pub fn clamped_knots(degree: usize, count: usize) -> Vec<f64> {
    let segments = count - degree;
    let mut knots = vec![0.0; degree + 1];
    knots.extend((1..segments).map(|i| i as f64 / segments as f64));
    knots.extend(std::iter::repeat_n(1.0, degree + 1));
    knots
}

/// Periodic uniform knots over `count + degree` wrapped control points: knot k at
/// (k − p)/count, so the domain `[knots[p], knots[count + p]]` is [0, 1].
pub fn periodic_knots(degree: usize, count: usize) -> Vec<f64> {
    (0..count + 2 * degree + 1)
        .map(|k| (k as f64 - degree as f64) / count as f64)
        .collect()
}

/// The knot span index i with `knots[i] ≤ t < knots[i+1]`, for `n_basis` functions of degree p
/// (Piegl & Tiller A2.1). At the end of the domain the last non-empty span is returned.
pub fn find_span(knots: &[f64], degree: usize, n_basis: usize, t: f64) -> usize {
    let n = n_basis - 1;
    if t >= knots[n + 1] {
        return n;
    }
    if t <= knots[degree] {
        return degree;
    }
    let (mut low, mut high) = (degree, n + 1);
    let mut mid = (low + high) / 2;
    while t < knots[mid] || t >= knots[mid + 1] {
        if t < knots[mid] {
            high = mid;
        } else {
            low = mid;
        }
        mid = (low + high) / 2;
    }
    mid
}

/// The p+1 non-zero basis functions N_{span−p..=span, p}(t) (Piegl & Tiller A2.2).
pub fn basis_funs(span: usize, t: f64, degree: usize, knots: &[f64]) -> [f64; MAX_DEGREE + 1] {
    let mut n = [0.0; MAX_DEGREE + 1];
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    n[0] = 1.0;
    for j in 1..=degree {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

/// The non-zero basis functions and their derivatives up to order `ders`
/// (Piegl & Tiller A2.3): `result[k][r]` is the k-th derivative of N_{span−p+r, p} at t.
pub fn ders_basis_funs(
    span: usize,
    t: f64,
    degree: usize,
    ders: usize,
    knots: &[f64],
) -> [[f64; MAX_DEGREE + 1]; MAX_DERIVATIVE + 1] {
    const W: usize = MAX_DEGREE + 1;
    let p = degree;
    let mut ndu = [[0.0; W]; W];
    let mut left = [0.0; W];
    let mut right = [0.0; W];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            // Lower triangle: knot differences; upper: basis functions.
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut out = [[0.0; W]; MAX_DERIVATIVE + 1];
    for j in 0..=p {
        out[0][j] = ndu[j][p];
    }
    let ders = ders.min(p).min(MAX_DERIVATIVE);
    let mut a = [[0.0; W]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = 1.0;
        for k in 1..=ders {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            out[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut factor = p as f64;
    for (k, row) in out.iter_mut().enumerate().take(ders + 1).skip(1) {
        for v in row.iter_mut().take(p + 1) {
            *v *= factor;
        }
        factor *= (p - k) as f64;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> impl Iterator<Item = f64> {
        (0..=1000)
            .map(|i| i as f64 / 1000.0)
            .chain([1e-300, 0.5 - 1e-17, 1.0 - 1e-16])
    }

    #[test]
    fn partition_of_unity() {
        for kind in [KnotKind::Clamped, KnotKind::Periodic] {
            for p in 1..=MAX_DEGREE {
                for count in [p + 1, p + 2, 7, 13] {
                    let b = Basis::new(kind, p, count).unwrap();
                    for t in params() {
                        let v = b.eval(t, 2);
                        let sum: f64 = v.values[0][..=p].iter().sum();
                        assert!((sum - 1.0).abs() < 1e-14, "{kind:?} p={p} n={count} t={t}");
                        assert!(v.values[0][..=p].iter().all(|&x| x >= -1e-15));
                        let d1: f64 = v.values[1][..=p].iter().sum();
                        assert!(d1.abs() < 1e-10, "derivatives sum to zero");
                        assert!(v.first < count);
                    }
                }
            }
        }
    }

    #[test]
    fn derivatives_match_differences() {
        for kind in [KnotKind::Clamped, KnotKind::Periodic] {
            for p in 1..=MAX_DEGREE {
                let b = Basis::new(kind, p, 9).unwrap();
                // Away from knots (multiples of 1/9 or 1/(9-p)), where N is smooth.
                for t in [0.123, 0.377, 0.61, 0.93] {
                    let h = 1e-6;
                    let c = b.eval(t, 2);
                    let (lo, hi) = (b.eval(t - h, 0), b.eval(t + h, 0));
                    assert_eq!((lo.first, hi.first), (c.first, c.first));
                    for r in 0..=p {
                        let fd = (hi.values[0][r] - lo.values[0][r]) / (2.0 * h);
                        assert!((fd - c.values[1][r]).abs() < 1e-6, "{kind:?} p={p} t={t}");
                        if p >= 2 {
                            let fd2 = (hi.values[0][r] - 2.0 * c.values[0][r] + lo.values[0][r])
                                / (h * h);
                            assert!((fd2 - c.values[2][r]).abs() < 1e-2 * (1.0 + fd2.abs()));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn periodic_wraps() {
        let b = Basis::new(KnotKind::Periodic, 3, 8).unwrap();
        let a = b.eval(0.25, 1);
        let c = b.eval(1.25, 1);
        let d = b.eval(-0.75, 1);
        assert_eq!(a, c);
        assert_eq!(a, d);
        assert_eq!(b.normalize(-1e-20), 0.0);
    }

    #[test]
    fn clamped_ends_interpolate() {
        for p in 1..=MAX_DEGREE {
            let b = Basis::new(KnotKind::Clamped, p, p + 3).unwrap();
            let s = b.eval(0.0, 0);
            assert_eq!((s.first, s.values[0][0]), (0, 1.0));
            let e = b.eval(1.0, 0);
            assert_eq!(e.first + p, p + 2);
            assert_eq!(e.values[0][p], 1.0);
        }
    }

    #[test]
    fn bad_degrees_and_counts() {
        assert_eq!(
            Basis::new(KnotKind::Clamped, 0, 4),
            Err(BasisError::Degree(0))
        );
        assert_eq!(
            Basis::new(KnotKind::Clamped, 6, 10),
            Err(BasisError::Degree(6))
        );
        assert!(matches!(
            Basis::new(KnotKind::Periodic, 3, 3),
            Err(BasisError::TooFewControlPoints { needed: 4, .. })
        ));
    }
}
