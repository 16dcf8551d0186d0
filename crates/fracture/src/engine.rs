//! The equilibrium engines behind the loop: matrix-free CG, or direct Cholesky.

use beam_fem::{BeamParams, LatticeOperator, Stiffness, StiffnessCsr, StiffnessEntries};
use lattice::{BeamId, IntactBeams, Lattice, NodeId};
use solver::{
    Amg, AmgSettings, BlockJacobi, CgReport, CgSettings, CgWorkspace, Checkpoint,
    ConjugateGradient, DirectSolver, Jacobi, NOT_AGGREGATED, RebuildPolicy, SolverError,
    box_aggregates, rigid_body_modes_3d,
};

use crate::{FractureError, PreconditionerKind, Recovery, SolverSettings};

/// First-level multigrid aggregates: boxes of this many nodes along each axis.
pub const AGGREGATE_SIZE: usize = 3;
/// The multigrid hierarchy is rebuilt when a solve needs more than this factor times the
/// iterations of the first solve after the last (re)build.
///
/// Rebuilding more often (1.3, 1.2) saves iterations but not time: the extra rebuilds cost
/// what the iterations save (`docs/benchmarks.md` 5e).
pub const REBUILD_FACTOR: f64 = 2.0;

/// Figures of one solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SolveStats {
    pub iterations: Option<usize>,
    pub residual: Option<f64>,
    pub recovery: Option<Recovery>,
}

/// Smoothed-aggregation multigrid. The hierarchy holds the only copy of the assembled
/// matrix; `entries` computes the rows that change at a break and assembles the matrix
/// afresh for a rebuild.
pub(crate) struct Multigrid {
    entries: StiffnessEntries,
    amg: Amg,
    policy: RebuildPolicy,
    rebuilds: usize,
}

pub(crate) enum Preconditioner {
    Jacobi(Jacobi),
    Block(BlockJacobi),
    Multigrid(Box<Multigrid>),
}

#[allow(clippy::large_enum_variant)] // one engine per run: the size does not matter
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

impl Multigrid {
    /// A fresh hierarchy from the current matrix (assembled for it and handed over; the
    /// old hierarchy is freed first).
    fn rebuild(&mut self, free: &[bool]) -> Result<(), SolverError> {
        self.amg.clear();
        self.amg
            .rebuild_owned(self.entries.assemble().into_matrix(), free)?;
        self.policy.rebuilt();
        self.rebuilds += 1;
        Ok(())
    }
}

fn at_start(e: SolverError) -> FractureError {
    FractureError::Solver { step: 1, source: e }
}

/// Geometric `3×3×3` node aggregates; nodes of the fixed planes belong to none.
fn aggregates(lattice: &Lattice) -> Vec<u32> {
    let l = lattice.size();
    let mut agg = box_aggregates([l, l, l], [AGGREGATE_SIZE; 3]);
    for n in lattice.plane(0).chain(lattice.plane(l - 1)) {
        agg[n] = NOT_AGGREGATED;
    }
    agg
}

/// The six rigid-body modes of the lattice's nodes.
fn rigid_modes(lattice: &Lattice) -> Vec<Vec<f64>> {
    let coords: Vec<[f64; 3]> = (0..lattice.node_count())
        .map(|n| {
            let (x, y, z) = lattice.coords(n);
            [x as f64, y as f64, z as f64]
        })
        .collect();
    rigid_body_modes_3d(&coords)
}

/// The multigrid preconditioner of the breaking loop for a lattice state: the assembled
/// stiffness and the AMG hierarchy built from (a copy of) it with `3×3×3` node aggregates,
/// the six rigid-body modes and [`loop_amg_settings`], exactly as the loop builds it (the
/// loop hands its matrix over instead of keeping it). Apply it with the matrix-free operator
/// as fine level: `amg.with_fine(&op)`.
///
/// # Errors
/// [`FractureError::Solver`] (at step 1) if the hierarchy cannot be built, e.g. for a
/// floating cluster left free in `free`.
pub fn lattice_multigrid(
    lattice: &Lattice,
    params: &BeamParams,
    intact: &IntactBeams,
    free: &[bool],
) -> Result<(StiffnessCsr, Amg), FractureError> {
    lattice_multigrid_with(lattice, params, intact, free, loop_amg_settings())
}

