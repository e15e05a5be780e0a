//! Regularized least squares for spline coefficients: sparse weighted rows, their normal
//! equations AᵀWA x = AᵀWb (a sparse SPD system) and a sparse Cholesky factorization on a
//! nested-dissection ordering.
//!
//! Direct rather than iterative: DMS bases are far from orthogonal and conjugate gradients
//! (even with IC(0)) needed thousands of iterations. Hand-written rather than taken from a
//! crate: the systems have a few thousand unknowns, this is a few hundred lines, it is
//! deterministic, and it keeps a heavy linear-algebra dependency (and its build time) out.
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
        // Rows in chunks: small systems would drown in scheduling overhead.
        y.par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, yi)| {
                let (c, v) = self.row(i);
                *yi = c.iter().zip(v).map(|(&j, &a)| a * x[j as usize]).sum();
            });
    }
}

/// An SPD matrix factored as P A Pᵀ = L Lᵀ (sparse Cholesky on a nested-dissection ordering),
/// ready for many right-hand sides.
///
/// The ordering bisects the unknowns by their `positions` (where each unknown lives in the
/// plane) and numbers each separator after the two halves, which keeps the fill of a
/// planar coupling graph near O(n log n).
#[derive(Debug, Clone)]
pub struct SpdSolver {
    /// perm[k] = the unknown eliminated k-th.
    perm: Vec<u32>,
    /// Columns of L in the permuted numbering: (row, value), diagonal first.
    columns: Vec<Vec<(u32, f64)>>,
}

/// A pivot that was not positive: the matrix is not positive definite (to rounding).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the normal matrix is not positive definite (pivot {pivot:e} at unknown {unknown})")]
pub struct NotPositiveDefinite {
    pub unknown: usize,
    pub pivot: f64,
}

impl SpdSolver {
    /// Factors `a` (symmetric positive definite, full storage); `positions` has one planar
    /// point per unknown.
    pub fn new(a: &SparseMatrix, positions: &[[f64; 2]]) -> Result<SpdSolver, NotPositiveDefinite> {
        let n = a.n;
        let perm = nested_dissection(a, positions);
        let mut inverse = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            inverse[p as usize] = k as u32;
        }
        // Upper triangle of the permuted matrix by columns: entries (i, k) with i ≤ k.
        let mut upper: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for (k, col) in upper.iter_mut().enumerate() {
            let (c, v) = a.row(perm[k] as usize);
            for (&j, &x) in c.iter().zip(v) {
                let i = inverse[j as usize];
                if i as usize <= k {
                    col.push((i, x));
                }
            }
        }
        let parent = elimination_tree(&upper);
        let mut columns: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        let mut x = vec![0.0; n];
        let mut mark = vec![usize::MAX; n];
        let mut stack = Vec::new();
        let mut pattern = Vec::new();
        for k in 0..n {
            // Row k of L: the nodes reached from A(:,k) up the elimination tree.
            pattern.clear();
            mark[k] = k;
            let mut diag = 0.0;
            for &(i, v) in &upper[k] {
                let i = i as usize;
                if i == k {
                    diag += v;
                    continue;
                }
                x[i] += v;
                let mut j = i;
                while mark[j] != k {
                    stack.push(j);
                    mark[j] = k;
                    j = parent[j];
                }
                while let Some(j) = stack.pop() {
                    pattern.push(j);
                }
            }
            // Topological order: ancestors after descendants.
            pattern.sort_unstable();
            for &i in &pattern {
                let col = &columns[i];
                let lki = x[i] / col[0].1;
                x[i] = 0.0;
                for &(r, l) in &col[1..] {
                    x[r as usize] -= l * lki;
                }
                diag -= lki * lki;
                columns[i].push((k as u32, lki));
            }
            if diag.is_nan() || diag <= 0.0 {
                return Err(NotPositiveDefinite {
                    unknown: perm[k] as usize,
                    pivot: diag,
                });
            }
            columns[k].push((k as u32, diag.sqrt()));
        }
        Ok(SpdSolver { perm, columns })
    }

    /// Non-zeros of the factor L.
    pub fn factor_nonzeros(&self) -> usize {
        self.columns.iter().map(Vec::len).sum()
    }

    /// x = A⁻¹ b.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.perm.len();
        let mut y: Vec<f64> = self.perm.iter().map(|&p| b[p as usize]).collect();
        for j in 0..n {
            let col = &self.columns[j];
            y[j] /= col[0].1;
            let yj = y[j];
            for &(r, l) in &col[1..] {
                y[r as usize] -= l * yj;
            }
        }
        for j in (0..n).rev() {
            let col = &self.columns[j];
            let s: f64 = col[1..].iter().map(|&(r, l)| l * y[r as usize]).sum();
            y[j] = (y[j] - s) / col[0].1;
        }
        let mut x = vec![0.0; n];
        for (k, &p) in self.perm.iter().enumerate() {
            x[p as usize] = y[k];
        }
        x
    }
}

