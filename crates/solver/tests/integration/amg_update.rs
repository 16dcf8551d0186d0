//! Incremental updates after broken beams reproduce a Galerkin recomputation with the same
//! prolongators; floating nodes are constrained on the fly; rebuilds.

use solver::{Amg, DirectSolver, Preconditioner, rigid_body_modes_3d};

use super::super::common::{bits, random_vector, rel_diff};
use super::lattice::{B, Lattice, cg_solve, matrix_rel_diff, node};

/// Every level operator and the V-cycle of `a` agree with those of `b` to `tol`.
fn assert_same_hierarchy(a: &Amg, b: &Amg, n: usize, tol: f64) {
    assert_eq!(a.num_levels(), b.num_levels());
    for l in 0..a.num_levels() {
        let d = matrix_rel_diff(
            a.level_operator(l).expect("level"),
            b.level_operator(l).expect("level"),
        );
        assert!(d <= tol, "level {l} operators differ by {d:e}");
    }
    for s in 0..3 {
        let r = random_vector(n, 40 + s);
        let mut za = vec![0.0; n];
        let mut zb = vec![0.0; n];
        a.apply(&r, &mut za);
        b.apply(&r, &mut zb);
        let d = rel_diff(&za, &zb);
        assert!(d <= tol, "V-cycles differ by {d:e}");
    }
}

