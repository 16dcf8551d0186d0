//! Exact solve on the coarsest level: dense Cholesky factorization (faer, sequential).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::{MatMut, Par};
use nalgebra_sparse::CsrMatrix;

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
