//! Dirichlet constraints through `Masked` and through the direct solver's mask.

use nalgebra_sparse::{CooMatrix, CsrMatrix};
use solver::{
    BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver, Jacobi, LinearOperator,
    Masked, copy_constrained,
};

use super::common::{B, bits, block_laplacian, grid_edges, random_vector, rel_diff};

/// A clamped plate: a block Laplacian with no supports at all (singular on its own), with
/// the nodes of the left column constrained, plus a few scattered constrained DOFs.
fn clamped_plate(nx: usize, ny: usize, seed: u64) -> (CsrMatrix<f64>, Vec<bool>) {
    let a = block_laplacian(nx * ny, &grid_edges(nx, ny), [], 0.0, seed);
    let mut free = vec![true; a.nrows()];
    for y in 0..ny {
        let node = y * nx;
        for r in 0..B {
            free[node * B + r] = false;
        }
    }
    for dof in [B * (nx + 3) + 2, B * (2 * nx + 5) + 4, a.nrows() - 1] {
        free[dof] = false;
    }
    (a, free)
}

/// The reduced matrix `K_ff` built independently: keep free rows and columns, renumbered.
fn reduced(a: &CsrMatrix<f64>, free: &[bool]) -> (CsrMatrix<f64>, Vec<usize>) {
    let free_dofs: Vec<usize> = (0..a.nrows()).filter(|&i| free[i]).collect();
    let mut new_index = vec![usize::MAX; a.nrows()];
    for (k, &i) in free_dofs.iter().enumerate() {
        new_index[i] = k;
    }
    let m = free_dofs.len();
    let mut coo = CooMatrix::new(m, m);
    for (i, j, v) in a.triplet_iter() {
        if free[i] && free[j] {
            coo.push(new_index[i], new_index[j], *v);
        }
    }
    (CsrMatrix::from(&coo), free_dofs)
}

/// Right-hand side with `b_c = 0` on constrained DOFs.
fn masked_rhs(free: &[bool], seed: u64) -> Vec<f64> {
    let mut b = random_vector(free.len(), seed);
    for (bi, &f) in b.iter_mut().zip(free) {
        if !f {
            *bi = 0.0;
        }
    }
    b
}

#[test]
fn masked_cg_leaves_constrained_entries_bit_identical() {
    let (a, free) = clamped_plate(8, 6, 21);
    let op = Masked::new(&a, &free).expect("mask length");
    let precond = BlockJacobi::new(&op, B).expect("masked blocks are SPD");
    // Constrained entries of x and b hold the same odd values; CG must not touch them.
    let mut b = random_vector(a.nrows(), 22);
    let mut x = vec![0.0; a.nrows()];
    for i in (0..a.nrows()).filter(|&i| !free[i]) {
        x[i] = 0.1 + i as f64 * 1e-3;
        b[i] = x[i];
    }
    let x0 = x.clone();
    let mut ws = CgWorkspace::new(a.nrows());
    let report = ConjugateGradient::default()
        .solve(&op, &precond, &b, &mut x, &mut ws)
        .expect("masked system is SPD");
    assert!(report.iterations > 0);
    for i in (0..a.nrows()).filter(|&i| !free[i]) {
        assert_eq!(
            x[i].to_bits(),
            x0[i].to_bits(),
            "constrained DOF {i} changed"
        );
        assert_eq!(x[i].to_bits(), b[i].to_bits());
    }
}

#[test]
fn masked_solution_equals_direct_solve_of_the_reduced_system() {
    let (a, free) = clamped_plate(8, 6, 23);
    let b = masked_rhs(&free, 24);
    let op = Masked::new(&a, &free).expect("mask length");
    let mut x = vec![0.0; a.nrows()];
    let mut ws = CgWorkspace::new(a.nrows());
    let settings = CgSettings {
        rel_tol: 1e-13,
        ..CgSettings::default()
    };
    let precond = Jacobi::new(&op).expect("masked diagonal is positive");
    ConjugateGradient::new(settings)
        .solve(&op, &precond, &b, &mut x, &mut ws)
        .expect("masked system is SPD");

    let (k_ff, free_dofs) = reduced(&a, &free);
    let b_f: Vec<f64> = free_dofs.iter().map(|&i| b[i]).collect();
    let mut u_f = vec![0.0; b_f.len()];
    DirectSolver::factorize(&k_ff, None)
        .expect("K_ff is SPD")
        .solve(&b_f, &mut u_f)
        .expect("direct solve");
    let x_f: Vec<f64> = free_dofs.iter().map(|&i| x[i]).collect();
    let diff = rel_diff(&x_f, &u_f);
    assert!(diff <= 1e-9, "CG vs reduced direct: {diff:e}");

    // The direct solver's own mask gives the same system.
    let mut x_direct = vec![0.0; a.nrows()];
    DirectSolver::factorize(&a, Some(&free))
        .expect("masked matrix is SPD")
        .solve(&b, &mut x_direct)
        .expect("direct solve");
    let x_direct_f: Vec<f64> = free_dofs.iter().map(|&i| x_direct[i]).collect();
    assert!(rel_diff(&x_direct_f, &u_f) <= 1e-12);
    for i in (0..a.nrows()).filter(|&i| !free[i]) {
        assert_eq!(x_direct[i], b[i]);
    }
}