/// Parent of each node in the elimination tree of the matrix whose upper triangle is given
/// by columns (usize::MAX for a root).
fn elimination_tree(upper: &[Vec<(u32, f64)>]) -> Vec<usize> {
    let n = upper.len();
    let mut parent = vec![usize::MAX; n];
    let mut ancestor = vec![usize::MAX; n];
    for (k, col) in upper.iter().enumerate() {
        for &(i, _) in col {
            let mut i = i as usize;
            while i != usize::MAX && i < k {
                let next = ancestor[i];
                ancestor[i] = k;
                if next == usize::MAX {
                    parent[i] = k;
                }
                i = next;
            }
        }
    }
    parent
}

/// Nested dissection by coordinate bisection: split at the median of the longer extent, take
/// as separator the left-half unknowns coupled to the right half, order left, right,
/// separator.
fn nested_dissection(a: &SparseMatrix, positions: &[[f64; 2]]) -> Vec<u32> {
    let n = a.n;
    let mut order = Vec::with_capacity(n);
    let mut owner = vec![u32::MAX; n];
    let mut next_id = 0u32;
    // Explicit stack of (ids, emit-only) tasks to keep recursion depth bounded.
    enum Task {
        Split(Vec<u32>),
        Emit(Vec<u32>),
    }
    let mut tasks = vec![Task::Split((0..n as u32).collect())];
    while let Some(task) = tasks.pop() {
        let mut ids = match task {
            Task::Emit(ids) => {
                order.extend(ids);
                continue;
            }
            Task::Split(ids) => ids,
        };
        if ids.len() <= 32 {
            order.extend(ids);
            continue;
        }
        let extent = |k: usize| {
            let (lo, hi) = ids
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &i| {
                    let x = positions[i as usize][k];
                    (a.min(x), b.max(x))
                });
            hi - lo
        };
        let axis = if extent(0) >= extent(1) { 0 } else { 1 };
        ids.sort_by(|&p, &q| {
            positions[p as usize][axis]
                .total_cmp(&positions[q as usize][axis])
                .then(p.cmp(&q))
        });
        let right = ids.split_off(ids.len() / 2);
        let id = next_id;
        next_id += 1;
        for &r in &right {
            owner[r as usize] = id;
        }
        let (separator, left): (Vec<u32>, Vec<u32>) = ids
            .into_iter()
            .partition(|&i| a.row(i as usize).0.iter().any(|&j| owner[j as usize] == id));
        // Popped in reverse: left first, then right, then the separator.
        tasks.push(Task::Emit(separator));
        tasks.push(Task::Split(right));
        tasks.push(Task::Split(left));
    }
    order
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
        let solver = SpdSolver::new(&ls.normal_matrix(), &[[0.0, 0.0], [1.0, 0.0]]).unwrap();
        let x = solver.solve(&ls.normal_rhs(&targets));
        assert!((x[0] - 1.0).abs() < 1e-10 && (x[1] - 2.0).abs() < 1e-10);
    }

    #[test]
    fn solves_a_laplacian() {
        // 1-D Laplacian plus identity: tridiagonal SPD, large enough to be dissected.
        let n = 500;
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
        let positions: Vec<[f64; 2]> = (0..n).map(|i| [i as f64, 0.0]).collect();
        let solver = SpdSolver::new(&a, &positions).unwrap();
        // Dissection of a path keeps the fill small.
        assert!(
            solver.factor_nonzeros() < 4 * n,
            "{}",
            solver.factor_nonzeros()
        );
        for (x, t) in solver.solve(&b).iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-12);
        }
        let not_spd =
            SparseMatrix::from_rows(2, vec![vec![(0, 1.0), (1, 2.0)], vec![(0, 2.0), (1, 1.0)]]);
        assert!(SpdSolver::new(&not_spd, &[[0.0, 0.0], [1.0, 0.0]]).is_err());
    }
}
