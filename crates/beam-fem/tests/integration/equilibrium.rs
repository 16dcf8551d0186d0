//! Equilibrium states: uniform tension, CG vs direct, reactions, force balance, threads.

use beam_fem::*;
use lattice::{Axis, Connectivity, IntactBeams, Lattice};

use solver::{
    BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver, Jacobi, LinearOperator,
    Preconditioner,
};

use super::common::*;
use super::lattice_operator::damaged;

struct Solved {
    u: Vec<f64>,
    force: f64,
}

fn solve_cg<P: Preconditioner>(
    op: &LatticeOperator,
    pre: &P,
    bc: &BoundaryConditions,
    free: &[bool],
    x: &mut [f64],
) -> (Solved, usize) {
    let n = op.dim();
    let (mut b, mut s) = (vec![0.0; n], vec![0.0; n]);
    load_vector(op, bc, free, &mut b, &mut s);
    let mut work = CgWorkspace::new(n);
    let cg = ConjugateGradient::new(CgSettings {
        rel_tol: 1e-12,
        max_iter: 100_000,
    });
    let rep = cg.solve(op, pre, &b, x, &mut work).unwrap();
    let mut u = vec![0.0; n];
    total_displacement(x, bc, free, &mut u);
    let force = reaction_force(op, bc, &u);
    (Solved { u, force }, rep.iterations)
}

fn solve_direct(csr: &StiffnessCsr, bc: &BoundaryConditions, free: &[bool]) -> Solved {
    let n = free.len();
    let (mut b, mut s, mut x, mut u) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    load_vector(csr, bc, free, &mut b, &mut s);
    DirectSolver::factorize(csr.matrix(), Some(free))
        .unwrap()
        .solve(&b, &mut x)
        .unwrap();
    total_displacement(&x, bc, free, &mut u);
    let force = reaction_force(csr, bc, &u);
    Solved { u, force }
}

#[test]
fn intact_lattice_is_in_uniform_tension() {
    let p = BeamParams::default();
    let k = p.stiffness();
    for l in [2, 3, 4, 6] {
        let lat = Lattice::new(l).unwrap();
        let intact = IntactBeams::all(&lat);
        let bc = BoundaryConditions::open_cube(&lat);
        let free = bc.free_dofs(Connectivity::new(&lat).floating());
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let direct = solve_direct(&csr, &bc, &free);
        let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        op.set_free_dofs(&free).unwrap();
        let pre = BlockJacobi::new(&op, 6).unwrap();
        let (cg, _) = solve_cg(&op, &pre, &bc, &free, &mut vec![0.0; lat.dof_count()]);
        let h = (l - 1) as f64;
        for s in [&direct, &cg] {
            for n in 0..lat.node_count() {
                let z = lat.coords(n).2 as f64;
                for c in 0..6 {
                    let expect = if c == 2 { z / h } else { 0.0 };
                    assert!(
                        (s.u[6 * n + c] - expect).abs() < 1e-12,
                        "L={l} node {n} dof {c}"
                    );
                }
            }
            assert!(
                (s.force - (l * l) as f64 / h).abs() < 1e-10,
                "L={l}: F = {}",
                s.force
            );
            for b in lat.beams() {
                let f = beam_end_forces(&lat, &k, &s.u, b);
                let a_expect = if b % 3 == 2 { 1.0 / h } else { 0.0 };
                assert!((f.axial() - a_expect).abs() < 1e-12);
                assert!(f.max_bending() < 1e-12);
            }
        }
    }
}

/// Damaged lattice with a floating node and a floating two-node cluster (plus whatever the
/// random damage cut loose), and its floating set found by a plain search from both planes.
fn damaged_case(l: usize, seed: u64) -> (Lattice, IntactBeams, Vec<bool>) {
    let (lat, mut intact) = damaged(l, 0.2, seed);
    let loose = [lat.node(1, 1, 1), lat.node(2, 2, 2), lat.node(3, 2, 2)];
    let pair = lat.beam(lat.node(2, 2, 2), Axis::X).unwrap();
    let mut all = IntactBeams::all(&lat);
    std::mem::swap(&mut all, &mut intact);
    for b in lat.beams() {
        let (lo, hi) = lat.beam_ends(b);
        let cut = loose.contains(&lo) != loose.contains(&hi) || (loose.contains(&lo) && b != pair);
        if (!all.is_intact(b) && b != pair) || cut {
            intact.remove(b).unwrap();
        }
    }
    let floating = lattice::floating_nodes(&lat, &intact);
    for n in loose {
        assert!(floating[n]);
    }
    (lat, intact, floating)
}