/// As [`lattice_multigrid`] with other multigrid settings (same aggregates and near-null
/// space), e.g. to compare the loop's settings with others.
///
/// # Errors
/// As [`lattice_multigrid`]; also for invalid `settings`.
pub fn lattice_multigrid_with(
    lattice: &Lattice,
    params: &BeamParams,
    intact: &IntactBeams,
    free: &[bool],
    settings: AmgSettings,
) -> Result<(StiffnessCsr, Amg), FractureError> {
    let csr = StiffnessCsr::assemble(lattice, params, intact)?;
    let amg = owned_multigrid(lattice, csr.clone(), free, settings)?;
    Ok((csr, amg))
}

/// The multigrid settings of the breaking loop: the solver's defaults but a fine-level
/// Chebyshev smoother of degree 3 (not 2) on the interval `[λ_max / 30, λ_max]` (not `/ 20`).
/// Degree 3 costs two more fine-operator applications per V-cycle than degree 2 and saves
/// about what they cost in CG iterations, so a sample takes the same time with lower
/// iteration counts late in a run; degree 4 and other interval ratios gave nothing more
/// (`docs/benchmarks-history.md`: the Chebyshev bullet).
///
/// The coarsest level, solved by a dense Cholesky factor updated after every break, has at
/// most 300 DOFs (not 600): a larger one costs more to keep factored than the coarse solve it
/// replaces (`docs/benchmarks.md` 5g, 5k).
pub fn loop_amg_settings() -> AmgSettings {
    AmgSettings {
        smoother_degree: 3,
        chebyshev_ratio: 30.0,
        max_coarse_dofs: 300,
        ..AmgSettings::default()
    }
}

