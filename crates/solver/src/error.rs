//! The one error type of this crate.

use thiserror::Error;

/// Everything that can go wrong when building a preconditioner or solving a system.
///
/// No solver in this crate returns a silently wrong answer: every failure to meet the
/// requested accuracy, every non-finite number and every sign of an indefinite system ends in
/// one of these variants.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// A vector, mask or matrix has the wrong length or shape.
    #[error("dimension mismatch: expected {expected}, found {found}")]
    DimensionMismatch {
        /// The length (or number of rows) required.
        expected: usize,
        /// The length (or number of columns) supplied.
        found: usize,
    },

    /// Conjugate gradients hit the iteration cap before meeting the tolerance.
    #[error(
        "conjugate gradients did not converge in {iterations} iterations \
         (relative residual {relative_residual:e})"
    )]
    NotConverged {
        /// Iterations performed (= the cap).
        iterations: usize,
        /// True relative residual `‖b − A x‖₂ / ‖b‖₂` of the returned iterate.
        relative_residual: f64,
    },

    /// A NaN or an infinity appeared (in the data or during the iteration).
    #[error("non-finite value (NaN or infinity) after {iterations} iterations")]
    NonFinite {
        /// Iterations performed when it was detected.
        iterations: usize,
    },

    /// Conjugate gradients broke down: `pᵀAp ≤ 0` (the operator is not positive definite on
    /// the free subspace) or `rᵀz ≤ 0` (the preconditioner is not positive definite).
    #[error(
        "conjugate gradients broke down after {iterations} iterations: {quantity} = {value:e} \
         (indefinite or singular operator or preconditioner)"
    )]
    Breakdown {
        /// Iterations performed when it was detected.
        iterations: usize,
        /// Which inner product went non-positive: `"pᵀAp"` or `"rᵀz"`.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },

    /// A diagonal entry is zero, negative or non-finite, so Jacobi cannot invert it.
    #[error("diagonal entry {index} is {value:e}: Jacobi needs positive finite diagonal entries")]
    InvalidDiagonal {
        /// Row (= DOF) index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },

    /// A diagonal block is not symmetric positive definite, so block-Jacobi cannot factor it.
    #[error(
        "diagonal block {block} (DOFs {first_dof}..{end_dof}) is not positive definite: \
         Cholesky pivot {pivot:e} at row {row} of the block"
    )]
    BlockNotPositiveDefinite {
        /// Index of the block (= node, for 6 DOFs per node).
        block: usize,
        /// First DOF of the block.
        first_dof: usize,
        /// One past the last DOF of the block.
        end_dof: usize,
        /// Row inside the block where the pivot failed.
        row: usize,
        /// The offending pivot (Schur complement diagonal).
        pivot: f64,
    },

    /// The block size is zero or does not divide the dimension.
    #[error("block size {block} does not divide the dimension {dim}")]
    InvalidBlockSize {
        /// Operator dimension.
        dim: usize,
        /// Requested block size.
        block: usize,
    },

    /// The sparse Cholesky factorization found the matrix not (numerically) positive
    /// definite, typically because of a floating cluster or an unconstrained rigid-body mode.
    #[error(
        "matrix is not positive definite{}: look for a floating cluster or an unconstrained \
         rigid-body mode",
        describe_pivot(*.dof, *.pivot_ratio)
    )]
    NotPositiveDefinite {
        /// The DOF (original numbering) with the smallest pivot, when known.
        dof: Option<usize>,
        /// That pivot divided by the matrix diagonal entry, when known.
        pivot_ratio: Option<f64>,
    },

    /// The sparse factorization failed for a reason other than the matrix values
    /// (out of memory, index overflow).
    #[error("sparse factorization failed: {reason}")]
    Factorization {
        /// What faer reported.
        reason: String,
    },

    /// An aggregate id of the algebraic multigrid's first level is out of range.
    #[error(
        "aggregate id {aggregate} of block {block} is out of range: ids must be below \
         {limit} (the number of blocks) or u32::MAX (not aggregated)"
    )]
    AggregateOutOfRange {
        /// The block (node) carrying the id.
        block: usize,
        /// The offending id.
        aggregate: u32,
        /// The number of blocks.
        limit: usize,
    },

    /// The near-null space given to the algebraic multigrid is unusable.
    #[error("invalid near-null space: {reason}")]
    InvalidNearNullSpace {
        /// What is wrong.
        reason: &'static str,
    },

    /// A matrix's sparsity pattern is not the one required (e.g. an incremental multigrid
    /// update with a pattern other than the one the hierarchy was built with).
    #[error("sparsity pattern of row {row} {reason}")]
    InvalidPattern {
        /// The first offending row.
        row: usize,
        /// What is wrong.
        reason: &'static str,
    },

    /// Multigrid coarsening stopped with a coarsest level too large for its dense solve.
    #[error(
        "multigrid coarsening stalled: level {level} keeps {dofs} DOFs, more than the \
         {limit} a dense coarse solve accepts (raise max_levels or check the aggregates)"
    )]
    CoarseningStalled {
        /// Index of the coarsest level (0 = fine).
        level: usize,
        /// Its number of DOFs.
        dofs: usize,
        /// The accepted maximum.
        limit: usize,
    },

    /// The multigrid preconditioner has no hierarchy: its last rebuild failed (it applies
    /// the identity until a rebuild succeeds).
    #[error("the multigrid hierarchy failed to build: rebuild it before updating it")]
    NoHierarchy,

    /// Solver settings are out of range.
    #[error("invalid solver settings: {reason}")]
    InvalidSettings {
        /// What is wrong.
        reason: &'static str,
    },
}

fn describe_pivot(dof: Option<usize>, pivot_ratio: Option<f64>) -> String {
    match (dof, pivot_ratio) {
        (Some(dof), Some(ratio)) => format!(" (pivot / diagonal = {ratio:e} at DOF {dof})"),
        (Some(dof), None) => format!(" (non-positive pivot at DOF {dof})"),
        (None, Some(ratio)) => format!(" (pivot / diagonal = {ratio:e})"),
        (None, None) => " (non-positive pivot during factorization)".to_owned(),
    }
}
