//! The equilibrium engines behind the loop: matrix-free CG, or direct Cholesky.

use beam_fem::{BoundaryConditions, LatticeOperator, Stiffness, StiffnessCsr, load_vector};
use lattice::{BeamId, IntactBeams, Lattice, NodeId};
use solver::{BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver, Jacobi, SolverError};

use crate::{FractureError, PreconditionerKind, SolverSettings};
use beam_fem::BeamParams;

/// Figures of one solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SolveStats {
    pub iterations: Option<usize>,
    pub residual: Option<f64>,
}

pub(crate) enum Preconditioner {
    Jacobi(Jacobi),
    Block(BlockJacobi),
}

pub(crate) enum Engine {
    Iterative {
        op: LatticeOperator,
        pre: Preconditioner,
        cg: ConjugateGradient,
        work: CgWorkspace,
    },
    Direct {
        csr: StiffnessCsr,
        /// The last factorization; its symbolic analysis is reused while the pattern holds.
        factor: Option<DirectSolver>,
    },
}

impl Engine {
    pub fn new(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
        free: &[bool],
        settings: &SolverSettings,
    ) -> Result<Self, FractureError> {
        Ok(match *settings {
            SolverSettings::Cg { preconditioner, rel_tol, max_iter, .. } => {
                let mut op = LatticeOperator::new(lattice, params, intact)?;
                op.set_free_dofs(free)?;
                let wrap = |e| FractureError::Solver { step: 1, source: e };
                let pre = match preconditioner {
                    PreconditionerKind::Jacobi => Preconditioner::Jacobi(Jacobi::new(&op).map_err(wrap)?),
                    PreconditionerKind::BlockJacobi => {
                        Preconditioner::Block(BlockJacobi::new(&op, 6).map_err(wrap)?)
                    }
                };
                let work = CgWorkspace::new(lattice.dof_count());
                let cg = ConjugateGradient::new(CgSettings { rel_tol, max_iter });
                Engine::Iterative { op, pre, cg, work }
            }
            SolverSettings::Direct => {
                Engine::Direct { csr: StiffnessCsr::assemble(lattice, params, intact)?, factor: None }
            }
        })
    }

    pub fn stiffness(&self) -> &dyn Stiffness {
        match self {
            Engine::Iterative { op, .. } => op,
            Engine::Direct { csr, .. } => csr,
        }
    }

    /// Right-hand side of the unit-load problem.
    pub fn load_vector(&self, bc: &BoundaryConditions, free: &[bool], b: &mut [f64], scratch: &mut [f64]) {
        load_vector(self.stiffness(), bc, free, b, scratch);
    }

    /// Solves the constrained system; `x` holds the warm start and receives the solution.
    pub fn solve(&mut self, free: &[bool], b: &[f64], x: &mut [f64], tol: f64) -> Result<SolveStats, SolverError> {
        match self {
            Engine::Iterative { op, pre, cg, work } => {
                cg.settings.rel_tol = tol;
                let report = match pre {
                    Preconditioner::Jacobi(p) => cg.solve(op, p, b, x, work)?,
                    Preconditioner::Block(p) => cg.solve(op, p, b, x, work)?,
                };
                Ok(SolveStats { iterations: Some(report.iterations), residual: Some(report.relative_residual) })
            }
            Engine::Direct { csr, factor } => {
                let direct = match factor {
                    Some(f) => {
                        f.refactorize(csr.matrix(), Some(free))?;
                        f
                    }
                    None => factor.insert(DirectSolver::factorize(csr.matrix(), Some(free))?),
                };
                direct.solve(b, x)?;
                Ok(SolveStats::default())
            }
        }
    }

    /// Removes a broken beam and constrains newly floating nodes, refreshing what depends on
    /// them (only the touched preconditioner blocks).
    pub fn break_beam(&mut self, lattice: &Lattice, b: BeamId, floating: &[NodeId]) -> Result<(), FractureError> {
        match self {
            Engine::Iterative { op, pre, .. } => {
                op.remove_beam(b)?;
                op.constrain_nodes(floating);
                let (lo, hi) = lattice.beam_ends(b);
                let wrap = |e| FractureError::Solver { step: 0, source: e };
                match pre {
                    Preconditioner::Block(p) => {
                        p.update_blocks(op, &[lo, hi]).map_err(wrap)?;
                        p.update_blocks(op, floating).map_err(wrap)?;
                    }
                    Preconditioner::Jacobi(p) => {
                        for n in [lo, hi].iter().chain(floating) {
                            let dofs: [usize; 6] = std::array::from_fn(|c| 6 * n + c);
                            p.update_entries(op, &dofs).map_err(wrap)?;
                        }
                    }
                }
            }
            Engine::Direct { csr, .. } => csr.remove_beam(b)?,
        }
        Ok(())
    }
}
