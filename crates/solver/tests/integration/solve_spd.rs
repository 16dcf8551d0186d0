//! `SolveSpd`: CG and the direct solver behind one interface.

use solver::{
    BlockJacobi, CgSettings, CgSolver, DirectSolver, Masked, Preconditioner, SolveReport, SolveSpd,
};

use super::common::{B, grid_matrix, random_vector, rel_diff};

#[test]
fn cg_and_direct_agree_behind_the_trait() {
    let a = grid_matrix(8, 6, 0.3, 81);
    let b = random_vector(a.nrows(), 82);
    let settings = CgSettings {
        rel_tol: 1e-13,
        ..CgSettings::default()
    };
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let mut solvers: Vec<Box<dyn SolveSpd + '_>> = vec![
        Box::new(CgSolver::new(&a, precond, settings).expect("dims")),
        Box::new(DirectSolver::factorize(&a, None).expect("SPD")),
    ];
    let mut solutions = Vec::new();
    for solver in &mut solvers {
        assert_eq!(solver.dim(), a.nrows());
        let mut x = vec![0.0; a.nrows()];
        let report = solver.solve(&b, &mut x).expect("solve");
        match report {
            SolveReport::Iterative(r) => assert!(r.iterations > 0 && report.iterations() > 0),
            SolveReport::Direct => assert_eq!(report.iterations(), 0),
        }
        solutions.push(x);
    }
    assert!(rel_diff(&solutions[0], &solutions[1]) <= 1e-9);
}

#[test]
fn cg_solver_follows_an_updated_owned_operator() {
    // The fracture-loop pattern: the masked operator owns the stiffness matrix, values are
    // changed in place, the preconditioner is refreshed, the next solve is warm-started.
    let a = grid_matrix(8, 6, 0.3, 83);
    let n = a.nrows();
    let mut free = vec![true; n];
    free[..B].fill(false);
    let b = {
        let mut b = random_vector(n, 84);
        b[..B].fill(0.0);
        b
    };
    let op = Masked::new(a, &free).expect("mask");
    let precond = BlockJacobi::new(&op, B).expect("SPD blocks");
    let settings = CgSettings {
        rel_tol: 1e-12,
        ..CgSettings::default()
    };
    let mut cg = CgSolver::new(op, precond, settings).expect("dims");
    let mut x = vec![0.0; n];
    let first = cg.solve_cg(&b, &mut x).expect("first solve");

    // Weaken the coupling between nodes 9 and 10 to 1 % and stiffen their diagonal blocks
    // (A + its own diagonal blocks there: still SPD), as a local change of a lattice does.
    let nodes = [9, 10];
    for (r, c, v) in cg.operator_mut().inner_mut().triplet_iter_mut() {
        if nodes.contains(&(r / B)) && nodes.contains(&(c / B)) {
            *v *= if r / B == c / B { 2.0 } else { 0.01 };
        }
    }
    // Only the two touched blocks are updated: the preconditioner must then equal one built
    // afresh from the changed operator, bit for bit (it would not if the update skipped them,
    // as the diagonal blocks changed).
    let (op, precond) = cg.parts_mut();
    let r = random_vector(n, 85);
    let mut stale = vec![0.0; n];
    precond.apply(&r, &mut stale);
    precond.update_blocks(&*op, &nodes).expect("SPD blocks");
    let fresh = BlockJacobi::new(&*op, B).expect("SPD blocks");
    let (mut z_updated, mut z_fresh) = (vec![0.0; n], vec![0.0; n]);
    precond.apply(&r, &mut z_updated);
    fresh.apply(&r, &mut z_fresh);
    assert_eq!(z_updated, z_fresh);
    assert_ne!(z_updated, stale, "the change must reach the preconditioner");
    let second = cg.solve_cg(&b, &mut x).expect("second solve");
    assert!(second.iterations > 0);
    assert!(second.iterations < first.iterations + 50);

    let (op, _) = cg.into_parts();
    let updated = op.into_inner();
    let mut reference = vec![0.0; n];
    DirectSolver::factorize(&updated, Some(&free))
        .expect("SPD")
        .solve(&b, &mut reference)
        .expect("solve");
    assert!(rel_diff(&x, &reference) <= 1e-8);
}