/// The hierarchy of [`lattice_multigrid_with`], built from a matrix it takes over (one copy).
fn owned_multigrid(
    lattice: &Lattice,
    csr: StiffnessCsr,
    free: &[bool],
    settings: AmgSettings,
) -> Result<Amg, FractureError> {
    Amg::new_owned(
        csr.into_matrix(),
        free,
        6,
        &aggregates(lattice),
        &rigid_modes(lattice),
        settings,
    )
    .map_err(at_start)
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
            SolverSettings::Cg {
                preconditioner,
                rel_tol,
                max_iter,
                ..
            } => {
                let mut op = LatticeOperator::new(lattice, params, intact)?;
                op.set_free_dofs(free)?;
                let pre = match preconditioner {
                    PreconditionerKind::Jacobi => {
                        Preconditioner::Jacobi(Jacobi::new(&op).map_err(at_start)?)
                    }
                    PreconditionerKind::BlockJacobi => {
                        Preconditioner::Block(BlockJacobi::new(&op, 6).map_err(at_start)?)
                    }
                    PreconditionerKind::Amg => {
                        let entries = StiffnessEntries::new(lattice, params, intact)?;
                        let amg = owned_multigrid(
                            lattice,
                            entries.assemble(),
                            free,
                            loop_amg_settings(),
                        )?;
                        let policy = RebuildPolicy::new(REBUILD_FACTOR);
                        Preconditioner::Multigrid(Box::new(Multigrid {
                            entries,
                            amg,
                            policy,
                            rebuilds: 0,
                        }))
                    }
                };
                let work = CgWorkspace::new(lattice.dof_count());
                let cg = ConjugateGradient::new(CgSettings { rel_tol, max_iter });
                Engine::Iterative { op, pre, cg, work }
            }
            SolverSettings::Direct => Engine::Direct {
                csr: StiffnessCsr::assemble(lattice, params, intact)?,
                factor: None,
            },
        })
    }

    pub fn stiffness(&self) -> &dyn Stiffness {
        match self {
            Engine::Iterative { op, .. } => op,
            Engine::Direct { csr, .. } => csr,
        }
    }

    /// Solves the constrained system, first to relative residual `tol`; `x` holds the warm
    /// start and receives the solution. `check(x)` is called at every iterate that meets
    /// the current tolerance and may ask for a tighter one, which CG reaches by continuing
    /// the same iteration. The direct solver is exact: its `check` is called once.
    ///
    /// Recovery: when CG breaks down under the multigrid preconditioner (`rᵀz ≤ 0`: the
    /// V-cycle is no longer positive definite), the hierarchy is rebuilt and the solve
    /// restarted from the last iterate. The one case traced so far is a coarse level whose
    /// Chebyshev bound, estimated at the last build and kept by the Galerkin updates, fell
    /// below its `λ_max(D⁻¹A)` as the damage grew, so that its smoother amplified the top of
    /// the spectrum; a rebuild estimates the bounds afresh (`docs/benchmarks.md` 5s). If it
    /// breaks down again, this one solve runs with block-Jacobi. The iterations reported are
    /// those of all attempts, and the recovery is reported with them. A run that never
    /// breaks down is unchanged, bit for bit.
    pub fn solve_checked(
        &mut self,
        free: &[bool],
        b: &[f64],
        x: &mut [f64],
        tol: f64,
        mut check: impl FnMut(&[f64]) -> Checkpoint,
    ) -> Result<SolveStats, SolverError> {
        match self {
            Engine::Iterative { op, pre, cg, work } => {
                cg.settings.rel_tol = tol;
                let mut check = |x: &[f64], _: &CgReport| check(x);
                let (report, recovery) = match pre {
                    Preconditioner::Jacobi(p) => {
                        (cg.solve_checked(op, p, b, x, work, &mut check)?, None)
                    }
                    Preconditioner::Block(p) => {
                        (cg.solve_checked(op, p, b, x, work, &mut check)?, None)
                    }
                    Preconditioner::Multigrid(m) => {
                        // attempts: the hierarchy as updated, rebuilt, then block-Jacobi
                        let mut spent = 0;
                        let mut attempt = 0;
                        loop {
                            let result = if attempt < 2 {
                                cg.solve_checked(op, &m.amg.with_fine(op), b, x, work, &mut check)
                            } else {
                                let block = BlockJacobi::new(op, 6)?;
                                cg.solve_checked(op, &block, b, x, work, &mut check)
                            };
                            match result {
                                Err(SolverError::Breakdown { iterations, .. }) if attempt < 2 => {
                                    spent += iterations;
                                    if attempt == 0 {
                                        m.rebuild(free)?;
                                    }
                                    attempt += 1;
                                }
                                other => {
                                    let mut report = other?;
                                    report.iterations += spent;
                                    let recovery = match attempt {
                                        0 => None,
                                        1 => Some(Recovery::Rebuilt),
                                        _ => Some(Recovery::BlockJacobi),
                                    };
                                    break (report, recovery);
                                }
                            }
                        }
                    }
                };
                Ok(SolveStats {
                    iterations: Some(report.iterations),
                    residual: Some(report.relative_residual),
                    recovery,
                })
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
                let _exact = check(x);
                Ok(SolveStats::default())
            }
        }
    }

    /// Whether the loop takes pieces hanging by one beam out of this engine's solve (they
    /// carry no force, so it is exact; the iterative solver gains from it, and the direct
    /// solver, the exact reference, keeps the whole lattice).
    pub fn takes_out_hanging(&self) -> bool {
        matches!(self, Engine::Iterative { .. })
    }

    /// Tells the engine how many iterations a break's solves took; the multigrid hierarchy
    /// is rebuilt when they grew past [`REBUILD_FACTOR`] times the count after the last build.
    pub fn observe_iterations(
        &mut self,
        iterations: usize,
        free: &[bool],
        step: usize,
    ) -> Result<(), FractureError> {
        if let Engine::Iterative {
            pre: Preconditioner::Multigrid(m),
            ..
        } = self
            && m.policy.observe(iterations)
        {
            m.rebuild(free)
                .map_err(|source| FractureError::Solver { step, source })?;
        }
        Ok(())
    }

    /// Repeats, for a resumed run's replay, the rebuild that a recovered solve made at `step`
    /// (its event's `recovery`: the hierarchy was rebuilt after the first breakdown, whether
    /// the retry then converged or fell back to block-Jacobi).
    pub fn replay_recovery(&mut self, free: &[bool], step: usize) -> Result<(), FractureError> {
        if let Engine::Iterative {
            pre: Preconditioner::Multigrid(m),
            ..
        } = self
        {
            m.rebuild(free)
                .map_err(|source| FractureError::Solver { step, source })?;
        }
        Ok(())
    }

    /// Number of multigrid rebuilds so far (0 for other solvers).
    #[allow(dead_code)]
    pub fn rebuilds(&self) -> usize {
        match self {
            Engine::Iterative {
                pre: Preconditioner::Multigrid(m),
                ..
            } => m.rebuilds,
            _ => 0,
        }
    }

    /// Removes a broken beam and constrains newly floating nodes (`free` already updated),
    /// refreshing what depends on them (only the touched preconditioner blocks).
    pub fn break_beam(
        &mut self,
        lattice: &Lattice,
        b: BeamId,
        floating: &[NodeId],
        free: &[bool],
        step: usize,
    ) -> Result<(), FractureError> {
        self.remove_beams(lattice, &[b], floating, free, step)
    }

    /// Takes the `bridges` out of the solve and constrains the `nodes` of the pieces they
    /// held (`free` already updated): one refresh of the preconditioner for all of them.
    pub fn take_out(
        &mut self,
        lattice: &Lattice,
        bridges: &[BeamId],
        nodes: &[NodeId],
        free: &[bool],
        step: usize,
    ) -> Result<(), FractureError> {
        debug_assert!(
            nodes.is_empty() || !bridges.is_empty(),
            "a piece hangs by a bridge"
        );
        self.remove_beams(lattice, bridges, nodes, free, step)
    }

    /// Removes `beams` from the solve and constrains `nodes` (`free` already updated).
    fn remove_beams(
        &mut self,
        lattice: &Lattice,
        beams: &[BeamId],
        nodes: &[NodeId],
        free: &[bool],
        step: usize,
    ) -> Result<(), FractureError> {
        let wrap = |source| FractureError::Solver { step, source };
        let mut changed = Vec::with_capacity(2 * beams.len() + nodes.len());
        for &b in beams {
            let (lo, hi) = lattice.beam_ends(b);
            changed.extend([lo, hi]);
        }
        changed.extend_from_slice(nodes);
        match self {
            Engine::Iterative { op, pre, .. } => {
                for &b in beams {
                    op.remove_beam(b)?;
                }
                op.constrain_nodes(nodes);
                match pre {
                    Preconditioner::Block(p) => p.update_blocks(op, &changed).map_err(wrap)?,
                    Preconditioner::Jacobi(p) => {
                        for n in &changed {
                            let dofs: [usize; 6] = std::array::from_fn(|c| 6 * n + c);
                            p.update_entries(op, &dofs).map_err(wrap)?;
                        }
                    }
                    Preconditioner::Multigrid(m) => {
                        for &b in beams {
                            m.entries.remove_beam(b)?;
                        }
                        let entries = &m.entries;
                        let rows =
                            |i: usize, cols: &[usize], out: &mut [f64]| entries.row(i, cols, out);
                        if m.amg.update_rows_with(free, &changed, &rows).is_err() {
                            // a frozen hierarchy that no longer fits: build it afresh
                            m.rebuild(free).map_err(wrap)?;
                        }
                    }
                }
            }
            Engine::Direct { csr, .. } => {
                for &b in beams {
                    csr.remove_beam(b)?;
                }
            }
        }
        Ok(())
    }
}