#[test]
fn prescribed_displacements_match_the_reduced_system() {
    // K_ff u_f = f_f − K_fc u_c, with u_c = 0.01 on every constrained DOF.
    let (a, free) = clamped_plate(7, 5, 25);
    let n = a.nrows();
    let f = random_vector(n, 26);
    let u_c = 0.01;
    let mut u = vec![0.0; n];
    for i in (0..n).filter(|&i| !free[i]) {
        u[i] = u_c;
    }
    let op = Masked::new(&a, &free).expect("mask length");
    let mut b = vec![0.0; n];
    op.rhs_with_prescribed(&f, &u, &mut b).expect("lengths");

    // Cold start that satisfies x_c = b_c.
    let mut x = vec![0.0; n];
    copy_constrained(&free, &b, &mut x);
    let mut ws = CgWorkspace::new(n);
    let settings = CgSettings {
        rel_tol: 1e-13,
        ..CgSettings::default()
    };
    let precond = BlockJacobi::new(&op, B).expect("SPD blocks");
    ConjugateGradient::new(settings)
        .solve(&op, &precond, &b, &mut x, &mut ws)
        .expect("converges");

    // Independent reduced system: b_f = f_f − Σ_c K_fc u_c.
    let (k_ff, free_dofs) = reduced(&a, &free);
    let mut rhs = vec![0.0; n];
    for (i, j, v) in a.triplet_iter() {
        if free[i] && !free[j] {
            rhs[i] -= v * u_c;
        }
    }
    let b_f: Vec<f64> = free_dofs.iter().map(|&i| f[i] + rhs[i]).collect();
    let mut u_f = vec![0.0; b_f.len()];
    DirectSolver::factorize(&k_ff, None)
        .expect("K_ff is SPD")
        .solve(&b_f, &mut u_f)
        .expect("direct solve");
    let x_f: Vec<f64> = free_dofs.iter().map(|&i| x[i]).collect();
    assert!(rel_diff(&x_f, &u_f) <= 1e-9);
    for i in (0..n).filter(|&i| !free[i]) {
        assert_eq!(x[i], u_c);
    }
}

/// An operator with only the required trait methods, so `Masked` uses the provided
/// (scratch-buffer) masked product and block extraction.
struct Plain<'a>(&'a CsrMatrix<f64>);

impl LinearOperator for Plain<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.0.apply(x, y)
    }
    fn diagonal(&self, out: &mut [f64]) {
        self.0.diagonal(out)
    }
    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        self.0.diagonal_blocks(block, out)
    }
}

#[test]
fn fused_and_generic_masked_products_agree_with_the_definition() {
    let (a, free) = clamped_plate(6, 4, 27);
    let n = a.nrows();
    let x = random_vector(n, 28);
    // Definition: y = P A P x + (I − P) x.
    let px: Vec<f64> = x
        .iter()
        .zip(&free)
        .map(|(&v, &f)| if f { v } else { 0.0 })
        .collect();
    let apx = super::common::matvec(&a, &px);
    let expected: Vec<f64> = (0..n)
        .map(|i| if free[i] { apx[i] } else { x[i] })
        .collect();

    let mut fused = vec![0.0; n];
    Masked::new(&a, &free).expect("mask").apply(&x, &mut fused);
    let mut generic = vec![0.0; n];
    let plain = Plain(&a);
    let generic_op = Masked::new(&plain, &free).expect("mask");
    generic_op.apply(&x, &mut generic);
    assert!(rel_diff(&fused, &expected) <= 1e-14);
    assert_eq!(fused, generic);

    // Diagonal and blocks: identity rows/columns on constrained DOFs, A elsewhere.
    let fused_op = Masked::new(&a, &free).expect("mask");
    let mut diag = vec![0.0; n];
    fused_op.diagonal(&mut diag);
    let mut blocks = vec![0.0; n * B];
    fused_op.diagonal_blocks(B, &mut blocks);
    let mut generic_blocks = vec![0.0; n * B];
    generic_op.diagonal_blocks(B, &mut generic_blocks);
    assert_eq!(blocks, generic_blocks);
    for k in 0..n / B {
        let mut single = vec![0.0; B * B];
        fused_op.diagonal_block(B, k, &mut single);
        assert_eq!(single, blocks[k * B * B..(k + 1) * B * B]);
        generic_op.diagonal_block(B, k, &mut single);
        assert_eq!(single, blocks[k * B * B..(k + 1) * B * B]);
        for r in 0..B {
            for c in 0..B {
                let (i, j) = (k * B + r, k * B + c);
                let value = blocks[k * B * B + r * B + c];
                let expected = if free[i] && free[j] {
                    a.get_entry(i, j).map_or(0.0, |e| e.into_value())
                } else if i == j {
                    1.0
                } else {
                    0.0
                };
                assert_eq!(value, expected, "block {k} entry ({r}, {c})");
            }
        }
    }
    for i in 0..n {
        assert_eq!(diag[i], blocks[(i / B) * B * B + (i % B) * B + i % B]);
    }
}

#[test]
fn masking_out_a_floating_cluster_makes_the_system_solvable() {
    // Two disconnected chains; the second has no support and is singular.
    let nodes = 10;
    let mut edges: Vec<(usize, usize)> = (0..4).map(|i| (i, i + 1)).collect();
    edges.extend((5..9).map(|i| (i, i + 1)));
    let a = block_laplacian(nodes, &edges, [0], 1.0, 29);
    let b = random_vector(a.nrows(), 30);
    assert!(DirectSolver::factorize(&a, None).is_err());
    let free: Vec<bool> = (0..a.nrows()).map(|i| i < 5 * B).collect();
    let mut b_masked = b.clone();
    b_masked[5 * B..].fill(0.0);
    let direct = DirectSolver::factorize(&a, Some(&free)).expect("floating cluster masked");
    let mut x = vec![1.0; a.nrows()];
    direct.solve(&b_masked, &mut x).expect("solve");
    assert!(x[5 * B..].iter().all(|&v| v == 0.0));
    assert_eq!(bits(&x[5 * B..]), bits(&b_masked[5 * B..]));
}
