//! Exact reference solves by sparse Cholesky factorization (faer).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use nalgebra_sparse::CsrMatrix;

use crate::error::SolverError;

/// Smallest accepted ratio `L_kk² / A_kk` between a Cholesky pivot and the matrix diagonal
/// entry it came from.
///
/// The ratio is bounded below by `1 / cond(A)`, so a smaller one means the matrix is
/// singular to working precision (a floating cluster, an unconstrained rigid-body mode):
/// `cond(A) > 10¹²` leaves no meaningful digits at the tolerances used here.
pub const DEFAULT_MIN_PIVOT_RATIO: f64 = 1e-12;

/// Sparse Cholesky factorization `A = L Lᵀ` (fill-reducing AMD ordering), for small systems
/// and as the exact reference for conjugate gradients.
///
/// Only the upper triangle (`column ≥ row`) of the CSR matrix is read: the matrix is assumed
/// symmetric. With a mask `free`, the factored matrix is the masked one (identity rows and
/// columns on the constrained DOFs, as [`Masked`](crate::Masked)), built by filtering the
/// CSR entries; the full matrix is never modified.
///
/// Factorization and solves run sequentially (faer's `Par::Seq`), so results are
/// deterministic.
///
/// ```
/// use nalgebra_sparse::{CooMatrix, CsrMatrix};
/// use solver::DirectSolver;
///
/// let mut coo = CooMatrix::new(2, 2);
/// for (i, j, v) in [(0, 0, 2.0), (0, 1, -1.0), (1, 0, -1.0), (1, 1, 2.0)] {
///     coo.push(i, j, v);
/// }
/// let a = CsrMatrix::from(&coo);
/// let direct = DirectSolver::factorize(&a, None)?;
/// let mut x = [0.0; 2];
/// direct.solve(&[1.0, 1.0], &mut x)?;
/// assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14);
/// # Ok::<(), solver::SolverError>(())
/// ```
pub struct DirectSolver {
    dim: usize,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    /// Lower triangle of the (masked) matrix in CSC form, kept to detect an unchanged
    /// sparsity pattern in [`refactorize`](Self::refactorize).
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    min_pivot_ratio: f64,
}

impl std::fmt::Debug for DirectSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DirectSolver")
            .field("dim", &self.dim)
            .field("matrix_nnz", &self.values.len())
            .field("factor_nnz", &self.l_values.len())
            .field("supernodal", &self.is_supernodal())
            .field("min_pivot_ratio", &self.min_pivot_ratio)
            .finish()
    }
}

impl DirectSolver {
    /// Factors `a` (or its masked version when `free` is given) with
    /// [`DEFAULT_MIN_PIVOT_RATIO`].
    ///
    /// # Errors
    /// - [`SolverError::DimensionMismatch`] if `a` is not square or `free` has the wrong
    ///   length;
    /// - [`SolverError::NotPositiveDefinite`] if a pivot is non-positive or negligible;
    /// - [`SolverError::Factorization`] if faer fails otherwise (out of memory).
    pub fn factorize(a: &CsrMatrix<f64>, free: Option<&[bool]>) -> Result<Self, SolverError> {
        Self::factorize_with_pivot_ratio(a, free, DEFAULT_MIN_PIVOT_RATIO)
    }

    /// As [`factorize`](Self::factorize) with a custom smallest accepted pivot ratio
    /// `L_kk² / A_kk` (`0` accepts any positive pivot).
    ///
    /// # Errors
    /// As [`factorize`](Self::factorize).
    pub fn factorize_with_pivot_ratio(
        a: &CsrMatrix<f64>,
        free: Option<&[bool]>,
        min_pivot_ratio: f64,
    ) -> Result<Self, SolverError> {
        let dim = a.nrows();
        let (col_ptr, row_idx, values) = lower_triangle_csc(a, free)?;
        let symbolic = symbolic_factorization(dim, &col_ptr, &row_idx)?;
        let mut this = Self {
            dim,
            symbolic,
            l_values: Vec::new(),
            col_ptr,
            row_idx,
            values,
            min_pivot_ratio,
        };
        this.numeric_factorization()?;
        Ok(this)
    }

    /// Re-factors after the values of `a` changed, reusing the symbolic analysis (ordering
    /// and fill pattern) when the sparsity pattern of the (masked) matrix is unchanged.
    ///
    /// # Errors
    /// As [`factorize`](Self::factorize); after an error the solver must not be used until
    /// a later refactorization succeeds.
    pub fn refactorize(
        &mut self,
        a: &CsrMatrix<f64>,
        free: Option<&[bool]>,
    ) -> Result<(), SolverError> {
        let (col_ptr, row_idx, values) = lower_triangle_csc(a, free)?;
        if a.nrows() != self.dim || col_ptr != self.col_ptr || row_idx != self.row_idx {
            self.symbolic = symbolic_factorization(a.nrows(), &col_ptr, &row_idx)?;
            self.dim = a.nrows();
            self.col_ptr = col_ptr;
            self.row_idx = row_idx;
        }
        self.values = values;
        self.numeric_factorization()
    }

