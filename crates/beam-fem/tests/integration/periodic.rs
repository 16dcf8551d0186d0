//! Periodic sides (docs/model.md "Model variants"): the intact state, the null space of `K`, the wrap
//! beam's element, and the matrix-free operator against the assembled matrix.

use beam_fem::*;
use lattice::{Axis, Connectivity, IntactBeams, Lattice, Sides};
use solver::{
    BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, DirectSolver, LinearOperator, Masked,
};

use super::common::*;
use super::lattice_operator::{
    bits, check_the_f32_product, damaged_with, loaded_operator, rigid_modes,
    rows_are_bit_for_bit_at_any_thread_count, streams_without_reading_handed_out_entries,
};

/// The intact periodic cube under unit load is in uniform tension, as the open one:
/// `uz = z/(L−1)`, every other DOF 0, every vertical beam `A = 1/(L−1)` without bending,
/// lateral (and wrap) beams unloaded, `F = L²/(L−1)`; by the direct solver and by CG.
#[test]
fn intact_periodic_lattice_is_in_uniform_tension() {
    let p = BeamParams::default();
    let k = p.stiffness();
    for l in [3, 4, 6, 9] {
        let lat = Lattice::with_sides(l, Sides::Periodic).unwrap();
        let intact = IntactBeams::all(&lat);
        assert_eq!(intact.count(), 2 * l * l * l + l * l * (l - 1));
        let bc = BoundaryConditions::open_cube(&lat);
        let free = bc.free_dofs(Connectivity::new(&lat).floating());
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let n = lat.dof_count();
        let (mut b, mut s, mut x) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        load_vector(&csr, &bc, &free, &mut b, &mut s);
        DirectSolver::factorize(csr.matrix(), Some(&free))
            .unwrap()
            .solve(&b, &mut x)
            .unwrap();
        let mut direct = vec![0.0; n];
        total_displacement(&x, &bc, &free, &mut direct);
        let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        op.set_free_dofs(&free).unwrap();
        load_vector(&op, &bc, &free, &mut b, &mut s);
        let pre = BlockJacobi::new(&op, 6).unwrap();
        let mut xc = vec![0.0; n];
        ConjugateGradient::new(CgSettings {
            rel_tol: 1e-12,
            max_iter: 100_000,
        })
        .solve(&op, &pre, &b, &mut xc, &mut CgWorkspace::new(n))
        .unwrap();
        let mut cg = vec![0.0; n];
        total_displacement(&xc, &bc, &free, &mut cg);
        let h = (l - 1) as f64;
        for (what, u) in [("direct", &direct), ("cg", &cg)] {
            for node in 0..lat.node_count() {
                let z = lat.coords(node).2 as f64;
                for c in 0..6 {
                    let expect = if c == 2 { z / h } else { 0.0 };
                    assert!(
                        (u[6 * node + c] - expect).abs() < 1e-10,
                        "L = {l}, {what}, node {node}, DOF {c}: {}",
                        u[6 * node + c]
                    );
                }
            }
            let force = reaction_force(&op, &bc, u);
            assert!(
                (force - (l * l) as f64 / h).abs() < 1e-9,
                "L = {l}, {what}: F = {force}"
            );
            assert!((reaction_force(&csr, &bc, u) - force).abs() < 1e-9);
            for beam in lat.beams() {
                let f = beam_end_forces(&lat, &k, u, beam);
                let a = if beam % 3 == 2 { 1.0 / h } else { 0.0 };
                assert!((f.axial() - a).abs() < 1e-10, "L = {l}, beam {beam}");
                assert!(f.max_bending() < 1e-10, "L = {l}, beam {beam}");
            }
        }
    }
}

/// `K` of a periodic lattice annihilates the three translations but not the rotations: a
/// rotation stretches or bends the wrap beams (their ends are `L − 1` apart in the
/// coordinates, one beam apart in the lattice), and only rows of nodes on the wrap faces see it.
#[test]
fn periodic_k_annihilates_translations_not_rotations() {
    for (l, frac) in [(3, 0.0), (4, 0.2), (5, 0.1)] {
        let (lat, intact) = damaged_with(l, frac, 3, Sides::Periodic);
        let p = BeamParams::default();
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let dense = nalgebra_sparse::convert::serial::convert_csr_dense(csr.matrix());
        assert_eq!(dense, dense.transpose(), "K must be exactly symmetric");
        let op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        for (i, mode) in rigid_modes(&lat).iter().enumerate() {
            let (mut y1, mut y2) = (vec![0.0; lat.dof_count()], vec![0.0; lat.dof_count()]);
            csr.apply_stiffness(mode, &mut y1);
            op.apply_stiffness(mode, &mut y2);
            assert!(max_abs_diff(&y1, &y2) < 1e-12, "L = {l}, mode {i}");
            if i < 3 {
                assert!(
                    max_abs(&y1) < 1e-12,
                    "L = {l}, translation {i}: {}",
                    max_abs(&y1)
                );
            } else {
                assert!(max_abs(&y1) > 0.1, "L = {l}, rotation {}: K r = 0", i - 3);
                for n in 0..lat.node_count() {
                    let (x, y, _) = lat.coords(n);
                    if x > 0 && x + 1 < l && y > 0 && y + 1 < l {
                        assert!(max_abs(&y1[6 * n..6 * n + 6]) < 1e-12, "L = {l}, node {n}");
                    }
                }
            }
        }
    }
}

