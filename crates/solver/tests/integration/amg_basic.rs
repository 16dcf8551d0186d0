//! The V-cycle is a symmetric positive definite preconditioner, and CG with it reaches the
//! direct solution.

use solver::{AmgSettings, DirectSolver, Preconditioner};

use super::super::common::{random_vector, rel_diff};
use super::lattice::{Lattice, cg_solve, dot};

/// `xᵀ M y = yᵀ M x` and `xᵀ M x > 0` for random vectors.
fn check_symmetric_positive(amg: &solver::Amg, n: usize, seed: u64) {
    for s in 0..4 {
        let x = random_vector(n, seed + 2 * s);
        let y = random_vector(n, seed + 2 * s + 1);
        let mut mx = vec![0.0; n];
        let mut my = vec![0.0; n];
        amg.apply(&x, &mut mx);
        amg.apply(&y, &mut my);
        let xmy = dot(&x, &my);
        let ymx = dot(&y, &mx);
        let scale = dot(&x, &mx).abs().max(dot(&y, &my).abs());
        assert!(
            (xmy - ymx).abs() <= 1e-12 * scale,
            "not symmetric: xᵀMy = {xmy}, yᵀMx = {ymx}"
        );
        let xmx = dot(&x, &mx);
        assert!(xmx > 0.0, "not positive: xᵀMx = {xmx}");
    }
}

#[test]
fn vcycle_is_symmetric_and_positive_definite() {
    // Two levels (defaults) and four levels (tiny coarse size: automatic aggregation).
    let cases = [
        (8, 0.0, AmgSettings::default(), 2),
        (8, 0.3, AmgSettings::default(), 2),
        (
            9,
            0.2,
            AmgSettings {
                max_coarse_dofs: 12,
                ..AmgSettings::default()
            },
            3,
        ),
        (
            8,
            0.1,
            AmgSettings {
                smoother_degree: 3,
                ..AmgSettings::default()
            },
            2,
        ),
    ];
    for (i, (l, damage, settings, min_levels)) in cases.into_iter().enumerate() {
        let mut lat = Lattice::new(l);
        lat.damage(damage, 11 + i as u64);
        let a = lat.assemble();
        let free = lat.mask();
        let amg = lat.amg_with(&a, &free, settings);
        assert!(
            amg.num_levels() >= min_levels,
            "case {i}: {} levels",
            amg.num_levels()
        );
        check_symmetric_positive(&amg, a.nrows(), 100 + 10 * i as u64);
    }
}

#[test]
fn constrained_entries_pass_through_unchanged() {
    let lat = Lattice::new(6);
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg(&a, &free);
    let r = random_vector(a.nrows(), 7);
    let mut z = vec![0.0; a.nrows()];
    amg.apply(&r, &mut z);
    for i in 0..a.nrows() {
        if !free[i] {
            assert_eq!(z[i], r[i], "constrained DOF {i}");
        }
    }
    // Free entries do not depend on the constrained entries of r.
    let mut r2 = r.clone();
    for i in 0..a.nrows() {
        if !free[i] {
            r2[i] = 123.0;
        }
    }
    let mut z2 = vec![0.0; a.nrows()];
    amg.apply(&r2, &mut z2);
    for i in 0..a.nrows() {
        if free[i] {
            assert_eq!(z[i].to_bits(), z2[i].to_bits());
        }
    }
}

#[test]
fn cg_with_amg_reaches_the_direct_solution() {
    for (l, damage, seed) in [(8, 0.0, 1), (8, 0.25, 2), (10, 0.15, 3)] {
        let mut lat = Lattice::new(l);
        lat.damage(damage, seed);
        let a = lat.assemble();
        let free = lat.mask();
        let (b, x0) = lat.tension_rhs(&a, &free);
        let direct = DirectSolver::factorize(&a, Some(&free)).expect("SPD");
        let mut x_direct = vec![0.0; a.nrows()];
        direct.solve(&b, &mut x_direct).expect("solve");
        let amg = lat.amg(&a, &free);
        let (x, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-12);
        let diff = rel_diff(&x, &x_direct);
        println!("L = {l}, damage {damage}: {iterations} AMG-CG iterations, rel. diff {diff:e}");
        assert!(diff <= 1e-9, "CG vs direct: {diff:e}");
    }
}

#[test]
fn single_level_hierarchy_is_an_exact_solve() {
    let lat = Lattice::new(4);
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg_with(
        &a,
        &free,
        AmgSettings {
            max_levels: 1,
            ..AmgSettings::default()
        },
    );
    assert_eq!(amg.num_levels(), 1);
    let (b, x0) = lat.tension_rhs(&a, &free);
    let (_, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-10);
    assert!(
        iterations <= 2,
        "{iterations} iterations with an exact preconditioner"
    );
}

#[test]
fn reported_costs_are_sensible() {
    let lat = Lattice::new(12);
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg(&a, &free);
    let levels = amg.levels();
    println!("levels: {levels:#?}");
    println!(
        "operator complexity {:.3}, V-cycle cost {:.2} fine applications",
        amg.operator_complexity(),
        amg.vcycle_cost()
    );
    assert_eq!(levels[0].dofs, a.nrows());
    assert!(levels.windows(2).all(|w| w[1].dofs < w[0].dofs / 4));
    assert!(amg.operator_complexity() < 1.5);
    assert!(amg.vcycle_cost() > 4.0 && amg.vcycle_cost() < 8.0);
    // Fine-level λ_max(D⁻¹A) ≤ 2 for two-node elements.
    let lambda = levels[0].lambda_max.expect("smoothed level");
    assert!(lambda > 1.0 && lambda <= 2.0 + 1e-12, "λ_max = {lambda}");
    assert!(amg.name().starts_with("amg("));
}
