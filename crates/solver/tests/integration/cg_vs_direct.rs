//! CG with each preconditioner agrees with the sparse Cholesky reference.

use nalgebra_sparse::CsrMatrix;
use solver::{
    BlockJacobi, CgReport, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver,
    IdentityPreconditioner, Jacobi, Preconditioner,
};

use super::common::{B, grid_matrix, random_vector, rel_diff, relative_residual};

const TIGHT: CgSettings = CgSettings {
    rel_tol: 1e-13,
    max_iter: 20_000,
};

fn direct_solution(a: &CsrMatrix<f64>, b: &[f64]) -> Vec<f64> {
    let direct = DirectSolver::factorize(a, None).expect("SPD test matrix");
    let mut x = vec![0.0; b.len()];
    direct.solve(b, &mut x).expect("direct solve");
    // The reference must itself be accurate.
    assert!(relative_residual(a, &x, b) < 1e-13);
    x
}

fn cg_solution<P: Preconditioner>(a: &CsrMatrix<f64>, p: &P, b: &[f64]) -> (Vec<f64>, CgReport) {
    let mut x = vec![0.0; b.len()];
    let mut ws = CgWorkspace::new(b.len());
    let report = ConjugateGradient::new(TIGHT)
        .solve(a, p, b, &mut x, &mut ws)
        .expect("CG converges on an SPD matrix");
    (x, report)
}

fn check_agreement<P: Preconditioner>(a: &CsrMatrix<f64>, p: &P, seed: u64) -> CgReport {
    let b = random_vector(a.nrows(), seed);
    let reference = direct_solution(a, &b);
    let (x, report) = cg_solution(a, p, &b);
    let diff = rel_diff(&x, &reference);
    assert!(diff <= 1e-9, "{}: relative difference {diff:e}", p.name());
    assert!(report.iterations > 0);
    assert!(report.relative_residual <= TIGHT.rel_tol);
    // The reported residual is the true one.
    let independent = relative_residual(a, &x, &b);
    assert!(
        (independent - report.relative_residual).abs() <= 1e-14,
        "{independent:e}"
    );
    report
}

#[test]
fn identity_cg_matches_direct_on_a_chain() {
    let a = grid_matrix(40, 1, 0.5, 1);
    check_agreement(&a, &IdentityPreconditioner, 10);
}

#[test]
fn jacobi_cg_matches_direct_on_a_grid() {
    let a = grid_matrix(12, 10, 0.5, 2);
    check_agreement(&a, &Jacobi::new(&a).expect("positive diagonal"), 11);
}

#[test]
fn block_jacobi_cg_matches_direct_on_a_grid() {
    let a = grid_matrix(12, 10, 0.5, 3);
    check_agreement(&a, &BlockJacobi::new(&a, B).expect("SPD blocks"), 12);
}

#[test]
fn block_jacobi_cg_matches_direct_on_an_ill_conditioned_grid() {
    // Supports only along one edge: a cantilevered plate, like a lattice clamped at one face.
    let (nx, ny) = (10, 8);
    let edges = super::common::grid_edges(nx, ny);
    let a = super::common::block_laplacian(nx * ny, &edges, (0..ny).map(|y| y * nx), 1.0, 4);
    check_agreement(&a, &BlockJacobi::new(&a, B).expect("SPD blocks"), 13);
}

#[test]
fn block_jacobi_needs_fewer_iterations_than_jacobi_and_identity() {
    let a = grid_matrix(12, 10, 0.05, 5);
    let identity = check_agreement(&a, &IdentityPreconditioner, 14);
    let jacobi = check_agreement(&a, &Jacobi::new(&a).expect("positive diagonal"), 14);
    let block = check_agreement(&a, &BlockJacobi::new(&a, B).expect("SPD blocks"), 14);
    assert!(
        block.iterations < jacobi.iterations && jacobi.iterations <= identity.iterations,
        "iterations: block {} jacobi {} identity {}",
        block.iterations,
        jacobi.iterations,
        identity.iterations
    );
}
