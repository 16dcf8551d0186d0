//! Exact solve on the coarsest level: dense Cholesky factorization (faer, sequential),
//! refactored after a change or updated by rank-one updates and downdates
//! ([`DenseCholesky::update_low_rank`], for the small changes of a broken beam; see
//! [`low_rank`](super::low_rank)).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::{MatMut, Par};
use nalgebra_sparse::CsrMatrix;

use super::low_rank::LowRank;
use super::par;
use crate::direct::DEFAULT_MIN_PIVOT_RATIO;
use crate::error::SolverError;

/// Dense `L Lᵀ` of the (masked: identity rows and columns on constrained DOFs) coarsest
/// operator. Factorization costs `n³/3` flops, a solve `2 n²`; solves do not allocate.
#[derive(Debug, Clone)]
pub(crate) struct DenseCholesky {
    n: usize,
    /// Column-major `n × n`; the lower triangle holds `L`.
    l: Vec<f64>,
}

impl DenseCholesky {
    /// Factors `a` (masked by `free` when given).
    pub(crate) fn new(a: &CsrMatrix<f64>, free: Option<&[bool]>) -> Result<Self, SolverError> {
        let mut this = Self {
            n: a.nrows(),
            l: Vec::new(),
        };
        this.refactor(a, free)?;
        Ok(this)
    }

    /// Re-factors after the values of `a` changed (same dimension).
    pub(crate) fn refactor(
        &mut self,
        a: &CsrMatrix<f64>,
        free: Option<&[bool]>,
    ) -> Result<(), SolverError> {
        let n = a.nrows();
        self.n = n;
        self.l.clear();
        self.l.resize(n * n, 0.0);
        let is_free = |i: usize| free.is_none_or(|f| f[i]);
        // Lower triangle, column-major: entry (i, j), i ≥ j, at j n + i; row i of the CSR
        // gives column i of the upper triangle = row i of the lower one by symmetry.
        let (offsets, cols, vals) = a.csr_data();
        let mut diag = vec![0.0; n];
        for i in 0..n {
            if !is_free(i) {
                self.l[i * n + i] = 1.0;
                diag[i] = 1.0;
                continue;
            }
            for p in offsets[i]..offsets[i + 1] {
                let j = cols[p];
                if j <= i && is_free(j) {
                    self.l[j * n + i] = vals[p];
                    if j == i {
                        diag[i] = vals[p];
                    }
                }
            }
        }
        if self.l.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { iterations: 0 });
        }
        if n == 0 {
            return Ok(());
        }
        let req = cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolverError::Factorization {
            reason: "out of memory for the coarse factorization".to_owned(),
        })?;
        let result = cholesky_in_place(
            MatMut::from_column_major_slice_mut(&mut self.l, n, n),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { .. }) = result {
            return Err(SolverError::NotPositiveDefinite {
                dof: None,
                pivot_ratio: None,
            });
        }
        // Reject negligible pivots as the sparse direct solver does.
        for (i, &d) in diag.iter().enumerate() {
            let lii = self.l[i * n + i];
            let ratio = lii * lii / d;
            if !(ratio >= DEFAULT_MIN_PIVOT_RATIO && ratio.is_finite()) {
                return Err(SolverError::NotPositiveDefinite {
                    dof: None,
                    pivot_ratio: Some(ratio),
                });
            }
        }
        Ok(())
    }

    /// Updates the factor of `A` to that of `A + Σ σ_k w_k w_kᵀ` (`change`, over this
    /// level's DOFs; `a` the operator with the change already added, for the pivot check):
    /// rank-one updates first, then the downdates, so that every intermediate matrix lies
    /// above the final one and stays positive definite when it does. A column whose entry
    /// of the vector is zero is left as it is (exactly what the formulas give). Returns
    /// `false` when a pivot would fall below the refactorization's threshold; the factor is
    /// then unusable and the caller refactors (which reports the error, if there is one).
    pub(crate) fn update_low_rank(&mut self, change: &LowRank, a: &CsrMatrix<f64>) -> bool {
        let n = self.n;
        if change.idx.last().is_some_and(|&i| i >= n) || a.nrows() != n {
            return false;
        }
        let Some(&first) = change.idx.first() else {
            return true;
        };
        let mut x = vec![0.0; n];
        for sign in [1.0, -1.0] {
            for k in (0..change.rank()).filter(|&k| change.sign[k] == sign) {
                x[first..].fill(0.0);
                for (&i, &v) in change.idx.iter().zip(change.vector(k)) {
                    x[i] = v;
                }
                if !self.rank_one(&mut x, sign, first) {
                    return false;
                }
            }
        }
        (first..n).all(|i| {
            let lii = self.l[i * n + i];
            let d = par::find(a, i, i).map_or(0.0, |p| a.values()[p]);
            let ratio = lii * lii / d;
            ratio >= DEFAULT_MIN_PIVOT_RATIO && ratio.is_finite()
        })
    }

    /// `L Lᵀ ← L Lᵀ + σ x xᵀ` (`σ = ±1`), `x` zero before `first` (it is overwritten).
    fn rank_one(&mut self, x: &mut [f64], sign: f64, first: usize) -> bool {
        let n = self.n;
        for k in first..n {
            let xk = x[k];
            if xk == 0.0 {
                continue;
            }
            let lkk = self.l[k * n + k];
            let r2 = lkk * lkk + sign * xk * xk;
            if !(r2 > 0.0 && r2.is_finite()) {
                return false;
            }
            let r = r2.sqrt();
            let c = r / lkk;
            let s = sign * (xk / lkk);
            let t = xk / lkk;
            let inv_c = 1.0 / c;
            self.l[k * n + k] = r;
            let col = &mut self.l[k * n + k + 1..(k + 1) * n];
            for (li, xi) in col.iter_mut().zip(&mut x[k + 1..]) {
                let new = (*li + s * *xi) * inv_c;
                *li = new;
                *xi = c * *xi - t * new;
            }
        }
        true
    }

    /// `x ← A⁻¹ x`. Forward substitution by columns (vectorizable updates), backward by
    /// dot products summed in eight fixed interleaved partial sums (so that they vectorize
    /// and do not wait on one accumulator), both in a fixed order.
    pub(crate) fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.n;
        assert_eq!(x.len(), n, "coarse solve: length mismatch");
        // L y = x (column oriented).
        for j in 0..n {
            let col = &self.l[j * n..(j + 1) * n];
            let xj = x[j] / col[j];
            x[j] = xj;
            for (xi, &lij) in x[j + 1..].iter_mut().zip(&col[j + 1..]) {
                *xi -= lij * xj;
            }
        }
        // Lᵀ x = y.
        for j in (0..n).rev() {
            let col = &self.l[j * n..(j + 1) * n];
            let s = x[j] - dot8(&col[j + 1..], &x[j + 1..]);
            x[j] = s / col[j];
        }
    }
}

