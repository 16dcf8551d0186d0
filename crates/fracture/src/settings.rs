//! How the equilibrium is solved in the breaking loop.

use serde::{Deserialize, Serialize};

/// Preconditioner of the conjugate-gradient solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PreconditionerKind {
    /// Inverse diagonal (baseline).
    Jacobi,
    /// Inverse 6×6 node blocks (default).
    BlockJacobi,
}

/// Solver of the unit-load equilibrium at each break.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SolverSettings {
    /// Preconditioned CG on the matrix-free operator, warm-started from the previous
    /// displacement. Stops when `‖b − K u‖ ≤ rel_tol · ‖b‖`, `b` the unit-load right-hand side.
    Cg {
        /// Preconditioner.
        preconditioner: PreconditionerKind,
        /// Relative residual tolerance.
        rel_tol: f64,
        /// Iteration cap per solve.
        max_iter: usize,
    },
    /// Sparse Cholesky of the assembled matrix at every break: exact, for small lattices and
    /// as the reference.
    Direct,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings::Cg {
            preconditioner: PreconditionerKind::BlockJacobi,
            rel_tol: 1e-10,
            max_iter: 50_000,
        }
    }
}

impl SolverSettings {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), crate::FractureError> {
        if let SolverSettings::Cg { rel_tol, max_iter, .. } = *self {
            if !(rel_tol.is_finite() && rel_tol > 0.0 && rel_tol < 1.0) {
                return Err(crate::FractureError::BadSettings(format!(
                    "CG tolerance {rel_tol} must be in (0, 1)"
                )));
            }
            if max_iter == 0 {
                return Err(crate::FractureError::BadSettings("CG iteration cap must be ≥ 1".into()));
            }
        }
        Ok(())
    }
}
