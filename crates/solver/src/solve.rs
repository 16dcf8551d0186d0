//! One interface over the iterative and the direct solver.

use crate::cg::{CgReport, CgSettings, CgWorkspace, ConjugateGradient};
use crate::direct::DirectSolver;
use crate::error::SolverError;
use crate::operator::LinearOperator;
use crate::preconditioner::Preconditioner;

/// A ready-to-use solver for a fixed symmetric positive definite system `A x = b`.
///
/// Implemented by [`CgSolver`] (preconditioned conjugate gradients; `x` on entry is the
/// warm start) and [`DirectSolver`] (sparse Cholesky; `x` on entry is ignored). Callers
/// that only need "solve this system" can hold a `Box<dyn SolveSpd>` and switch between
/// the two, e.g. to compare with the exact reference.
pub trait SolveSpd {
    /// The system dimension.
    fn dim(&self) -> usize;

    /// Solves `A x = b`, overwriting `x`.
    ///
    /// # Errors
    /// Whatever the underlying solver reports; see [`SolverError`].
    fn solve(&mut self, b: &[f64], x: &mut [f64]) -> Result<SolveReport, SolverError>;
}

/// What a [`SolveSpd::solve`] call did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolveReport {
    /// Conjugate gradients converged; the report holds iterations and residuals.
    Iterative(CgReport),
    /// A direct solve with the stored factorization.
    Direct,
}

impl SolveReport {
    /// CG iterations, 0 for a direct solve.
    pub fn iterations(&self) -> usize {
        match self {
            SolveReport::Iterative(report) => report.iterations,
            SolveReport::Direct => 0,
        }
    }
}

impl SolveSpd for DirectSolver {
    fn dim(&self) -> usize {
        DirectSolver::dim(self)
    }

    fn solve(&mut self, b: &[f64], x: &mut [f64]) -> Result<SolveReport, SolverError> {
        DirectSolver::solve(self, b, x)?;
        Ok(SolveReport::Direct)
    }
}

/// An operator, its preconditioner, CG settings and the workspace, bundled: the hot-loop
/// solver behind [`SolveSpd`].
///
/// The operator is owned (pass `&A` to borrow, or a [`Masked`](crate::Masked) that owns the
/// stiffness matrix). To change the system between solves, modify it through
/// [`operator_mut`](Self::operator_mut), then refresh the preconditioner, fully with
/// [`refresh_preconditioner`](Self::refresh_preconditioner) or partially through
/// [`parts_mut`](Self::parts_mut) (e.g. [`BlockJacobi::update_blocks`](crate::BlockJacobi::update_blocks)).
#[derive(Debug)]
pub struct CgSolver<A, P> {
    operator: A,
    preconditioner: P,
    cg: ConjugateGradient,
    workspace: CgWorkspace,
}

impl<A: LinearOperator, P: Preconditioner> CgSolver<A, P> {
    /// Bundles `operator` and `preconditioner`, allocating the workspace once.
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if the preconditioner was built for another
    /// dimension.
    pub fn new(operator: A, preconditioner: P, settings: CgSettings) -> Result<Self, SolverError> {
        let n = operator.dim();
        if let Some(m) = preconditioner.dim()
            && m != n
        {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: m,
            });
        }
        Ok(Self {
            operator,
            preconditioner,
            cg: ConjugateGradient::new(settings),
            workspace: CgWorkspace::new(n),
        })
    }

    /// The operator.
    pub fn operator(&self) -> &A {
        &self.operator
    }

    /// The operator, mutably. Refresh the preconditioner after changing it.
    pub fn operator_mut(&mut self) -> &mut A {
        &mut self.operator
    }

    /// The preconditioner.
    pub fn preconditioner(&self) -> &P {
        &self.preconditioner
    }

    /// Operator and preconditioner together, both mutable, for partial preconditioner
    /// updates that read the operator.
    pub fn parts_mut(&mut self) -> (&mut A, &mut P) {
        (&mut self.operator, &mut self.preconditioner)
    }

    /// Rebuilds the preconditioner from the current operator.
    ///
    /// # Errors
    /// As the preconditioner's [`refresh`](Preconditioner::refresh).
    pub fn refresh_preconditioner(&mut self) -> Result<(), SolverError> {
        self.preconditioner.refresh(&self.operator)
    }

    /// The CG settings.
    pub fn settings(&self) -> CgSettings {
        self.cg.settings
    }

    /// Changes the CG settings.
    pub fn set_settings(&mut self, settings: CgSettings) {
        self.cg.settings = settings;
    }

    /// The workspace (its [`residual`](CgWorkspace::residual) is that of the last solve).
    pub fn workspace(&self) -> &CgWorkspace {
        &self.workspace
    }

    /// Solves with a report typed as [`CgReport`]; see [`ConjugateGradient::solve`].
    ///
    /// # Errors
    /// As [`ConjugateGradient::solve`].
    pub fn solve_cg(&mut self, b: &[f64], x: &mut [f64]) -> Result<CgReport, SolverError> {
        self.cg.solve(
            &self.operator,
            &self.preconditioner,
            b,
            x,
            &mut self.workspace,
        )
    }

    /// Takes the bundle apart.
    pub fn into_parts(self) -> (A, P) {
        (self.operator, self.preconditioner)
    }
}

impl<A: LinearOperator, P: Preconditioner> SolveSpd for CgSolver<A, P> {
    fn dim(&self) -> usize {
        self.operator.dim()
    }

    fn solve(&mut self, b: &[f64], x: &mut [f64]) -> Result<SolveReport, SolverError> {
        self.solve_cg(b, x).map(SolveReport::Iterative)
    }
}
