//! Warm starts and trivial right-hand sides.

use solver::{BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver};

use super::common::{B, grid_matrix, random_vector};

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
