//! Regularized least squares for spline coefficients: sparse weighted rows, their normal
//! equations AᵀWA x = AᵀWb (a sparse SPD system) and a conjugate-gradient solver
//! preconditioned by an incomplete Cholesky factor (IC(0), shifted when it breaks down).
//!
//! Hand-written rather than taken from a crate: the systems here have a few thousand unknowns
//! and tens of non-zeros per row, where this is a few hundred lines, deterministic, and keeps
//! a heavy linear-algebra dependency (and its build time) out of the project.
//!
//! Determinism: every sum runs in a fixed order; parallel loops only split independent rows.

use rayon::prelude::*;

/// Weighted sparse rows of a least-squares problem ‖W^½(Ax − b)‖²; targets are given when
/// solving, so one matrix serves many right-hand sides.
#[derive(Debug, Clone, Default)]
pub struct LeastSquares {
    unknowns: usize,
    starts: Vec<usize>,
    columns: Vec<u32>,
    values: Vec<f64>,
    weights: Vec<f64>,
}

impl LeastSquares {
    pub fn new(unknowns: usize) -> Self {
        LeastSquares {
            unknowns,
            starts: vec![0],
            ..Default::default()
        }
    }

    pub fn unknowns(&self) -> usize {
        self.unknowns
    }

    pub fn rows(&self) -> usize {
        self.weights.len()
    }

    /// Adds the row Σ aⱼ xⱼ ≈ target with `weight` ≥ 0 (column indices < unknowns; a column
    /// may repeat, its entries add). Returns the row's index.
    pub fn add_row(&mut self, entries: impl IntoIterator<Item = (u32, f64)>, weight: f64) -> usize {
        for (c, v) in entries {
            debug_assert!((c as usize) < self.unknowns);
            self.columns.push(c);
            self.values.push(v);
        }
        self.starts.push(self.columns.len());
        self.weights.push(weight);
        self.weights.len() - 1
    }

    fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.starts[r]..self.starts[r + 1];
        self.columns[range.clone()]
            .iter()
            .zip(&self.values[range])
            .map(|(&c, &v)| (c as usize, v))
    }

    /// Σⱼ aᵣⱼ xⱼ for row r.
    pub fn row_dot(&self, r: usize, x: &[f64]) -> f64 {
        self.row(r).map(|(c, v)| v * x[c]).sum()
    }

    /// AᵀWA in compressed rows (symmetric, both triangles stored, columns sorted).
    pub fn normal_matrix(&self) -> SparseMatrix {
        let n = self.unknowns;
        // Rows touching each column (the transpose's pattern), in row order.
        let mut by_column: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for r in 0..self.rows() {
            for (c, v) in self.row(r) {
                by_column[c].push((r as u32, v));
            }
        }
        let rows: Vec<Vec<(u32, f64)>> = (0..n)
            .into_par_iter()
            .map_init(
                || (vec![0.0; n], vec![false; n], Vec::new()),
                |(acc, used, touched), k| {
                    for &(r, a) in &by_column[k] {
                        let w = self.weights[r as usize] * a;
                        for (j, v) in self.row(r as usize) {
                            if !used[j] {
                                used[j] = true;
                                touched.push(j);
                            }
                            acc[j] += w * v;
                        }
                    }
                    touched.sort_unstable();
                    let row: Vec<(u32, f64)> = touched
                        .iter()
                        .map(|&j| {
                            let v = acc[j];
                            acc[j] = 0.0;
                            used[j] = false;
                            (j as u32, v)
                        })
                        .collect();
                    touched.clear();
                    row
                },
            )
            .collect();
        SparseMatrix::from_rows(n, rows)
    }

    /// AᵀWb for the given per-row targets.
    pub fn normal_rhs(&self, targets: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; self.unknowns];
        for (r, &t) in targets.iter().enumerate().take(self.rows()) {
            let wt = self.weights[r] * t;
            for (c, v) in self.row(r) {
                b[c] += wt * v;
            }
        }
        b
    }
}

/// A square sparse matrix in compressed rows with sorted column indices.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseMatrix {
    n: usize,
    starts: Vec<usize>,
    columns: Vec<u32>,
    values: Vec<f64>,
}

