//! The preconditioner abstraction and the trivial (identity) preconditioner.
//!
//! Implementations: [`IdentityPreconditioner`] (plain CG), [`Jacobi`](crate::Jacobi)
//! (inverse diagonal, the baseline) and [`BlockJacobi`](crate::BlockJacobi) (inverse of the
//! `6 × 6` node blocks, the one to use for beam lattices).

use crate::error::SolverError;
use crate::operator::LinearOperator;

/// A symmetric positive definite approximation `M ≈ A⁻¹`, applied as `z = M r`.
///
/// Implementations must be deterministic (the same `r` gives the same `z` bit for bit,
/// whatever the number of rayon threads) and must not allocate in [`apply`](Self::apply).
/// The trait is dyn-compatible: `Box<dyn Preconditioner + Send>` selects one at run time.
pub trait Preconditioner: Sync {
    /// Computes `z = M r`; `z` is overwritten.
    ///
    /// # Panics
    /// If `r` or `z` does not have the preconditioner's dimension.
    fn apply(&self, r: &[f64], z: &mut [f64]);

    /// The dimension the preconditioner was built for, or `None` if it works for any.
    fn dim(&self) -> Option<usize>;

    /// A short human-readable name (`"identity"`, `"jacobi"`, `"block-jacobi(6)"`, …).
    fn name(&self) -> &str;

    /// Rebuilds the preconditioner in place from an updated operator of the same dimension,
    /// without reallocating. The provided implementation does nothing (for preconditioners
    /// that do not depend on the operator).
    ///
    /// # Errors
    /// As the preconditioner's constructor. After an error the preconditioner must not be
    /// used until a later refresh succeeds.
    fn refresh(&mut self, op: &dyn LinearOperator) -> Result<(), SolverError> {
        let _ = op;
        Ok(())
    }
}

impl<P: Preconditioner + ?Sized> Preconditioner for Box<P> {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        (**self).apply(r, z)
    }

    fn dim(&self) -> Option<usize> {
        (**self).dim()
    }

    fn name(&self) -> &str {
        (**self).name()
    }

    fn refresh(&mut self, op: &dyn LinearOperator) -> Result<(), SolverError> {
        (**self).refresh(op)
    }
}

/// No preconditioning: `z = r` (plain conjugate gradients).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IdentityPreconditioner;

impl Preconditioner for IdentityPreconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        crate::vector::copy(r, z);
    }

    fn dim(&self) -> Option<usize> {
        None
    }

    fn name(&self) -> &str {
        "identity"
    }
}
