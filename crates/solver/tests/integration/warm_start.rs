//! Warm starts and trivial right-hand sides.

use solver::{BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver};

use super::common::{B, grid_matrix, random_vector, relative_residual};

#[test]
fn warm_start_from_the_exact_solution_takes_at_most_one_iteration() {
    let a = grid_matrix(10, 8, 0.2, 41);
    let b = random_vector(a.nrows(), 42);
    let mut x = vec![0.0; a.nrows()];
    DirectSolver::factorize(&a, None)
        .expect("SPD")
        .solve(&b, &mut x)
        .expect("solve");
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let mut ws = CgWorkspace::new(a.nrows());
    let report = ConjugateGradient::default()
        .solve(&a, &precond, &b, &mut x, &mut ws)
        .expect("converges");
    assert!(report.iterations <= 1, "{} iterations", report.iterations);
}

#[test]
fn warm_start_from_a_near_solution_takes_fewer_iterations_than_a_cold_start() {
    let a = grid_matrix(10, 8, 0.2, 43);
    let b = random_vector(a.nrows(), 44);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let cg = ConjugateGradient::new(CgSettings::default());
    let mut ws = CgWorkspace::new(a.nrows());

    let mut cold = vec![0.0; a.nrows()];
    let cold_report = cg
        .solve(&a, &precond, &b, &mut cold, &mut ws)
        .expect("cold");

    // Perturb the solution by ~1e-6 relative.
    let scale = cold.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let noise = random_vector(a.nrows(), 45);
    let mut warm: Vec<f64> = cold
        .iter()
        .zip(&noise)
        .map(|(x, e)| x + 1e-6 * scale * e)
        .collect();
    let warm_report = cg
        .solve(&a, &precond, &b, &mut warm, &mut ws)
        .expect("warm");
    assert!(warm_report.iterations > 0);
    assert!(
        warm_report.iterations < cold_report.iterations,
        "warm {} vs cold {}",
        warm_report.iterations,
        cold_report.iterations
    );
}

#[test]
fn zero_rhs_gives_zero_solution_without_iterating() {
    let a = grid_matrix(4, 3, 0.2, 46);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let b = vec![0.0; a.nrows()];
    let mut x = random_vector(a.nrows(), 47);
    let mut ws = CgWorkspace::new(a.nrows());
    let report = ConjugateGradient::default()
        .solve(&a, &precond, &b, &mut x, &mut ws)
        .expect("trivial");
    assert_eq!(report.iterations, 0);
    assert_eq!(report.residual_norm, 0.0);
    assert!(x.iter().all(|&v| v == 0.0));
}

#[test]
fn tightening_continues_one_iteration_instead_of_restarting() {
    use solver::Checkpoint;
    let a = grid_matrix(12, 10, 0.05, 47);
    let b = random_vector(a.nrows(), 48);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let mut ws = CgWorkspace::new(a.nrows());
    let tolerances = [1e-4, 1e-7, 1e-10];
    let cg = |tol| {
        ConjugateGradient::new(CgSettings {
            rel_tol: tol,
            max_iter: 10_000,
        })
    };

    // One solve straight to the last tolerance.
    let mut straight = vec![0.0; a.nrows()];
    let one = cg(1e-10)
        .solve(&a, &precond, &b, &mut straight, &mut ws)
        .expect("converges");

    // Restarted solves, one per tolerance.
    let mut restarted = vec![0.0; a.nrows()];
    let restarted_iterations: usize = tolerances
        .iter()
        .map(|&t| {
            cg(t)
                .solve(&a, &precond, &b, &mut restarted, &mut ws)
                .expect("converges")
                .iterations
        })
        .sum();

    // The same tolerances as checkpoints of one continued solve.
    let mut x = vec![0.0; a.nrows()];
    let mut seen = Vec::new();
    let report = cg(tolerances[0])
        .solve_checked(&a, &precond, &b, &mut x, &mut ws, |xi, r| {
            // the iterate handed to the check is the one the report describes
            assert!((relative_residual(&a, xi, &b) - r.relative_residual).abs() < 1e-12);
            seen.push((r.iterations, r.relative_residual));
            match tolerances.get(seen.len()) {
                Some(&t) => Checkpoint::Tighten(t),
                None => Checkpoint::Stop,
            }
        })
        .expect("converges");
    assert_eq!(seen.len(), 3);
    for (&(_, res), &t) in seen.iter().zip(&tolerances) {
        assert!(res <= t, "{res:e} > {t:e}");
    }
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(report.iterations, seen[2].0);
    assert!(relative_residual(&a, &x, &b) <= 1e-10);
    // Continuing costs what one solve to the last tolerance costs, give or take a couple
    // of iterations; restarting costs clearly more.
    assert!(
        report.iterations <= one.iterations + 2,
        "continued {} vs straight {}",
        report.iterations,
        one.iterations
    );
    assert!(
        restarted_iterations > report.iterations + 5,
        "restarted {restarted_iterations} vs continued {}",
        report.iterations
    );
}

#[test]
fn a_bad_tightened_tolerance_is_an_error() {
    use solver::{Checkpoint, SolverError};
    let a = grid_matrix(4, 3, 0.2, 49);
    let b = random_vector(a.nrows(), 50);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let mut ws = CgWorkspace::new(a.nrows());
    let mut x = vec![0.0; a.nrows()];
    let err = ConjugateGradient::default()
        .solve_checked(&a, &precond, &b, &mut x, &mut ws, |_, _| {
            Checkpoint::Tighten(f64::NAN)
        })
        .expect_err("NaN tolerance");
    assert!(
        matches!(err, SolverError::InvalidSettings { .. }),
        "{err:?}"
    );
}