    /// The system dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of stored entries of the factor `L`.
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    /// Whether faer chose the supernodal (rather than simplicial) factorization.
    pub fn is_supernodal(&self) -> bool {
        matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// Solves `A x = b` (the masked system if a mask was given: `x_c = b_c` on constrained
    /// DOFs). `x` is overwritten; its input value is ignored.
    ///
    /// Allocates a small scratch buffer per call (the direct solver is the reference, not the
    /// hot loop).
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] for wrong lengths; [`SolverError::NonFinite`] if
    /// the solution is not finite (non-finite `b`); [`SolverError::Factorization`] if the
    /// scratch buffer cannot be allocated.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) -> Result<(), SolverError> {
        for len in [b.len(), x.len()] {
            if len != self.dim {
                return Err(SolverError::DimensionMismatch {
                    expected: self.dim,
                    found: len,
                });
            }
        }
        x.copy_from_slice(b);
        if self.dim == 0 {
            return Ok(());
        }
        let req = self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let mut mem = scratch(req)?;
        LltRef::new(&self.symbolic, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(x, self.dim, 1),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        if x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SolverError::NonFinite { iterations: 0 })
        }
    }

    fn numeric_factorization(&mut self) -> Result<(), SolverError> {
        let n = self.dim;
        self.l_values.clear();
        self.l_values.resize(self.symbolic.len_val(), 0.0);
        if n == 0 {
            return Ok(());
        }
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut mem = scratch(req)?;
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx),
            &self.values,
        );
        let result = self.symbolic.factorize_numeric_llt::<f64>(
            &mut self.l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { index }) = result {
            return Err(SolverError::NotPositiveDefinite {
                dof: self.failed_pivot_dof(index),
                pivot_ratio: None,
            });
        }
        self.check_pivots()
    }

    /// Maps faer's failed-pivot index to the original DOF numbering. faer 0.24 reports the
    /// permuted column `k` as `k + 1` from the simplicial factorization and as `k` from the
    /// supernodal one.
    fn failed_pivot_dof(&self, index: usize) -> Option<usize> {
        let k = match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(_) => index.checked_sub(1)?,
            SymbolicCholeskyRaw::Supernodal(_) => index,
        };
        if k >= self.dim {
            return None;
        }
        Some(self.original_dof(k))
    }

    /// The original DOF of permuted column `k`.
    fn original_dof(&self, k: usize) -> usize {
        match self.symbolic.perm() {
            Some(perm) => perm.arrays().0[k],
            None => k,
        }
    }

    /// Rejects negligible pivots, which faer accepts as long as they are positive.
    fn check_pivots(&self) -> Result<(), SolverError> {
        let n = self.dim;
        // Diagonal of A in original numbering: the first entry of each lower-triangle column.
        let a_diag = |i: usize| -> f64 {
            let start = self.col_ptr[i];
            if start < self.col_ptr[i + 1] && self.row_idx[start] == i {
                self.values[start]
            } else {
                0.0
            }
        };
        let mut worst: Option<(usize, f64)> = None;
        let mut consider = |k: usize, l_kk: f64| {
            let dof = self.original_dof(k);
            let ratio = l_kk * l_kk / a_diag(dof);
            let bad = !(ratio >= self.min_pivot_ratio && ratio.is_finite());
            if bad && worst.is_none_or(|(_, w)| ratio < w || ratio.is_nan()) {
                worst = Some((dof, ratio));
            }
        };
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let col_ptr = s.col_ptr();
                let row_idx = s.row_idx();
                for k in 0..n {
                    let p = col_ptr[k];
                    debug_assert_eq!(row_idx[p], k, "diagonal first in each column of L");
                    consider(k, self.l_values[p]);
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let l = SupernodalLltRef::new(s, &self.l_values);
                for sn in 0..s.n_supernodes() {
                    let node = l.supernode(sn);
                    let m = node.val();
                    for j in 0..m.ncols() {
                        consider(node.start() + j, m[(j, j)]);
                    }
                }
            }
        }
        match worst {
            None => Ok(()),
            Some((dof, ratio)) => Err(SolverError::NotPositiveDefinite {
                dof: Some(dof),
                pivot_ratio: Some(ratio),
            }),
        }
    }
}

fn scratch(req: StackReq) -> Result<MemBuffer, SolverError> {
    MemBuffer::try_new(req).map_err(|_| SolverError::Factorization {
        reason: "out of memory for the factorization workspace".to_owned(),
    })
}

fn symbolic_factorization(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
) -> Result<SymbolicCholesky<usize>, SolverError> {
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    factorize_symbolic_cholesky(
        pattern,
        Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .map_err(|e| SolverError::Factorization {
        reason: format!("{e:?}"),
    })
}

type Csc = (Vec<usize>, Vec<usize>, Vec<f64>);

/// The lower triangle of the (masked) symmetric matrix in CSC form with sorted row indices.
///
/// Row `i` of the CSR upper triangle is column `i` of the lower triangle of `Aᵀ = A`, so the
/// CSR rows are copied as they are. Constrained DOFs get a lone unit diagonal.
fn lower_triangle_csc(a: &CsrMatrix<f64>, free: Option<&[bool]>) -> Result<Csc, SolverError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(SolverError::DimensionMismatch {
            expected: n,
            found: a.ncols(),
        });
    }
    if let Some(free) = free
        && free.len() != n
    {
        return Err(SolverError::DimensionMismatch {
            expected: n,
            found: free.len(),
        });
    }
    let is_free = |i: usize| free.is_none_or(|f| f[i]);
    let (offsets, cols, vals) = a.csr_data();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(a.nnz() / 2 + n);
    let mut values = Vec::with_capacity(a.nnz() / 2 + n);
    col_ptr.push(0);
    for i in 0..n {
        if is_free(i) {
            let range = offsets[i]..offsets[i + 1];
            for (&j, &v) in cols[range.clone()].iter().zip(&vals[range]) {
                if j >= i && is_free(j) {
                    row_idx.push(j);
                    values.push(v);
                }
            }
        } else {
            row_idx.push(i);
            values.push(1.0);
        }
        col_ptr.push(row_idx.len());
    }
    Ok((col_ptr, row_idx, values))
}