#[test]
fn cg_agrees_with_direct_on_damaged_lattices() {
    let p = BeamParams::default();
    for (l, seed) in [(5, 1), (6, 2)] {
        let (lat, intact, floating) = damaged_case(l, seed);
        let bc = BoundaryConditions::open_cube(&lat);
        let free = bc.free_dofs(&floating);
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let exact = solve_direct(&csr, &bc, &free);
        let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        op.set_free_dofs(&free).unwrap();
        let jac = Jacobi::new(&op).unwrap();
        let blk = BlockJacobi::new(&op, 6).unwrap();
        let scale = max_abs(&exact.u);
        let n = lat.dof_count();
        let (cold_j, it_j) = solve_cg(&op, &jac, &bc, &free, &mut vec![0.0; n]);
        let (cold_b, it_b) = solve_cg(&op, &blk, &bc, &free, &mut vec![0.0; n]);
        // warm start from a perturbed exact solution
        let mut warm: Vec<f64> = exact
            .u
            .iter()
            .enumerate()
            .map(|(i, v)| v * (1.0 + 1e-3 * ((i % 7) as f64 - 3.0)))
            .collect();
        let (warm_b, it_w) = solve_cg(&op, &blk, &bc, &free, &mut warm);
        assert!(it_w < it_b, "warm start {it_w} vs cold {it_b}");
        assert!(it_b < it_j, "block-Jacobi {it_b} vs Jacobi {it_j}");
        for s in [&cold_j, &cold_b, &warm_b] {
            assert!(
                max_abs_diff(&s.u, &exact.u) < 1e-9 * scale,
                "{}",
                max_abs_diff(&s.u, &exact.u)
            );
            assert!((s.force - exact.force).abs() < 1e-9 * exact.force.abs());
        }
        // floating nodes stay at zero
        for (nd, &f) in floating.iter().enumerate() {
            if f {
                assert!(exact.u[6 * nd..6 * nd + 6].iter().all(|&v| v == 0.0));
            }
        }
        // reaction = uᵀKu (λ = 1)
        let mut ku = vec![0.0; n];
        csr.apply_stiffness(&exact.u, &mut ku);
        let energy: f64 = exact.u.iter().zip(&ku).map(|(a, b)| a * b).sum();
        assert!(
            (energy - exact.force).abs() < 1e-10 * exact.force,
            "{energy} vs {}",
            exact.force
        );
        // equilibrium: K u vanishes on free DOFs
        for d in 0..n {
            if free[d] {
                assert!(ku[d].abs() < 1e-10, "residual force {} at dof {d}", ku[d]);
            }
        }
        // force balance: the vertical beams crossing any horizontal cut carry F
        let k = p.stiffness();
        for z in 0..l - 1 {
            let carried: f64 = lat
                .plane(z)
                .filter_map(|nd| lat.beam(nd, Axis::Z))
                .filter(|&b| intact.is_intact(b))
                .map(|b| beam_end_forces(&lat, &k, &exact.u, b).axial())
                .sum();
            assert!(
                (carried - exact.force).abs() < 1e-10 * exact.force,
                "cut {z}: {carried} vs {}",
                exact.force
            );
        }
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let p = BeamParams::default();
    let (lat, intact, floating) = damaged_case(12, 4);
    let bc = BoundaryConditions::open_cube(&lat);
    let free = bc.free_dofs(&floating);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
            op.set_free_dofs(&free).unwrap();
            let blk = BlockJacobi::new(&op, 6).unwrap();
            let (s, it) = solve_cg(&op, &blk, &bc, &free, &mut vec![0.0; lat.dof_count()]);
            (
                s.u.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                s.force.to_bits(),
                it,
            )
        })
    };
    assert_eq!(run(1), run(2));
}
