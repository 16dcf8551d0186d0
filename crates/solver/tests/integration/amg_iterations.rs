//! AMG needs far fewer CG iterations than block-Jacobi, intact and damaged; plus an
//! ignored measurement over lattice sizes.

use std::time::Instant;

use solver::{AmgSettings, Preconditioner};

use super::super::common::random_vector;
use super::lattice::{Lattice, block_jacobi, cg_solve};

/// CG iterations (tolerance 1e-8, cold start) with AMG and block-Jacobi, for the tension
/// test and for random forces on the free DOFs.
fn iterations(lat: &Lattice, seed: u64) -> [(usize, usize); 2] {
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg(&a, &free);
    let bj = block_jacobi(&a, &free);
    let (tension, x0) = lat.tension_rhs(&a, &free);
    let mut random = random_vector(a.nrows(), seed);
    for (r, &f) in random.iter_mut().zip(&free) {
        if !f {
            *r = 0.0;
        }
    }
    let zero = vec![0.0; a.nrows()];
    [(tension, x0), (random, zero)].map(|(b, x0)| {
        let (_, it_amg) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
        let (_, it_bj) = cg_solve(&a, &free, &bj, &b, &x0, 1e-8);
        (it_amg, it_bj)
    })
}

#[test]
fn amg_iteration_counts_are_far_below_block_jacobi() {
    let l = 12;
    let intact = Lattice::new(l);
    let mut damaged = Lattice::new(l);
    damaged.damage(0.2, 21);
    let mut cracked = Lattice::new(l);
    cracked.crack(l / 2, 3 * l / 4);
    for (label, lat) in [
        ("intact", intact),
        ("20% broken", damaged),
        ("crack 3/4", cracked),
    ] {
        let [(t_amg, t_bj), (r_amg, r_bj)] = iterations(&lat, 22);
        println!(
            "L = {l}, {label}: tension load: AMG {t_amg} iterations, block-Jacobi {t_bj}; \
             random load: AMG {r_amg}, block-Jacobi {r_bj}"
        );
        for (it_amg, it_bj) in [(t_amg, t_bj), (r_amg, r_bj)] {
            assert!(it_amg <= 30, "{label}: AMG needed {it_amg} iterations");
            assert!(
                4 * it_amg < it_bj,
                "{label}: AMG {it_amg} vs block-Jacobi {it_bj}"
            );
        }
        assert!(r_bj > 100, "{label}: block-Jacobi needed only {r_bj}");
    }
}

/// Mean wall time of `f` over `reps` runs, in milliseconds.
fn time_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..reps {
        f();
    }
    start.elapsed().as_secs_f64() * 1e3 / reps as f64
}

/// Iteration counts, setup, update and V-cycle times over lattice sizes and damage states.
/// Run with `cargo test --release -p solver amg_measurement -- --ignored --nocapture`.
#[test]
#[ignore = "measurement, prints a table"]
fn amg_measurement() {
    let sizes = sizes_from_env(&[8, 16, 24, 32]);
    println!(
        "{:>3} {:>14} {:>6} {:>6} {:>7} {:>9} {:>9} {:>9} {:>8} {:>8}",
        "L",
        "damage",
        "AMG",
        "BJ",
        "levels",
        "setup ms",
        "update ms",
        "vcycle ms",
        "matvec",
        "cost"
    );
    for &l in &sizes {
        let states: Vec<(&str, Lattice)> = {
            let intact = Lattice::new(l);
            let mut d10 = Lattice::new(l);
            d10.damage(0.1, 31);
            let mut d30 = Lattice::new(l);
            d30.damage(0.3, 32);
            let mut states = vec![("intact", intact), ("10% broken", d10), ("30% broken", d30)];
            for (label, width) in [
                ("crack 50%", l / 2),
                ("crack 90%", 9 * l / 10),
                ("crack 100%", l),
            ] {
                let mut crack = Lattice::new(l);
                crack.crack(l / 2, width);
                states.push((label, crack));
            }
            states
        };
        for (label, lat) in states {
            let a = lat.assemble();
            let free = lat.mask();
            let (b, x0) = lat.tension_rhs(&a, &free);
            let t0 = Instant::now();
            let degree = std::env::var("AMG_DEGREE")
                .ok()
                .map_or(2, |d| d.parse().expect("degree"));
            let settings = AmgSettings {
                smoother_degree: degree,
                ..AmgSettings::default()
            };
            let mut amg = lat.amg_with(&a, &free, settings);
            let setup = t0.elapsed().as_secs_f64() * 1e3;
            let (_, it_amg) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
            let it_bj = if l <= 24 {
                let bj = block_jacobi(&a, &free);
                cg_solve(&a, &free, &bj, &b, &x0, 1e-8).1
            } else {
                0
            };
            let n = a.nrows();
            let r = random_vector(n, 5);
            let mut z = vec![0.0; n];
            let vcycle = time_ms(10, || amg.apply(&r, &mut z));
            let op = solver::Masked::new(&a, &free).expect("mask");
            let matvec = time_ms(20, || solver::LinearOperator::apply(&op, &r, &mut z));
            // Update cost: break 10 more beams, one update each.
            let mut lat2 = lat.clone();
            let candidates: Vec<usize> = (0..lat2.beams.len())
                .filter(|&bm| lat2.intact[bm])
                .step_by(97)
                .take(10)
                .collect();
            let mut update = 0.0;
            for &bm in &candidates {
                lat2.intact[bm] = false;
                let a2 = lat2.assemble();
                let free2 = lat2.mask();
                let (lo, hi, _) = lat2.beams[bm];
                let t = Instant::now();
                amg.update_rows(&a2, &free2, &[lo, hi]).expect("update");
                update += t.elapsed().as_secs_f64() * 1e3;
            }
            update /= candidates.len().max(1) as f64;
            println!(
                "{l:>3} {label:>14} {it_amg:>6} {it_bj:>6} {:>7} {setup:>9.1} {update:>9.2} {vcycle:>9.2} {matvec:>8.2} {:>8.2}",
                amg.num_levels(),
                amg.vcycle_cost()
            );
        }
    }
}

