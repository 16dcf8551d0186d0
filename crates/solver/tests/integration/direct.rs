//! The direct solver: refactorization and degenerate sizes.

use nalgebra_sparse::CsrMatrix;
use solver::DirectSolver;

use super::common::{B, grid_matrix, random_vector, rel_diff, relative_residual};

fn solve(direct: &DirectSolver, b: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; b.len()];
    direct.solve(b, &mut x).expect("direct solve");
    x
}

#[test]
fn refactorize_after_a_value_change_matches_a_fresh_factorization() {
    let mut a = grid_matrix(6, 5, 0.3, 101);
    let b = random_vector(a.nrows(), 102);
    let mut direct = DirectSolver::factorize(&a, None).expect("SPD");
    let before = solve(&direct, &b);
    // A symmetric change of values, same sparsity pattern (the symbolic part is reused).
    for (i, j, v) in a.triplet_iter_mut() {
        if (i / B + j / B).is_multiple_of(3) {
            *v *= 1.01;
        }
    }
    direct.refactorize(&a, None).expect("still SPD");
    let after = solve(&direct, &b);
    assert!(rel_diff(&after, &before) > 1e-8, "the change must matter");
    let fresh = solve(&DirectSolver::factorize(&a, None).expect("SPD"), &b);
    assert_eq!(after, fresh);
    assert!(relative_residual(&a, &after, &b) < 1e-13);
}

#[test]
fn refactorize_with_a_new_mask_matches_a_fresh_factorization() {
    let a = grid_matrix(6, 5, 0.3, 103);
    let b = random_vector(a.nrows(), 104);
    let mut direct = DirectSolver::factorize(&a, None).expect("SPD");
    let mut free = vec![true; a.nrows()];
    free[3 * B..5 * B].fill(false);
    direct.refactorize(&a, Some(&free)).expect("SPD");
    let masked = solve(&direct, &b);
    let fresh = solve(&DirectSolver::factorize(&a, Some(&free)).expect("SPD"), &b);
    assert_eq!(masked, fresh);
    assert_eq!(masked[3 * B..5 * B], b[3 * B..5 * B]);
}

#[test]
fn empty_system_is_solved_trivially() {
    let a = CsrMatrix::<f64>::zeros(0, 0);
    let direct = DirectSolver::factorize(&a, None).expect("empty matrix");
    let mut x: [f64; 0] = [];
    direct.solve(&[], &mut x).expect("empty solve");
    assert_eq!(direct.dim(), 0);
}