/// `Σ a_i b_i` with eight interleaved partial sums, combined in a fixed order.
#[inline]
fn dot8(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (ea, eb) in (&mut ca).zip(&mut cb) {
        for k in 0..8 {
            acc[k] += ea[k] * eb[k];
        }
    }
    let mut tail = 0.0;
    for (&ea, &eb) in ca.remainder().iter().zip(cb.remainder()) {
        tail += ea * eb;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

#[cfg(test)]
mod tests {
    use nalgebra_sparse::CooMatrix;

    use super::*;

    fn csr(n: usize, dense: &[f64]) -> CsrMatrix<f64> {
        let mut coo = CooMatrix::new(n, n);
        for i in 0..n {
            for j in 0..n {
                if dense[i * n + j] != 0.0 {
                    coo.push(i, j, dense[i * n + j]);
                }
            }
        }
        CsrMatrix::from(&coo)
    }

    /// A banded SPD matrix (diagonally dominant), dense row-major.
    fn spd(n: usize) -> Vec<f64> {
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in i.saturating_sub(3)..(i + 4).min(n) {
                a[i * n + j] = if i == j {
                    10.0 + i as f64 * 0.1
                } else {
                    -1.0 / (1.0 + (i + j) as f64)
                };
            }
        }
        a
    }

    /// `change` over `dofs` added to `a` (dense, `n × n`) and as entries (both orders).
    fn add_outer(
        a: &mut [f64],
        n: usize,
        dofs: &[usize],
        vectors: &[(f64, Vec<f64>)],
    ) -> Vec<(usize, usize, f64)> {
        let mut entries = Vec::new();
        for (r, &i) in dofs.iter().enumerate() {
            for (c, &j) in dofs.iter().enumerate() {
                let d: f64 = vectors.iter().map(|(s, w)| s * w[r] * w[c]).sum();
                entries.push((i, j, d));
                a[i * n + j] += d;
            }
        }
        entries
    }

    #[test]
    fn low_rank_updates_and_downdates_give_the_factor_of_the_new_matrix() {
        let n = 40;
        let mut a = spd(n);
        let mut chol = DenseCholesky::new(&csr(n, &a), None).expect("spd");
        // a downdate of rank 2 (as a removed beam: stiffness lost), then an update of rank 1
        let dofs: Vec<usize> = (17..24).collect();
        let u: Vec<f64> = (0..7).map(|k| 0.25 + 0.15 * k as f64).collect();
        let v: Vec<f64> = (0..7).map(|k| (k as f64 - 3.0) * 0.2).collect();
        let t: Vec<f64> = (0..7).map(|k| 1.0 / (1.0 + k as f64)).collect();
        let steps = [vec![(-1.0, u), (-1.0, v)], vec![(1.0, t)]];
        for (step, vectors) in steps.iter().enumerate() {
            let entries = add_outer(&mut a, n, &dofs, vectors);
            let change = LowRank::from_entries(&entries, 48).expect("factored");
            assert_eq!(change.rank(), vectors.len());
            let new = csr(n, &a);
            assert!(chol.update_low_rank(&change, &new), "step {step}");
            let fresh = DenseCholesky::new(&new, None).expect("spd");
            // columns before the first changed DOF are untouched, bit for bit
            assert_eq!(chol.l[..17 * n], fresh.l[..17 * n], "step {step}");
            // the lower triangles (faer may leave other numbers above the diagonal)
            let diff = (0..n)
                .flat_map(|c| (c..n).map(move |r| c * n + r))
                .fold(0.0f64, |m, e| m.max((chol.l[e] - fresh.l[e]).abs()));
            assert!(diff < 1e-13, "step {step}: factors differ by {diff:e}");
            let mut x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let mut y = x.clone();
            chol.solve_in_place(&mut x);
            fresh.solve_in_place(&mut y);
            for (p, q) in x.iter().zip(&y) {
                assert!((p - q).abs() <= 1e-13 * q.abs().max(1.0), "step {step}");
            }
        }
    }

    #[test]
    fn a_downdate_that_loses_definiteness_is_refused() {
        let n = 6;
        let a = spd(n);
        let mut chol = DenseCholesky::new(&csr(n, &a), None).expect("spd");
        // −20 e₂ e₂ᵀ: the new diagonal entry is negative
        let change = LowRank::from_entries(&[(2, 2, -20.0)], 48).expect("factored");
        let mut b = a.clone();
        b[2 * n + 2] -= 20.0;
        assert!(!chol.update_low_rank(&change, &csr(n, &b)));
    }
}