impl SparseMatrix {
    /// From per-row lists of (column, value) with sorted, distinct columns.
    pub fn from_rows(n: usize, rows: Vec<Vec<(u32, f64)>>) -> Self {
        let mut m = SparseMatrix {
            n,
            starts: vec![0],
            columns: vec![],
            values: vec![],
        };
        for row in rows {
            for (c, v) in row {
                m.columns.push(c);
                m.values.push(v);
            }
            m.starts.push(m.columns.len());
        }
        m
    }

    pub fn size(&self) -> usize {
        self.n
    }

    pub fn nonzeros(&self) -> usize {
        self.values.len()
    }

    fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let r = self.starts[i]..self.starts[i + 1];
        (&self.columns[r.clone()], &self.values[r])
    }

    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let (c, v) = self.row(i);
                c.binary_search(&(i as u32)).map(|k| v[k]).unwrap_or(0.0)
            })
            .collect()
    }

    /// Adds `d[i]` to each diagonal entry (inserting missing ones).
    pub fn add_diagonal(&mut self, d: &[f64]) {
        let rows = (0..self.n)
            .map(|i| {
                let (c, v) = self.row(i);
                let mut row: Vec<(u32, f64)> = c.iter().copied().zip(v.iter().copied()).collect();
                match c.binary_search(&(i as u32)) {
                    Ok(k) => row[k].1 += d[i],
                    Err(k) => row.insert(k, (i as u32, d[i])),
                }
                row
            })
            .collect();
        *self = SparseMatrix::from_rows(self.n, rows);
    }

    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().enumerate().for_each(|(i, yi)| {
            let (c, v) = self.row(i);
            *yi = c.iter().zip(v).map(|(&j, &a)| a * x[j as usize]).sum();
        });
    }
}

/// The outcome of a conjugate-gradient solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub x: Vec<f64>,
    pub iterations: usize,
    /// ‖b − Ax‖ / ‖b‖ at the end.
    pub relative_residual: f64,
}

/// An SPD matrix with its IC(0) preconditioner, ready for many right-hand sides.
#[derive(Debug, Clone)]
pub struct SpdSolver {
    a: SparseMatrix,
    /// Lower factor rows (pattern of A's lower triangle), diagonal last in each row.
    l: SparseMatrix,
    /// The diagonal shift that made IC(0) succeed (0 when none was needed).
    pub shift: f64,
}

impl SpdSolver {
    /// Factors `a` (symmetric positive definite, full storage).
    pub fn new(a: SparseMatrix) -> SpdSolver {
        let diag = a.diagonal();
        let mut shift = 0.0;
        loop {
            if let Some(l) = incomplete_cholesky(&a, &diag, shift) {
                return SpdSolver { a, l, shift };
            }
            shift = if shift == 0.0 { 1e-4 } else { shift * 10.0 };
        }
    }

    pub fn matrix(&self) -> &SparseMatrix {
        &self.a
    }

    /// Solves A x = b to ‖b − Ax‖ ≤ `tolerance`·‖b‖, starting from `start` (or zero).
    pub fn solve(&self, b: &[f64], start: Option<&[f64]>, tolerance: f64) -> Solution {
        let n = self.a.n;
        let mut x = start.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
        let norm_b = dot(b, b).sqrt();
        if norm_b == 0.0 {
            return Solution {
                x: vec![0.0; n],
                iterations: 0,
                relative_residual: 0.0,
            };
        }
        let mut ax = vec![0.0; n];
        self.a.mul(&x, &mut ax);
        let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
        let mut z = vec![0.0; n];
        self.precondition(&r, &mut z);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        let mut q = vec![0.0; n];
        let max_iterations = 20 * n + 100;
        let mut iterations = 0;
        while dot(&r, &r).sqrt() > tolerance * norm_b && iterations < max_iterations {
            self.a.mul(&p, &mut q);
            let pq = dot(&p, &q);
            if !(pq > 0.0) {
                break;
            }
            let alpha = rz / pq;
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * q[i];
            }
            self.precondition(&r, &mut z);
            let rz_next = dot(&r, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
            iterations += 1;
        }
        Solution {
            relative_residual: dot(&r, &r).sqrt() / norm_b,
            x,
            iterations,
        }
    }

