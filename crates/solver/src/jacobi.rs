//! Jacobi (diagonal) preconditioning: the baseline.

use rayon::prelude::*;

use crate::error::SolverError;
use crate::operator::LinearOperator;
use crate::preconditioner::Preconditioner;
use crate::vector::{CHUNK_LEN, PARALLEL_MIN_LEN};

/// Jacobi preconditioner `M = diag(A)⁻¹`.
///
/// For beam lattices [`BlockJacobi`](crate::BlockJacobi) with 6-DOF node blocks is much
/// better (it captures the coupling of translations and rotations at a node); Jacobi is the
/// baseline to compare with.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobi {
    inv_diag: Vec<f64>,
}

impl Jacobi {
    /// Builds the preconditioner from the diagonal of `op`.
    ///
    /// # Errors
    /// [`SolverError::InvalidDiagonal`] naming the first diagonal entry that is zero,
    /// negative or non-finite.
    pub fn new<A: LinearOperator + ?Sized>(op: &A) -> Result<Self, SolverError> {
        let mut this = Self {
            inv_diag: vec![0.0; op.dim()],
        };
        this.update(op)?;
        Ok(this)
    }

    /// Rebuilds the preconditioner in place from an updated operator (no allocation).
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `op` has another dimension;
    /// [`SolverError::InvalidDiagonal`] as in [`new`](Self::new), after which the
    /// preconditioner must not be used until an update succeeds.
    pub fn update<A: LinearOperator + ?Sized>(&mut self, op: &A) -> Result<(), SolverError> {
        self.check_dim(op.dim())?;
        op.diagonal(&mut self.inv_diag);
        let first_bad = self
            .inv_diag
            .par_iter_mut()
            .with_min_len(CHUNK_LEN)
            .enumerate()
            .filter_map(|(i, d)| match invert(i, *d) {
                Ok(inv) => {
                    *d = inv;
                    None
                }
                Err(e) => Some((i, e)),
            })
            .min_by_key(|(i, _)| *i);
        match first_bad {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }

    /// Refreshes only the listed diagonal entries (DOF indices) from `op`, using
    /// [`LinearOperator::diagonal_block`] with block size 1.
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `op` has another dimension or an index is out
    /// of range; [`SolverError::InvalidDiagonal`] for a bad entry.
    pub fn update_entries<A: LinearOperator + ?Sized>(
        &mut self,
        op: &A,
        indices: &[usize],
    ) -> Result<(), SolverError> {
        let n = self.check_dim(op.dim())?;
        for &i in indices {
            if i >= n {
                return Err(SolverError::DimensionMismatch {
                    expected: n,
                    found: i + 1,
                });
            }
            let mut d = [0.0];
            op.diagonal_block(1, i, &mut d);
            self.inv_diag[i] = invert(i, d[0])?;
        }
        Ok(())
    }

    /// The stored inverse diagonal.
    pub fn inverse_diagonal(&self) -> &[f64] {
        &self.inv_diag
    }

    fn check_dim(&self, found: usize) -> Result<usize, SolverError> {
        let expected = self.inv_diag.len();
        if found == expected {
            Ok(expected)
        } else {
            Err(SolverError::DimensionMismatch { expected, found })
        }
    }
}

fn invert(index: usize, value: f64) -> Result<f64, SolverError> {
    if value > 0.0 && value.is_finite() {
        Ok(1.0 / value)
    } else {
        Err(SolverError::InvalidDiagonal { index, value })
    }
}

impl Preconditioner for Jacobi {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = self.inv_diag.len();
        assert!(r.len() == n && z.len() == n, "Jacobi: length mismatch");
        let kernel = |d: &[f64], r: &[f64], z: &mut [f64]| {
            for ((zi, &ri), &di) in z.iter_mut().zip(r).zip(d) {
                *zi = di * ri;
            }
        };
        if n >= PARALLEL_MIN_LEN {
            z.par_chunks_mut(CHUNK_LEN)
                .zip(r.par_chunks(CHUNK_LEN))
                .zip(self.inv_diag.par_chunks(CHUNK_LEN))
                .for_each(|((z, r), d)| kernel(d, r, z));
        } else {
            kernel(&self.inv_diag, r, z);
        }
    }

    fn dim(&self) -> Option<usize> {
        Some(self.inv_diag.len())
    }

    fn name(&self) -> &str {
        "jacobi"
    }

    fn refresh(&mut self, op: &dyn LinearOperator) -> Result<(), SolverError> {
        self.update(op)
    }
}
