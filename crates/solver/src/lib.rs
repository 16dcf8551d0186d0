//! Linear solvers for the symmetric positive definite stiffness systems of beamfrac.
//!
//! The quasi-static fracture loop solves `K u = f` once per broken beam, about 10⁴ times per
//! sample, with a stiffness matrix that changes only locally between solves. This crate
//! offers, behind one operator abstraction ([`LinearOperator`]):
//!
//! | what | when |
//! | --- | --- |
//! | [`ConjugateGradient`] + [`Amg`] (smoothed-aggregation multigrid, applied with the matrix-free fine operator through [`Amg::with_fine`]) | the hot loop: warm-started from the previous displacements, allocation-free per solve ([`CgWorkspace`]), the hierarchy updated per break and rebuilt by a [`RebuildPolicy`] |
//! | [`ConjugateGradient`] + [`BlockJacobi`] (block 6) | the cheapest preconditioner per iteration; the loop's fallback when multigrid breaks down, and small lattices |
//! | [`ConjugateGradient`] + [`Jacobi`] | baseline preconditioner, for comparison |
//! | [`ConjugateGradient`] + [`IdentityPreconditioner`] | plain CG, for tests and comparison |
//! | [`DirectSolver`] | small systems, and the exact reference to validate CG against |
//!
//! Dirichlet conditions are applied without re-assembly by [`Masked`] (identity rows and
//! columns on constrained DOFs; the direct solver takes the same mask). [`SolveSpd`] puts
//! [`CgSolver`] and [`DirectSolver`] behind one `solve(b, x)` call.
//!
//! Every kernel is deterministic: vector reductions ([`vector`]) use a fixed chunked
//! summation tree, the CSR product sums each row in stored order, and preconditioners work
//! on independent blocks, so results are bit-identical whatever the rayon thread count.
//! Failures are errors ([`SolverError`]), never silently wrong results: CG checks the true
//! residual before reporting convergence.
//!
//! # Example
//!
//! A small SPD system (a chain of three 2-DOF blocks) solved by block-Jacobi CG and by the
//! direct solver:
//!
//! ```
//! use nalgebra_sparse::{CooMatrix, CsrMatrix};
//! use solver::{BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver};
//!
//! // Tridiagonal 6×6: 4 on the diagonal, −1 off it.
//! let n = 6;
//! let mut coo = CooMatrix::new(n, n);
//! for i in 0..n {
//!     coo.push(i, i, 4.0);
//!     if i + 1 < n {
//!         coo.push(i, i + 1, -1.0);
//!         coo.push(i + 1, i, -1.0);
//!     }
//! }
//! let k = CsrMatrix::from(&coo);
//! let f = [1.0, 0.0, 2.0, 0.0, -1.0, 0.5];
//!
//! // Iterative: preconditioned CG, cold start.
//! let precond = BlockJacobi::new(&k, 2)?;
//! let mut workspace = CgWorkspace::new(n);
//! let mut u_cg = vec![0.0; n];
//! let report = ConjugateGradient::new(CgSettings::default())
//!     .solve(&k, &precond, &f, &mut u_cg, &mut workspace)?;
//! assert!(report.relative_residual <= 1e-10);
//!
//! // Direct: sparse Cholesky.
//! let direct = DirectSolver::factorize(&k, None)?;
//! let mut u_direct = vec![0.0; n];
//! direct.solve(&f, &mut u_direct)?;
//!
//! for (a, b) in u_cg.iter().zip(&u_direct) {
//!     assert!((a - b).abs() <= 1e-9);
//! }
//! # Ok::<(), solver::SolverError>(())
//! ```
//!
//! # Reference
//!
//! B. Skjetne, T. Helle and A. Hansen, "Discrete element modeling of brittle crack roughness
//! in three dimensions", *Frontiers in Physics* 2:68 (2014), doi:10.3389/fphy.2014.00068.
//! The equilibrium equations of the beam lattice (their Eq. 1, `K u = f`) are solved there
//! by conjugate gradients, as here.

#![warn(missing_docs)]

mod amg;
mod block_jacobi;
mod cg;
mod csr;
mod direct;
mod error;
mod jacobi;
mod masked;
mod operator;
mod operator_f32;
mod preconditioner;
mod solve;
pub mod vector;

pub use amg::{
    Amg, AmgLevelInfo, AmgSettings, AmgWithFine, MatrixRows, NOT_AGGREGATED, RebuildPolicy,
    box_aggregates, rigid_body_modes_3d,
};
pub use block_jacobi::BlockJacobi;
pub use cg::{CgReport, CgSettings, CgWorkspace, Checkpoint, ConjugateGradient};
pub use csr::ROW_CHUNK;
pub use direct::{DEFAULT_MIN_PIVOT_RATIO, DirectSolver};
pub use error::SolverError;
pub use jacobi::Jacobi;
pub use masked::{Masked, copy_constrained};
pub use operator::{FinishPiece, LinearOperator};
pub use operator_f32::{LANES_F32, OperatorF32, PieceF32, index_f32, stride_f32, to_f32};
pub use preconditioner::{IdentityPreconditioner, Preconditioner};
pub use solve::{CgSolver, SolveReport, SolveSpd};