    /// z = (L Lᵀ)⁻¹ r.
    fn precondition(&self, r: &[f64], z: &mut [f64]) {
        let n = self.l.n;
        for i in 0..n {
            let (c, v) = self.l.row(i);
            let k = c.len() - 1;
            let s: f64 = c[..k]
                .iter()
                .zip(&v[..k])
                .map(|(&j, &a)| a * z[j as usize])
                .sum();
            z[i] = (r[i] - s) / v[k];
        }
        for i in (0..n).rev() {
            let (c, v) = self.l.row(i);
            let k = c.len() - 1;
            z[i] /= v[k];
            let zi = z[i];
            for (&j, &a) in c[..k].iter().zip(&v[..k]) {
                z[j as usize] -= a * zi;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// IC(0) of A + shift·diag(A): L with the pattern of A's lower triangle, or `None` when a
/// pivot is not positive.
fn incomplete_cholesky(a: &SparseMatrix, diag: &[f64], shift: f64) -> Option<SparseMatrix> {
    let n = a.n;
    let mut rows: Vec<Vec<(u32, f64)>> = Vec::with_capacity(n);
    for i in 0..n {
        let (c, v) = a.row(i);
        let mut row: Vec<(u32, f64)> = c
            .iter()
            .zip(v)
            .filter(|(&j, _)| (j as usize) <= i)
            .map(|(&j, &x)| (j, x))
            .collect();
        if row.last().map(|e| e.0 as usize) != Some(i) {
            row.push((i as u32, 0.0));
        }
        let k_diag = row.len() - 1;
        row[k_diag].1 += shift * diag[i];
        for k in 0..k_diag {
            let j = row[k].0 as usize;
            let lj = &rows[j];
            // Σ over common columns m < j of L_im L_jm (both rows sorted).
            let (mut p, mut q, mut s) = (0, 0, 0.0);
            while p < k && q + 1 < lj.len() {
                match row[p].0.cmp(&lj[q].0) {
                    std::cmp::Ordering::Less => p += 1,
                    std::cmp::Ordering::Greater => q += 1,
                    std::cmp::Ordering::Equal => {
                        s += row[p].1 * lj[q].1;
                        p += 1;
                        q += 1;
                    }
                }
            }
            row[k].1 = (row[k].1 - s) / lj[lj.len() - 1].1;
        }
        let s: f64 = row[..k_diag].iter().map(|e| e.1 * e.1).sum();
        let pivot = row[k_diag].1 - s;
        if !(pivot > 1e-14 * diag[i].abs().max(f64::MIN_POSITIVE)) {
            return None;
        }
        row[k_diag].1 = pivot.sqrt();
        rows.push(row);
    }
    Some(SparseMatrix::from_rows(n, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_line_by_least_squares() {
        // x0 + x1·t ≈ 1 + 2t at t = 0..9.
        let mut ls = LeastSquares::new(2);
        let mut targets = vec![];
        for t in 0..10 {
            ls.add_row([(0, 1.0), (1, t as f64)], 1.0);
            targets.push(1.0 + 2.0 * t as f64);
        }
        let solver = SpdSolver::new(ls.normal_matrix());
        let sol = solver.solve(&ls.normal_rhs(&targets), None, 1e-14);
        assert!((sol.x[0] - 1.0).abs() < 1e-10 && (sol.x[1] - 2.0).abs() < 1e-10);
    }

    #[test]
    fn solves_a_laplacian() {
        // 1-D Laplacian plus identity: tridiagonal SPD, IC(0) is exact there.
        let n = 50;
        let rows = (0..n)
            .map(|i| {
                let mut r = vec![];
                if i > 0 {
                    r.push((i as u32 - 1, -1.0));
                }
                r.push((i as u32, 3.0));
                if i + 1 < n {
                    r.push((i as u32 + 1, -1.0));
                }
                r
            })
            .collect();
        let a = SparseMatrix::from_rows(n, rows);
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut b = vec![0.0; n];
        a.mul(&x_true, &mut b);
        let sol = SpdSolver::new(a).solve(&b, None, 1e-13);
        assert!(sol.iterations <= 2, "{}", sol.iterations);
        for (x, t) in sol.x.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-10);
        }
    }
}