/// The wrap beam's stiffness is the element of every X (Y) beam: its off-diagonal block in
/// the assembled `K` is the element's, as is that of an inner beam of the same row.
#[test]
fn a_wrap_beam_is_the_element_of_an_inner_beam() {
    let l = 4;
    let lat = Lattice::with_sides(l, Sides::Periodic).unwrap();
    let p = BeamParams::default();
    let csr = StiffnessCsr::assemble(&lat, &p, &IntactBeams::all(&lat)).unwrap();
    let m = nalgebra_sparse::convert::serial::convert_csr_dense(csr.matrix());
    for axis in [Axis::X, Axis::Y] {
        let g = global_matrix(&p, axis);
        let (lo, hi) = match axis {
            Axis::X => (lat.node(l - 1, 2, 1), lat.node(0, 2, 1)),
            _ => (lat.node(1, l - 1, 2), lat.node(1, 0, 2)),
        };
        for r in 0..6 {
            for c in 0..6 {
                assert_eq!(
                    m[(6 * lo + r, 6 * hi + c)],
                    g[(r, 6 + c)],
                    "{axis:?} ({r}, {c})"
                );
                assert_eq!(
                    m[(6 * hi + r, 6 * lo + c)],
                    g[(6 + r, c)],
                    "{axis:?} ({r}, {c})"
                );
            }
        }
    }
}

