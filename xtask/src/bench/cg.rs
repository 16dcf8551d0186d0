//! Section 3: conjugate gradients from a cold start on intact and damaged lattices.

use std::hint::black_box;

use anyhow::Result;
use beam_fem::BeamParams;
use fracture::lattice_multigrid;
use solver::{
    Amg, BlockJacobi, CgReport, CgSettings, CgWorkspace, ConjugateGradient, Jacobi, LinearOperator,
    Preconditioner, SolverError,
};

use super::Config;
use super::fixtures::{Damage, Problem};
use super::table::{Align, Table, heading, num};
use super::timing::{Timer, with_threads};

/// Relative residual the cold-start solves run to.
const REL_TOL: f64 = 1e-8;
/// Iteration cap of the cold-start solves.
const MAX_ITER: usize = 100_000;

/// The preconditioners of the cold-start benchmark (the section-4 names).
#[derive(Debug, Clone, Copy)]
enum Precond {
    Jacobi,
    BlockJacobi,
    Amg,
}

/// A built preconditioner (AMG keeps the hierarchy; its fine level is the caller's operator).
enum Built {
    Simple(Box<dyn Preconditioner + Send>),
    Amg(Box<Amg>),
}

impl Precond {
    const ALL: [Precond; 3] = [Precond::Jacobi, Precond::BlockJacobi, Precond::Amg];

    fn label(self) -> &'static str {
        match self {
            Precond::Jacobi => "jacobi",
            Precond::BlockJacobi => "block-jacobi",
            Precond::Amg => "amg",
        }
    }

    /// Built for `p` as the breaking loop builds it.
    fn build(self, p: &Problem) -> Result<Built> {
        Ok(match self {
            Precond::Jacobi => Built::Simple(Box::new(Jacobi::new(&p.op)?)),
            Precond::BlockJacobi => Built::Simple(Box::new(BlockJacobi::new(&p.op, 6)?)),
            Precond::Amg => {
                let (_, amg) =
                    lattice_multigrid(&p.lattice, &BeamParams::default(), &p.intact, &p.free)?;
                Built::Amg(Box::new(amg))
            }
        })
    }
}

/// The figures of one timed cold-start solve.
struct ColdSolve {
    /// Outcome of the last timed solve.
    outcome: Result<CgReport, SolverError>,
    /// Median seconds per solve.
    seconds: f64,
}

/// Times cold-start solves (`x = 0`) of `p` with preconditioner `pre`.
fn cold_solve(timer: &Timer, p: &Problem, pre: &dyn Preconditioner, b: &[f64]) -> ColdSolve {
    let cg = ConjugateGradient::new(CgSettings {
        rel_tol: REL_TOL,
        max_iter: MAX_ITER,
    });
    let mut x = vec![0.0; p.dim()];
    let mut work = CgWorkspace::new(p.dim());
    let mut outcome = Err(SolverError::InvalidSettings { reason: "not run" });
    let seconds = timer
        .median(|| {
            x.fill(0.0);
            outcome = cg.solve(&p.op, pre, b, &mut x, &mut work);
            black_box(&x);
        })
        .as_secs_f64();
    ColdSolve { outcome, seconds }
}

/// Median seconds of one constrained operator apply of `p`.
fn apply_time(timer: &Timer, p: &Problem) -> f64 {
    let x = p.test_vector();
    let mut y = vec![0.0; p.dim()];
    timer
        .median(|| {
            p.op.apply(black_box(&x), &mut y);
            black_box(&mut y);
        })
        .as_secs_f64()
}

