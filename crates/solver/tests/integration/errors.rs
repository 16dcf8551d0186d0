//! Every failure is reported as an error, never as a silently wrong result.

use nalgebra_sparse::{CooMatrix, CsrMatrix};
use solver::{
    BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver, IdentityPreconditioner,
    Jacobi, LinearOperator, Preconditioner, SolverError,
};

use super::common::{B, block_laplacian, cube_edges, grid_matrix, random_vector};

fn diagonal_matrix(d: &[f64]) -> CsrMatrix<f64> {
    let mut coo = CooMatrix::new(d.len(), d.len());
    for (i, &v) in d.iter().enumerate() {
        coo.push(i, i, v);
    }
    CsrMatrix::from(&coo)
}

#[test]
fn tiny_iteration_cap_reports_not_converged() {
    let a = grid_matrix(10, 8, 0.05, 51);
    let b = random_vector(a.nrows(), 52);
    let mut x = vec![0.0; a.nrows()];
    let mut ws = CgWorkspace::new(a.nrows());
    let settings = CgSettings {
        rel_tol: 1e-10,
        max_iter: 3,
    };
    let err = ConjugateGradient::new(settings)
        .solve(&a, &IdentityPreconditioner, &b, &mut x, &mut ws)
        .expect_err("3 iterations cannot reach 1e-10");
    match err {
        SolverError::NotConverged {
            iterations,
            relative_residual,
        } => {
            assert_eq!(iterations, 3);
            assert!(relative_residual > 1e-10 && relative_residual < 1.0);
        }
        other => panic!("unexpected error {other:?}"),
    }
}

#[test]
fn indefinite_matrix_reports_breakdown() {
    // Hand-checked: iteration 1 has pᵀAp = 2, iteration 2 has pᵀAp = −24.
    let a = diagonal_matrix(&[1.0, 1.0, 1.0, -1.0]);
    let b = [1.0; 4];
    let mut x = [0.0; 4];
    let mut ws = CgWorkspace::new(4);
    let err = ConjugateGradient::default()
        .solve(&a, &IdentityPreconditioner, &b, &mut x, &mut ws)
        .expect_err("indefinite");
    match err {
        SolverError::Breakdown {
            iterations,
            quantity,
            value,
        } => {
            assert_eq!(iterations, 2);
            assert_eq!(quantity, "pᵀAp");
            assert_eq!(value, -24.0);
        }
        other => panic!("unexpected error {other:?}"),
    }
}

/// `z = −r`: negative definite.
struct Negating;

impl Preconditioner for Negating {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        for (zi, ri) in z.iter_mut().zip(r) {
            *zi = -ri;
        }
    }
    fn dim(&self) -> Option<usize> {
        None
    }
    fn name(&self) -> &str {
        "negating"
    }
}

