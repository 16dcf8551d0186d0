//! Dirichlet constraints without re-assembly: identity rows and columns on constrained DOFs.

use std::sync::{Mutex, TryLockError};

use crate::error::SolverError;
use crate::operator::LinearOperator;

/// An operator `A` restricted to its free DOFs, with identity rows and columns on the
/// constrained ones:
///
/// ```text
/// y = P A P x + (I − P) x,     P = diag(free)
/// ```
///
/// After a permutation putting free DOFs first this is `[[K_ff, 0], [0, I]]`, so solving
/// `Masked(A) x = b` gives `K_ff x_f = b_f` and `x_c = b_c`. The full stiffness matrix is
/// assembled once; Dirichlet DOFs are handled by the mask.
///
/// Prescribed (non-zero) displacements `u_c` need the right-hand side
/// `b_f = f_f − K_fc u_c`, `b_c = u_c`, which [`rhs_with_prescribed`](Self::rhs_with_prescribed)
/// builds. When `b_c = x_c` on entry, conjugate gradients with any of this crate's
/// preconditioners (built from this masked operator) leave the constrained entries of `x`
/// exactly untouched.
///
/// Note for the CG stopping rule `‖r‖₂ ≤ rel_tol · ‖b‖₂`: the constrained entries `b_c`
/// (displacements) enter `‖b‖₂` together with the forces `b_f`.
///
/// `A` may be owned (e.g. a `CsrMatrix<f64>` that is updated in place through
/// [`inner_mut`](Self::inner_mut) as beams break) or a reference.
#[derive(Debug)]
pub struct Masked<'a, A> {
    inner: A,
    free: &'a [bool],
    /// Buffer for `P x` when `A` has no fused masked product (empty until first needed).
    scratch: Mutex<Vec<f64>>,
}

impl<'a, A: LinearOperator> Masked<'a, A> {
    /// Wraps `inner` with the mask `free` (one flag per DOF, `true` = unknown).
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `free.len() != inner.dim()`.
    pub fn new(inner: A, free: &'a [bool]) -> Result<Self, SolverError> {
        if free.len() != inner.dim() {
            return Err(SolverError::DimensionMismatch {
                expected: inner.dim(),
                found: free.len(),
            });
        }
        Ok(Self {
            inner,
            free,
            scratch: Mutex::new(Vec::new()),
        })
    }

    /// The wrapped operator.
    pub fn inner(&self) -> &A {
        &self.inner
    }

    /// The wrapped operator, mutably (to update matrix values in place between solves).
    /// Its dimension must stay that of the mask; refresh preconditioners built from this
    /// operator afterwards.
    pub fn inner_mut(&mut self) -> &mut A {
        &mut self.inner
    }

    /// The mask (`true` = free DOF).
    pub fn free(&self) -> &'a [bool] {
        self.free
    }

    /// Unwraps the inner operator.
    pub fn into_inner(self) -> A {
        self.inner
    }

    /// Builds the right-hand side for prescribed values: `b_f = f_f − (A u_c)_f` and
    /// `b_c = u_c`, where `u_c` are the constrained entries of `u` (its free entries are
    /// ignored) and `f` holds the external forces (its constrained entries are ignored).
    ///
    /// Costs one application of the inner operator.
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `f`, `u` or `b` do not have length `dim`.
    pub fn rhs_with_prescribed(
        &self,
        f: &[f64],
        u: &[f64],
        b: &mut [f64],
    ) -> Result<(), SolverError> {
        let n = self.dim();
        for len in [f.len(), u.len(), b.len()] {
            if len != n {
                return Err(SolverError::DimensionMismatch {
                    expected: n,
                    found: len,
                });
            }
        }
        self.with_scratch(|scratch| {
            scratch.resize(n, 0.0);
            for ((s, &ui), &free) in scratch.iter_mut().zip(u).zip(self.free) {
                *s = if free { 0.0 } else { ui };
            }
            self.inner.apply(scratch, b);
        });
        for (((bi, &fi), &ui), &free) in b.iter_mut().zip(f).zip(u).zip(self.free) {
            *bi = if free { fi - *bi } else { ui };
        }
        Ok(())
    }

    /// Runs `f` with the scratch buffer. If the buffer is in use (the same `Masked` applied
    /// concurrently, e.g. from nested rayon tasks) a temporary buffer is used instead of
    /// blocking, so this can never deadlock.
    fn with_scratch<R>(&self, f: impl FnOnce(&mut Vec<f64>) -> R) -> R {
        match self.scratch.try_lock() {
            Ok(mut guard) => f(&mut guard),
            Err(TryLockError::Poisoned(poisoned)) => f(&mut poisoned.into_inner()),
            Err(TryLockError::WouldBlock) => f(&mut Vec::new()),
        }
    }

    /// Masks one row-major `block × block` diagonal block in place: rows and columns of
    /// constrained DOFs become identity rows and columns. `first_dof` is the DOF of the
    /// block's first row.
    fn mask_block(&self, block: usize, first_dof: usize, out: &mut [f64]) {
        for r in 0..block {
            if self.free[first_dof + r] {
                continue;
            }
            for c in 0..block {
                out[r * block + c] = 0.0;
                out[c * block + r] = 0.0;
            }
            out[r * block + r] = 1.0;
        }
    }
}

impl<A: LinearOperator> LinearOperator for Masked<'_, A> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.with_scratch(|scratch| self.inner.apply_masked(self.free, x, y, scratch));
    }

    fn diagonal(&self, out: &mut [f64]) {
        self.inner.diagonal(out);
        for (d, &free) in out.iter_mut().zip(self.free) {
            if !free {
                *d = 1.0;
            }
        }
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        self.inner.diagonal_blocks(block, out);
        if block == 0 {
            return;
        }
        for (k, blk) in out.chunks_mut(block * block).enumerate() {
            self.mask_block(block, k * block, blk);
        }
    }

    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        self.inner.diagonal_block(block, k, out);
        self.mask_block(block, k * block, out);
    }
}

/// Copies the constrained entries of `src` into `dst` (free entries untouched); a small helper
/// for warm starts that must satisfy `x_c = b_c`.
///
/// # Panics
/// If the lengths differ.
pub fn copy_constrained(free: &[bool], src: &[f64], dst: &mut [f64]) {
    assert!(
        free.len() == src.len() && src.len() == dst.len(),
        "copy_constrained: length mismatch"
    );
    for ((d, &s), &f) in dst.iter_mut().zip(src).zip(free) {
        if !f {
            *d = s;
        }
    }
}