/// Matrix-free against the assembled matrix on damaged periodic lattices, plain and
/// constrained, diagonal blocks too; removing beams (wrap beams among them) in place equals
/// a fresh assembly, and single entries equal the assembled ones.
#[test]
fn periodic_matrix_free_equals_csr() {
    let p = BeamParams::default();
    for l in [3, 5, 9] {
        let (lat, intact) = damaged_with(l, 0.15, 9, Sides::Periodic);
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        let bc = BoundaryConditions::open_cube(&lat);
        let mut floating = vec![false; lat.node_count()];
        floating[lat.node(0, 1, 1)] = true;
        let free = bc.free_dofs(&floating);
        let x = random_vec(&mut rng(1), lat.dof_count());
        let (mut y1, mut y2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        csr.apply_stiffness(&x, &mut y1);
        op.apply_stiffness(&x, &mut y2);
        assert!(max_abs_diff(&y1, &y2) < 1e-13, "L = {l}");
        op.set_free_dofs(&free).unwrap();
        let masked = Masked::new(csr.matrix(), &free).unwrap();
        masked.apply(&x, &mut y1);
        op.apply(&x, &mut y2);
        assert!(max_abs_diff(&y1, &y2) < 1e-13, "L = {l}, constrained");
        let blocks = 36 * lat.node_count();
        let (mut b1, mut b2) = (vec![0.0; blocks], vec![0.0; blocks]);
        masked.diagonal_blocks(6, &mut b1);
        op.diagonal_blocks(6, &mut b2);
        assert!(max_abs_diff(&b1, &b2) < 1e-15, "L = {l}, diagonal blocks");
    }
    // removal in place, wrap beams included
    let (lat, all) = damaged_with(5, 0.0, 0, Sides::Periodic);
    let (_, target) = damaged_with(5, 0.3, 21, Sides::Periodic);
    let removed: Vec<usize> = lat.beams().filter(|&b| !target.is_intact(b)).collect();
    assert!(
        removed.iter().any(|&b| lat.is_wrap_beam(b)),
        "some wrap beams removed"
    );
    let mut csr = StiffnessCsr::assemble(&lat, &p, &all).unwrap();
    let mut op = LatticeOperator::new(&lat, &p, &all).unwrap();
    let mut entries = StiffnessEntries::new(&lat, &p, &all).unwrap();
    for &b in &removed {
        csr.remove_beam(b).unwrap();
        op.remove_beam(b).unwrap();
        entries.remove_beam(b).unwrap();
        assert!(!op.is_intact(b));
    }
    assert!(op.remove_beam(removed[0]).is_err());
    let fresh = StiffnessCsr::assemble(&lat, &p, &target).unwrap();
    assert_eq!(bits(csr.matrix().values()), bits(fresh.matrix().values()));
    let a = fresh.matrix();
    for i in 0..a.nrows() {
        let row = a.row(i);
        let mut out = vec![f64::NAN; row.nnz()];
        entries.row(i, row.col_indices(), &mut out);
        assert_eq!(bits(&out), bits(row.values()), "row {i}");
    }
    let fresh_op = LatticeOperator::new(&lat, &p, &target).unwrap();
    let x = random_vec(&mut rng(2), lat.dof_count());
    let (mut y1, mut y2, mut y3) = (vec![0.0; x.len()], vec![0.0; x.len()], vec![0.0; x.len()]);
    op.apply_stiffness(&x, &mut y1);
    fresh_op.apply_stiffness(&x, &mut y2);
    fresh.apply_stiffness(&x, &mut y3);
    assert_eq!(bits(&y1), bits(&y2));
    assert!(max_abs_diff(&y1, &y3) < 1e-13);
}

/// The sweeps on a periodic lattice: every row the bits of its own node's row at any thread
/// count, streamed without reading a handed-out `x`, and the `f32` product.
#[test]
fn periodic_sweeps_keep_their_bits_however_split() {
    let (lat, op, free) = loaded_operator(17, (4, 4, 4), Sides::Periodic);
    rows_are_bit_for_bit_at_any_thread_count(&lat, &op, &free);
    streams_without_reading_handed_out_entries(&lat, &op);
    let (_, intact) = damaged_with(9, 0.3, 22, Sides::Periodic);
    let all_free = LatticeOperator::new(&lat, &BeamParams::default(), &intact).unwrap();
    streams_without_reading_handed_out_entries(&lat, &all_free);
    let (lat, op, free) = loaded_operator(5, (0, 8, 4), Sides::Periodic);
    check_the_f32_product(&lat, &op, &free);
}

/// The products in lanes (`f64` whole and streamed, `f32` whole and streamed, one thread and
/// two) against the assembled constrained matrix at odd sizes (neither strides nor planes in
/// whole groups of lanes), with wrap beams broken at both kinds of end and at corner nodes,
/// and a floating node on a wrap face: the wrap beams' shares go where the matrix puts them.
#[test]
fn periodic_products_in_lanes_equal_the_assembled_matrix() {
    let p = BeamParams::default();
    for (l, seed) in [(5, 41), (7, 42), (11, 43)] {
        let (lat, mut intact) = damaged_with(l, 0.1, seed, Sides::Periodic);
        // X and Y wraps broken at a corner node (both of its wraps) and along an edge
        let corner = lat.node(l - 1, l - 1, 2);
        let mut wraps = vec![3 * corner, 3 * corner + 1];
        wraps.extend((0..l).map(|y| 3 * lat.node(l - 1, y, 1)));
        wraps.extend((0..l).map(|x| 3 * lat.node(x, l - 1, l - 2) + 1));
        for b in wraps {
            assert!(lat.is_wrap_beam(b));
            if intact.is_intact(b) {
                intact.remove(b).unwrap();
            }
        }
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        let mut floating = vec![false; lat.node_count()];
        floating[lat.node(0, 3, 2)] = true;
        let free = BoundaryConditions::open_cube(&lat).free_dofs(&floating);
        op.set_free_dofs(&free).unwrap();
        let masked = Masked::new(csr.matrix(), &free).unwrap();
        let x = random_vec(&mut rng(seed), lat.dof_count());
        let mut want = vec![0.0; x.len()];
        masked.apply(&x, &mut want);
        let scale = max_abs(&want);
        let pool = |t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        };
        let mut whole = vec![0.0; x.len()];
        pool(1).install(|| op.apply(&x, &mut whole));
        assert!(max_abs_diff(&whole, &want) < 1e-13 * scale, "L = {l}, f64");
        let mut two = vec![0.0; x.len()];
        pool(2).install(|| op.apply(&x, &mut two));
        assert_eq!(bits(&two), bits(&whole), "L = {l}, f64 on two threads");
        let mut streamed = Vec::new();
        let done = pool(1).install(|| {
            op.apply_streamed(6, &mut x.clone(), &mut |_, _, rows| {
                streamed.extend_from_slice(rows)
            })
        });
        assert!(done);
        assert_eq!(bits(&streamed), bits(&whole), "L = {l}, f64 streamed");
        let Some(op_f32) = op.operator_f32() else {
            continue; // L < 8, or a build without AVX2
        };
        let stride = solver::stride_f32(lat.node_count());
        let xs = solver::to_f32(&x);
        let (mut ys, mut ys2) = (vec![0.0f32; xs.len()], vec![0.0f32; xs.len()]);
        pool(1).install(|| op_f32.apply_f32(&xs, &mut ys));
        pool(2).install(|| op_f32.apply_f32(&xs, &mut ys2));
        let bits32 = |v: &[f32]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits32(&ys2), bits32(&ys), "L = {l}, f32 on two threads");
        for d in 0..x.len() {
            let got = f64::from(ys[solver::index_f32(d, stride)]);
            assert!(
                (got - want[d]).abs() < 1e-5 * scale,
                "L = {l}, f32, DOF {d}: {got} against {}",
                want[d]
            );
        }
        let mut s32 = vec![0.0f32; xs.len()];
        let done = pool(1).install(|| {
            op_f32.apply_f32_streamed(&mut xs.clone(), &mut |nodes, _, rows| {
                let len = nodes.len();
                for c in 0..6 {
                    s32[c * stride + nodes.start..][..len].copy_from_slice(&rows[c * len..][..len]);
                }
            })
        });
        assert!(done);
        assert_eq!(bits32(&s32), bits32(&ys), "L = {l}, f32 streamed");
    }
}