/// A crack grows across the middle plane, a few beams at a time: incremental updates, warm
/// starts and the rebuild policy, as the fracture loop would use them. Prints the
/// iteration counts. Run with
/// `cargo test --release -p solver amg_crack_growth -- --ignored --nocapture`.
#[test]
#[ignore = "measurement, prints a table"]
fn amg_crack_growth() {
    let sizes = sizes_from_env(&[8, 16, 32]);
    for &l in &sizes {
        let mut lat = Lattice::new(l);
        lat.damage(0.05, 41);
        let a = lat.assemble();
        let free = lat.mask();
        let (b, x0) = lat.tension_rhs(&a, &free);
        let mut amg = lat.amg(&a, &free);
        let mut policy = solver::RebuildPolicy::new(2.0);
        let (mut x, first) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
        policy.observe(first);
        let z0 = l / 2;
        let crack_beams: Vec<usize> = (0..l * l)
            .map(|i| lat.beam(super::lattice::node(l, i % l, i / l, z0), 2))
            .collect();
        let chunk = (l * l / 64).max(1);
        let (mut max_it, mut total_it, mut steps, mut rebuilds) = (first, first, 1, 0);
        let (mut update_ms, mut rebuild_ms) = (0.0, 0.0);
        let mut trace = Vec::new();
        for group in crack_beams.chunks(chunk) {
            let mut ends = Vec::new();
            for &bm in group {
                if lat.intact[bm] {
                    lat.intact[bm] = false;
                    ends.extend([lat.beams[bm].0, lat.beams[bm].1]);
                }
            }
            let a = lat.assemble();
            let free = lat.mask();
            let t = Instant::now();
            amg.update_rows(&a, &free, &ends).expect("update");
            update_ms += t.elapsed().as_secs_f64() * 1e3;
            let (b, _) = lat.tension_rhs(&a, &free);
            solver::copy_constrained(&free, &b, &mut x);
            let (x_new, it) = cg_solve(&a, &free, &amg, &b, &x, 1e-8);
            x = x_new;
            trace.push(it);
            max_it = max_it.max(it);
            total_it += it;
            steps += 1;
            if policy.observe(it) {
                let t = Instant::now();
                amg.rebuild_from_stored(&a, &free).expect("rebuild");
                rebuild_ms += t.elapsed().as_secs_f64() * 1e3;
                policy.rebuilt();
                rebuilds += 1;
            }
        }
        let a = lat.assemble();
        let free = lat.mask();
        let (b, x0) = lat.tension_rhs(&a, &free);
        let (_, cold_updated) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
        let fresh = lat.amg(&a, &free);
        let (_, cold_fresh) = cg_solve(&a, &free, &fresh, &b, &x0, 1e-8);
        println!(
            "L = {l}: {steps} solves, warm-start iterations max {max_it}, mean {:.1}; \
             {rebuilds} rebuilds ({:.0} ms each), update {:.2} ms each; fully cracked, cold \
             start: {cold_updated} (current hierarchy) / {cold_fresh} (fresh)",
            total_it as f64 / steps as f64,
            rebuild_ms / rebuilds.max(1) as f64,
            update_ms / (steps - 1) as f64,
        );
        println!("  iterations per step: {trace:?}");
    }
}

/// The lattice sizes of a measurement: `AMG_SIZES` (comma-separated) or `default`.
fn sizes_from_env(default: &[usize]) -> Vec<usize> {
    std::env::var("AMG_SIZES").ok().map_or_else(
        || default.to_vec(),
        |s| {
            s.split(',')
                .map(|x| {
                    x.trim()
                        .parse()
                        .expect("AMG_SIZES: a comma-separated list of sizes")
                })
                .collect()
        },
    )
}
