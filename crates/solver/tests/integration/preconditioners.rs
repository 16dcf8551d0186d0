//! Preconditioner construction, application and in-place refresh.

use nalgebra_sparse::CsrMatrix;
use solver::{BlockJacobi, Jacobi, LinearOperator, Preconditioner};

use super::common::{B, grid_matrix, random_vector};

/// Multiplies the stiffness of every entry coupling DOFs of nodes `i` and `j` (both
/// diagonal blocks and the off-diagonal ones) by `factor`: a damaged beam.
fn weaken_between(a: &mut CsrMatrix<f64>, i: usize, j: usize, factor: f64) {
    let nodes = [i, j];
    for (r, c, v) in a.triplet_iter_mut() {
        if nodes.contains(&(r / B)) && nodes.contains(&(c / B)) {
            *v *= factor;
        }
    }
}

#[test]
fn block_jacobi_applies_the_exact_inverse_of_each_block() {
    let a = grid_matrix(4, 3, 0.3, 71);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    assert_eq!(precond.name(), "block-jacobi(6)");
    assert_eq!(precond.dim(), Some(a.nrows()));
    let r = random_vector(a.nrows(), 72);
    let mut z = vec![0.0; a.nrows()];
    precond.apply(&r, &mut z);
    let mut blocks = vec![0.0; a.nrows() * B];
    a.diagonal_blocks(B, &mut blocks);
    for k in 0..a.nrows() / B {
        for row in 0..B {
            let az: f64 = (0..B)
                .map(|c| blocks[k * B * B + row * B + c] * z[k * B + c])
                .sum();
            assert!((az - r[k * B + row]).abs() <= 1e-12, "block {k} row {row}");
        }
    }
}

#[test]
fn jacobi_applies_the_inverse_diagonal() {
    let a = grid_matrix(4, 3, 0.3, 73);
    let precond = Jacobi::new(&a).expect("positive diagonal");
    let r = random_vector(a.nrows(), 74);
    let mut z = vec![0.0; a.nrows()];
    precond.apply(&r, &mut z);
    let mut d = vec![0.0; a.nrows()];
    a.diagonal(&mut d);
    for i in 0..a.nrows() {
        assert!((z[i] * d[i] - r[i]).abs() <= 1e-14 * r[i].abs().max(1.0));
    }
}

#[test]
fn partial_block_update_equals_a_full_rebuild() {
    let mut a = grid_matrix(5, 4, 0.3, 75);
    let mut precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let before = precond.clone();
    weaken_between(&mut a, 6, 7, 0.25);
    precond.update_blocks(&a, &[6, 7]).expect("still SPD");
    assert_ne!(precond, before, "the update must change something");
    let rebuilt = BlockJacobi::new(&a, B).expect("SPD blocks");
    assert_eq!(precond, rebuilt);

    // Same through explicit block values.
    let mut by_values = before.clone();
    let mut block = vec![0.0; B * B];
    for k in [6, 7] {
        a.diagonal_block(B, k, &mut block);
        by_values.update_block(k, &block).expect("SPD block");
    }
    assert_eq!(by_values, rebuilt);

    // And a full in-place update.
    let mut full = before;
    full.update(&a).expect("SPD blocks");
    assert_eq!(full, rebuilt);
}

#[test]
fn partial_jacobi_update_equals_a_full_rebuild() {
    let mut a = grid_matrix(5, 4, 0.3, 76);
    let mut precond = Jacobi::new(&a).expect("positive diagonal");
    weaken_between(&mut a, 3, 8, 0.5);
    let changed: Vec<usize> = (3 * B..4 * B).chain(8 * B..9 * B).collect();
    precond.update_entries(&a, &changed).expect("positive");
    assert_eq!(precond, Jacobi::new(&a).expect("positive diagonal"));
}

#[test]
fn refresh_through_the_trait_object_matches_update() {
    let mut a = grid_matrix(4, 4, 0.3, 77);
    let mut boxed: Box<dyn Preconditioner + Send> =
        Box::new(BlockJacobi::new(&a, B).expect("SPD blocks"));
    weaken_between(&mut a, 0, 1, 0.1);
    boxed.refresh(&a).expect("SPD blocks");
    let r = random_vector(a.nrows(), 78);
    let (mut z1, mut z2) = (vec![0.0; a.nrows()], vec![0.0; a.nrows()]);
    boxed.apply(&r, &mut z1);
    BlockJacobi::new(&a, B).expect("SPD").apply(&r, &mut z2);
    assert_eq!(z1, z2);
}