/// Section 3.
pub fn section(config: &Config) -> Result<String> {
    // Whole solves are long: one warm-up run, and a single timed run once a solve is long.
    let timer = Timer {
        warmup: 1,
        long_reps: 1,
        ..config.timer
    };
    let mut table = Table::new(&[
        ("L", Align::Right),
        ("lattice", Align::Left),
        ("floating nodes", Align::Right),
        ("preconditioner", Align::Left),
        ("threads", Align::Right),
        ("iterations", Align::Right),
        ("solve (ms)", Align::Right),
        ("µs/iteration", Align::Right),
        ("µs/apply", Align::Right),
        ("iteration / apply", Align::Right),
    ]);
    let mut amg_notes = Vec::new();
    for &l in &config.kernel_sizes {
        for damage in Damage::BOTH {
            let p = Problem::new(l, damage)?;
            let b = p.rhs();
            for threads in config.thread_counts() {
                let rows = with_threads(threads, || -> Result<Vec<Vec<String>>> {
                    let amg_notes = &mut amg_notes;
                    let apply = apply_time(&timer, &p);
                    let mut rows = Vec::new();
                    for kind in Precond::ALL {
                        eprintln!(
                            "[bench]   CG L={l} {} {} {threads} thread(s)",
                            damage.label(),
                            kind.label()
                        );
                        let clock = std::time::Instant::now();
                        let built = kind.build(&p)?;
                        let setup = clock.elapsed().as_secs_f64();
                        let solve = match &built {
                            Built::Simple(pre) => cold_solve(&timer, &p, pre.as_ref(), &b),
                            Built::Amg(amg) => {
                                let info = amg.levels();
                                amg_notes.push(format!(
                                    "- L = {l}, {}, {threads} thread(s): setup {} ms, {} levels \
                                     (DOFs {}), V-cycle ≈ {} fine-operator applies, operator \
                                     complexity {}",
                                    damage.label(),
                                    num(setup * 1e3),
                                    info.len(),
                                    info.iter()
                                        .map(|i| i.dofs.to_string())
                                        .collect::<Vec<_>>()
                                        .join(" → "),
                                    num(amg.vcycle_cost()),
                                    num(amg.operator_complexity()),
                                ));
                                cold_solve(&timer, &p, &amg.with_fine(&p.op), &b)
                            }
                        };
                        let (iterations, per_iter) = match &solve.outcome {
                            Ok(r) => (
                                r.iterations.to_string(),
                                solve.seconds / r.iterations.max(1) as f64,
                            ),
                            Err(SolverError::NotConverged { iterations, .. }) => (
                                format!("> {iterations} (not converged)"),
                                solve.seconds / *iterations as f64,
                            ),
                            Err(e) => (format!("failed: {e}"), f64::NAN),
                        };
                        rows.push(vec![
                            l.to_string(),
                            damage.label(),
                            p.floating_count().to_string(),
                            kind.label().into(),
                            threads.to_string(),
                            iterations,
                            num(solve.seconds * 1e3),
                            num(per_iter * 1e6),
                            num(apply * 1e6),
                            num(per_iter / apply),
                        ]);
                    }
                    Ok(rows)
                })??;
                for row in rows {
                    table.push(row);
                }
            }
        }
    }
    Ok(format!(
        "{}Preconditioned CG on the constrained matrix-free operator, from a cold start `x = 0` \
         to `‖b − K x‖ ≤ {REL_TOL:e} ‖b‖` (true residual), `b` the unit-load right-hand side of \
         the open-cube loading. The breaking loop itself starts its first solve from the exact \
         uniform-tension solution, so the intact cold start here is what exposes the \
         conditioning. The damaged lattice has {:.0}% of its beams removed at random, floating \
         clusters (joined to neither loaded plane) found by a breadth-first search and \
         constrained. \"µs/iteration\" = solve time / iterations (it includes the \
         preconditioner, dot products, vector updates and the two true-residual applies); \
         \"iteration / apply\" = that over one constrained operator apply. AMG is built as \
         the breaking loop builds it (`fracture::lattice_multigrid`) and applied with the \
         matrix-free operator as its fine level.\n\n{}\nAMG hierarchies (setup time = assembly \
         of the CSR matrix + hierarchy; V-cycle cost from `Amg::vcycle_cost`, in \
         multiply–adds of the fine CSR operator):\n\n{}\n",
        heading("3. Conjugate gradients (cold start)"),
        100.0 * super::fixtures::DAMAGE_FRACTION,
        table.markdown(),
        amg_notes.join("\n")
    ))
}