#[test]
fn incremental_update_equals_recomputation_with_the_same_prolongators() {
    let mut lat = Lattice::new(9);
    lat.damage(0.1, 3);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut amg = lat.amg(&a0, &free0);
    assert!(amg.num_levels() >= 2);
    let coarse_before = amg.level_operator(1).expect("coarse").clone();
    // Break beams one at a time, updating after each.
    let (a, free, _) = lat.break_every(53, 8, &mut amg);
    let changed = matrix_rel_diff(amg.level_operator(1).expect("coarse"), &coarse_before);
    assert!(
        changed > 1e-6,
        "the update did not change the coarse operator"
    );
    // Reference: the original hierarchy, operators recomputed from scratch.
    let mut reference = lat_amg_for(&lat, &a0, &free0);
    reference.recompute_operators(&a, &free).expect("recompute");
    assert_same_hierarchy(&amg, &reference, a.nrows(), 1e-12);
    // The fine level holds exactly the new masked matrix.
    let fine = amg.level_operator(0).expect("fine");
    for ((i, j, v), w) in a.triplet_iter().zip(fine.values()) {
        let expected = if free[i] && free[j] { *v } else { 0.0 };
        assert_eq!(expected.to_bits(), w.to_bits(), "fine entry ({i}, {j})");
    }
    // And it still preconditions well.
    let (b, x0) = lat.tension_rhs(&a, &free);
    let (_, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
    println!("after 8 incremental updates: {iterations} AMG-CG iterations");
    assert!(iterations <= 30, "{iterations} iterations");
}

#[test]
fn incremental_update_of_smoothed_coarse_levels_reaches_the_vcycle() {
    // A small coarsest level: the updates run through a smoothed coarse level, whose
    // operator the V-cycle applies from its own grouped copy.
    let settings = solver::AmgSettings {
        max_coarse_dofs: 40,
        ..solver::AmgSettings::default()
    };
    let mut lat = Lattice::new(10);
    lat.damage(0.1, 4);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut amg = lat.amg_with(&a0, &free0, settings);
    assert!(amg.num_levels() >= 3, "{} levels", amg.num_levels());
    let (a, free, _) = lat.break_every(37, 12, &mut amg);
    let mut reference = lat.amg_with(&a0, &free0, settings);
    reference.recompute_operators(&a, &free).expect("recompute");
    assert_same_hierarchy(&amg, &reference, a.nrows(), 1e-12);
}

/// A hierarchy built from `a`, `free` with the default settings (the one `lat.amg` gives).
fn lat_amg_for(lat: &Lattice, a: &nalgebra_sparse::CsrMatrix<f64>, free: &[bool]) -> Amg {
    lat.amg(a, free)
}

#[test]
fn floating_node_is_constrained_by_an_update() {
    let l = 9;
    let mut lat = Lattice::new(l);
    lat.damage(0.05, 8);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut amg = lat.amg(&a0, &free0);
    let original = amg.clone();
    // Break every beam of an interior node, one update per beam; the last one leaves the
    // node floating and the mask constrains it.
    let n = node(l, 4, 4, 4);
    let mut a;
    let mut free = free0.clone();
    for b in lat.incident(n) {
        if !lat.intact[b] {
            continue;
        }
        lat.intact[b] = false;
        a = lat.assemble();
        free = lat.mask();
        let (lo, hi, _) = lat.beams[b];
        amg.update_rows(&a, &free, &[lo, hi]).expect("update");
    }
    assert!(
        free[B * n..B * n + B].iter().all(|f| !f),
        "node is floating"
    );
    // A floating pair: break the beams around two neighbouring nodes, and tell the update
    // nothing about the pair itself (its mask change is detected).
    let (p, q) = (node(l, 2, 6, 3), node(l, 3, 6, 3));
    let pair_beam = lat.beam(p, 0);
    let mut ends = Vec::new();
    for b in lat.incident(p).into_iter().chain(lat.incident(q)) {
        if b != pair_beam && lat.intact[b] {
            lat.intact[b] = false;
            let (lo, hi, _) = lat.beams[b];
            ends.extend([lo, hi]);
        }
    }
    a = lat.assemble();
    free = lat.mask();
    assert!(!free[B * p] && !free[B * q], "pair is floating");
    let ends: Vec<usize> = ends.into_iter().filter(|&e| e != p && e != q).collect();
    amg.update_rows(&a, &free, &ends).expect("update");
    // Same as recomputing with the original prolongators.
    let mut reference = original.clone();
    reference.recompute_operators(&a, &free).expect("recompute");
    assert_same_hierarchy(&amg, &reference, a.nrows(), 1e-12);
    // CG converges to the direct solution; the floating DOFs keep their (zero) values.
    let (b, x0) = lat.tension_rhs(&a, &free);
    let direct = DirectSolver::factorize(&a, Some(&free)).expect("SPD after constraining");
    let mut x_direct = vec![0.0; a.nrows()];
    direct.solve(&b, &mut x_direct).expect("solve");
    let (x, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-12);
    println!("floating nodes: {iterations} AMG-CG iterations");
    assert!(rel_diff(&x, &x_direct) <= 1e-9);
    assert!(x[B * n..B * n + B].iter().all(|v| *v == 0.0));
    // Still symmetric positive definite.
    let size = a.nrows();
    let u = random_vector(size, 61);
    let v = random_vector(size, 62);
    let (mut mu, mut mv) = (vec![0.0; size], vec![0.0; size]);
    amg.apply(&u, &mut mu);
    amg.apply(&v, &mut mv);
    let (umv, vmu) = (super::lattice::dot(&u, &mv), super::lattice::dot(&v, &mu));
    assert!((umv - vmu).abs() <= 1e-12 * umv.abs().max(vmu.abs()));
    assert!(super::lattice::dot(&u, &mu) > 0.0);
}

#[test]
fn many_updates_then_rebuild() {
    // A crack grows across 90 % of the section, one update per broken beam; the frozen
    // prolongators still precondition; a rebuild from the stored aggregates equals a fresh
    // build bit for bit.
    let l = 10;
    let mut lat = Lattice::new(l);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut amg = lat.amg(&a0, &free0);
    let (b0, x00) = lat.tension_rhs(&a0, &free0);
    let (_, it_start) = cg_solve(&a0, &free0, &amg, &b0, &x00, 1e-8);
    let z0 = l / 2;
    let mut a = a0.clone();
    let mut free = free0.clone();
    for x in 0..9 * l / 10 {
        for y in 0..l {
            let bm = lat.beam(node(l, x, y, z0), 2);
            lat.intact[bm] = false;
            a = lat.assemble();
            free = lat.mask();
            let (lo, hi, _) = lat.beams[bm];
            amg.update_rows(&a, &free, &[lo, hi]).expect("update");
        }
    }
    let (b, x0) = lat.tension_rhs(&a, &free);
    let (x_upd, it_updated) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
    amg.rebuild_from_stored(&a, &free).expect("rebuild");
    let fresh = lat.amg(&a, &free);
    let r = random_vector(a.nrows(), 77);
    let (mut z1, mut z2) = (vec![0.0; a.nrows()], vec![0.0; a.nrows()]);
    amg.apply(&r, &mut z1);
    fresh.apply(&r, &mut z2);
    assert_eq!(
        bits(&z1),
        bits(&z2),
        "rebuild_from_stored differs from a fresh build"
    );
    let (x_new, it_rebuilt) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
    println!(
        "crack through 90 %: {it_start} iterations intact, {it_updated} with updated \
         hierarchy, {it_rebuilt} after rebuild"
    );
    assert!(
        it_updated <= 40,
        "{it_updated} iterations with the updated hierarchy"
    );
    assert!(it_rebuilt <= 30, "{it_rebuilt} iterations after rebuild");
    assert!(rel_diff(&x_upd, &x_new) <= 1e-6);
    // A rebuild with explicit aggregates and modes works too.
    let modes = rigid_body_modes_3d(&lat.coordinates());
    amg.rebuild(&a, &free, &lat.aggregates(), &modes)
        .expect("rebuild");
    amg.apply(&r, &mut z1);
    assert_eq!(bits(&z1), bits(&z2));
}

#[test]
fn updates_from_computed_rows_and_owned_rebuilds_equal_the_matrix_forms() {
    // `update_rows_with` (rows computed by the caller, columns by symmetry) and
    // `new_owned` / `rebuild_owned` give bit-identical hierarchies to their forms that
    // read the caller's whole matrix, through breaks that leave a node floating.
    let l = 9;
    let mut lat = Lattice::new(l);
    lat.damage(0.08, 11);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut by_matrix = lat.amg(&a0, &free0);
    let modes = rigid_body_modes_3d(&lat.coordinates());
    let mut by_rows = Amg::new_owned(
        a0.clone(),
        &free0,
        B,
        &lat.aggregates(),
        &modes,
        solver::AmgSettings::default(),
    )
    .expect("owned build");
    let r = random_vector(a0.nrows(), 5);
    let vcycle = |amg: &Amg| {
        let mut z = vec![0.0; r.len()];
        amg.apply(&r, &mut z);
        bits(&z)
    };
    assert_eq!(vcycle(&by_matrix), vcycle(&by_rows), "new_owned");
    let n = node(l, 4, 4, 4);
    let mut broken: Vec<usize> = lat
        .incident(n)
        .into_iter()
        .filter(|&b| lat.intact[b])
        .collect();
    broken.extend(
        (0..lat.beams.len())
            .filter(|&b| lat.intact[b])
            .step_by(41)
            .take(6),
    );
    let (mut a, mut free) = (a0.clone(), free0.clone());
    for &b in &broken {
        if !lat.intact[b] {
            continue;
        }
        lat.intact[b] = false;
        a = lat.assemble();
        free = lat.mask();
        let (lo, hi, _) = lat.beams[b];
        by_matrix.update_rows(&a, &free, &[lo, hi]).expect("update");
        let rows = |i: usize, cols: &[usize], out: &mut [f64]| {
            let row = a.row(i);
            for (o, &j) in out.iter_mut().zip(cols) {
                *o = match row.col_indices().binary_search(&j) {
                    Ok(p) => row.values()[p],
                    Err(_) => 0.0,
                };
            }
        };
        by_rows
            .update_rows_with(&free, &[lo, hi], &rows)
            .expect("update with rows");
        assert_eq!(vcycle(&by_matrix), vcycle(&by_rows), "after breaking {b}");
    }
    assert!(
        free[B * n..B * n + B].iter().all(|f| !f),
        "node is floating"
    );
    for lev in 0..by_matrix.num_levels() {
        let (x, y) = (
            by_matrix.level_operator(lev).expect("level"),
            by_rows.level_operator(lev).expect("level"),
        );
        assert_eq!(bits(x.values()), bits(y.values()), "level {lev}");
    }
    by_matrix.rebuild_from_stored(&a, &free).expect("rebuild");
    by_rows.clear();
    let mut z = vec![0.0; r.len()];
    by_rows.apply(&r, &mut z);
    assert_eq!(z, r, "a cleared hierarchy is the identity");
    by_rows
        .rebuild_owned(a.clone(), &free)
        .expect("owned rebuild");
    assert_eq!(vcycle(&by_matrix), vcycle(&by_rows), "rebuild_owned");
}