#[test]
fn indefinite_preconditioner_reports_breakdown() {
    let a = grid_matrix(3, 2, 1.0, 53);
    let b = random_vector(a.nrows(), 54);
    let mut x = vec![0.0; a.nrows()];
    let mut ws = CgWorkspace::new(a.nrows());
    let err = ConjugateGradient::default()
        .solve(&a, &Negating, &b, &mut x, &mut ws)
        .expect_err("negative definite preconditioner");
    assert!(
        matches!(
            err,
            SolverError::Breakdown {
                iterations: 0,
                quantity: "rᵀz",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn non_finite_rhs_reports_non_finite() {
    let a = grid_matrix(3, 2, 1.0, 55);
    let mut b = random_vector(a.nrows(), 56);
    b[7] = f64::NAN;
    let mut x = vec![0.0; a.nrows()];
    let mut ws = CgWorkspace::new(a.nrows());
    let err = ConjugateGradient::default()
        .solve(&a, &IdentityPreconditioner, &b, &mut x, &mut ws)
        .expect_err("NaN in b");
    assert_eq!(err, SolverError::NonFinite { iterations: 0 });
}

#[test]
fn wrong_lengths_report_dimension_mismatch() {
    let a = grid_matrix(3, 2, 1.0, 57);
    let n = a.nrows();
    let b = vec![1.0; n];
    let mut x = vec![0.0; n];
    let cg = ConjugateGradient::default();
    let mut small = CgWorkspace::new(n - 1);
    assert_eq!(
        cg.solve(&a, &IdentityPreconditioner, &b, &mut x, &mut small),
        Err(SolverError::DimensionMismatch {
            expected: n,
            found: n - 1
        })
    );
    let mut ws = CgWorkspace::new(n);
    let mut short_x = vec![0.0; n + 2];
    assert_eq!(
        cg.solve(&a, &IdentityPreconditioner, &b, &mut short_x, &mut ws),
        Err(SolverError::DimensionMismatch {
            expected: n,
            found: n + 2
        })
    );
    let other = grid_matrix(2, 2, 1.0, 58);
    let jacobi = Jacobi::new(&other).expect("positive diagonal");
    assert_eq!(
        cg.solve(&a, &jacobi, &b, &mut x, &mut ws),
        Err(SolverError::DimensionMismatch {
            expected: n,
            found: other.nrows()
        })
    );
}

#[test]
fn negative_tolerance_is_rejected() {
    let a = grid_matrix(2, 1, 1.0, 59);
    let b = vec![1.0; a.nrows()];
    let mut x = vec![0.0; a.nrows()];
    let mut ws = CgWorkspace::new(a.nrows());
    let settings = CgSettings {
        rel_tol: -1.0,
        max_iter: 10,
    };
    let err = ConjugateGradient::new(settings)
        .solve(&a, &IdentityPreconditioner, &b, &mut x, &mut ws)
        .expect_err("negative tolerance");
    assert!(matches!(err, SolverError::InvalidSettings { .. }));
}

#[test]
fn jacobi_rejects_a_zero_diagonal_entry_and_names_it() {
    let a = diagonal_matrix(&[2.0, 1.0, 0.0, 3.0, -1.0]);
    assert_eq!(
        Jacobi::new(&a),
        Err(SolverError::InvalidDiagonal {
            index: 2,
            value: 0.0
        })
    );
    let message = Jacobi::new(&a).expect_err("zero diagonal").to_string();
    assert!(message.contains("diagonal entry 2"), "{message}");
}

#[test]
fn block_jacobi_rejects_a_singular_block_and_names_it() {
    let a = grid_matrix(3, 1, 1.0, 60);
    let mut coo = CooMatrix::new(a.nrows(), a.nrows());
    for (i, j, &v) in a.triplet_iter() {
        // Empty the diagonal block of node 2 entirely.
        let in_block = |k: usize| (2 * B..3 * B).contains(&k);
        if !(in_block(i) && in_block(j)) {
            coo.push(i, j, v);
        }
    }
    let broken = CsrMatrix::from(&coo);
    let err = BlockJacobi::new(&broken, B).expect_err("zero block");
    assert!(
        matches!(
            err,
            SolverError::BlockNotPositiveDefinite {
                block: 2,
                row: 0,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("diagonal block 2"), "{err}");
    assert_eq!(
        BlockJacobi::new(&a, 5).map(|_| ()),
        Err(SolverError::InvalidBlockSize {
            dim: a.nrows(),
            block: 5
        })
    );
}

/// Two disconnected clusters of `nodes_per_cluster` nodes each (chains or grids); the first
/// is supported at node 0, the second floats. Returns the matrix and the first DOF of the
/// floating cluster, plus the same pattern with every node supported.
fn floating_cluster(
    edges_of_one: &[(usize, usize)],
    nodes_per_cluster: usize,
    seed: u64,
) -> (CsrMatrix<f64>, usize, CsrMatrix<f64>) {
    let mut edges = edges_of_one.to_vec();
    edges.extend(
        edges_of_one
            .iter()
            .map(|&(i, j)| (i + nodes_per_cluster, j + nodes_per_cluster)),
    );
    let nodes = 2 * nodes_per_cluster;
    let floating = block_laplacian(nodes, &edges, [0], 1.0, seed);
    let healthy = block_laplacian(nodes, &edges, 0..nodes, 1.0, seed);
    (floating, nodes_per_cluster * B, healthy)
}

fn assert_rejected_in_cluster(a: &CsrMatrix<f64>, first_floating_dof: usize) {
    let err = DirectSolver::factorize(a, None).expect_err("singular matrix");
    match &err {
        SolverError::NotPositiveDefinite { dof: Some(dof), .. } => {
            assert!(
                (first_floating_dof..a.nrows()).contains(dof),
                "DOF {dof} is not in the floating cluster: {err}"
            );
        }
        other => panic!("unexpected error {other:?}"),
    }
    assert!(err.to_string().contains("floating cluster"), "{err}");
}

#[test]
fn direct_solver_rejects_a_floating_chain_naming_one_of_its_dofs() {
    let chain: Vec<(usize, usize)> = (0..4).map(|i| (i, i + 1)).collect();
    let (a, first, healthy) = floating_cluster(&chain, 5, 61);
    assert!(
        !DirectSolver::factorize(&healthy, None)
            .expect("SPD")
            .is_supernodal()
    );
    assert_rejected_in_cluster(&a, first);
}

#[test]
fn direct_solver_rejects_a_floating_cube_naming_one_of_its_dofs() {
    // Large enough for faer to pick its supernodal factorization.
    let n = 6;
    let (a, first, healthy) = floating_cluster(&cube_edges(n), n * n * n, 62);
    assert!(
        DirectSolver::factorize(&healthy, None)
            .expect("SPD")
            .is_supernodal()
    );
    assert_rejected_in_cluster(&a, first);
}

#[test]
fn direct_solver_rejects_a_nearly_floating_cube_by_its_pivot_ratio() {
    // The second cube hangs on a spring of stiffness 1e-12 (the beams have stiffness ~1-10):
    // positive definite in exact arithmetic, and the last pivot of the cube is about the
    // spring stiffness. faer accepts that tiny positive pivot; the pivot-ratio check rejects
    // it (this exercises reading the diagonal of the supernodal factor).
    let n = 6;
    let (a, first, healthy) = floating_cluster(&cube_edges(n), n * n * n, 63);
    assert!(
        DirectSolver::factorize(&healthy, None)
            .expect("SPD")
            .is_supernodal()
    );
    let mut spring = CooMatrix::new(a.nrows(), a.nrows());
    for r in 0..B {
        spring.push(first + r, first + r, 1e-12);
    }
    let a = &a + &CsrMatrix::from(&spring);
    match DirectSolver::factorize(&a, None) {
        Err(SolverError::NotPositiveDefinite {
            dof: Some(dof),
            pivot_ratio: Some(ratio),
        }) => {
            assert!((first..a.nrows()).contains(&dof), "DOF {dof}");
            assert!(ratio > 0.0 && ratio < 1e-12, "{ratio:e}");
        }
        other => panic!("unexpected result {:?}", other.map(|d| d.factor_nnz())),
    }
    let lenient = DirectSolver::factorize_with_pivot_ratio(&a, None, 0.0).expect("accepted");
    let b = random_vector(a.nrows(), 64);
    let mut x = vec![0.0; a.nrows()];
    lenient.solve(&b, &mut x).expect("solve");
}

#[test]
fn direct_solver_rejects_a_numerically_singular_matrix() {
    // Positive but negligible second pivot (about 1e-14 of the diagonal): faer accepts it,
    // the pivot-ratio check does not.
    let mut coo = CooMatrix::new(2, 2);
    for (i, j, v) in [(0, 0, 1.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 1.0 + 1e-14)] {
        coo.push(i, j, v);
    }
    let a = CsrMatrix::from(&coo);
    match DirectSolver::factorize(&a, None) {
        Err(SolverError::NotPositiveDefinite {
            dof: Some(dof),
            pivot_ratio: Some(ratio),
        }) => {
            assert!(dof < 2);
            assert!(ratio > 0.0 && ratio < 1e-12, "{ratio:e}");
        }
        other => panic!("unexpected result {:?}", other.map(|d| d.factor_nnz())),
    }
    // Accepted when the check is switched off.
    assert!(DirectSolver::factorize_with_pivot_ratio(&a, None, 0.0).is_ok());
}

#[test]
fn direct_solver_rejects_an_indefinite_matrix() {
    let a = diagonal_matrix(&[1.0, 2.0, -3.0, 4.0]);
    assert_eq!(
        DirectSolver::factorize(&a, None).map(|_| ()),
        Err(SolverError::NotPositiveDefinite {
            dof: Some(2),
            pivot_ratio: None
        })
    );
    // A constrained indefinite DOF is fine.
    let free = [true, true, false, true];
    let direct = DirectSolver::factorize(&a, Some(&free)).expect("masked SPD");
    let mut x = [0.0; 4];
    direct.solve(&[1.0, 2.0, 5.0, 4.0], &mut x).expect("solve");
    for (xi, expected) in x.iter().zip([1.0, 1.0, 5.0, 1.0]) {
        assert!((xi - expected).abs() <= 1e-15, "{x:?}");
    }
    assert_eq!(x[2], 5.0, "constrained entry copied exactly");
}

#[test]
fn direct_solver_rejects_non_square_and_wrong_lengths() {
    let rect = CsrMatrix::<f64>::zeros(3, 4);
    assert_eq!(
        DirectSolver::factorize(&rect, None).map(|_| ()),
        Err(SolverError::DimensionMismatch {
            expected: 3,
            found: 4
        })
    );
    let a = grid_matrix(2, 1, 1.0, 62);
    let direct = DirectSolver::factorize(&a, None).expect("SPD");
    let mut x = vec![0.0; a.nrows()];
    assert!(matches!(
        direct.solve(&[1.0; 3], &mut x),
        Err(SolverError::DimensionMismatch { .. })
    ));
    assert_eq!(a.dim(), direct.dim());
}
