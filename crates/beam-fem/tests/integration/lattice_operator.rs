//! Assembled lattice: symmetry, rigid-body modes, matrix-free vs CSR, O(1) removal.

use beam_fem::*;
use lattice::{IntactBeams, Lattice, Sides};
use solver::{LinearOperator, Masked};

use super::common::*;

/// A lattice with a fraction of its beams removed at random.
pub fn damaged(l: usize, fraction: f64, seed: u64) -> (Lattice, IntactBeams) {
    damaged_with(l, fraction, seed, Sides::Open)
}

/// [`damaged`] with the given sides.
pub fn damaged_with(l: usize, fraction: f64, seed: u64, sides: Sides) -> (Lattice, IntactBeams) {
    use rand::RngExt;
    let lat = Lattice::with_sides(l, sides).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let mut r = rng(seed);
    for b in lat.beams() {
        if r.random_bool(fraction) {
            intact.remove(b).unwrap();
        }
    }
    (lat, intact)
}

/// The three translations, then the three rotations `u = ω × r`, `θ = ω` about the axes.
pub fn rigid_modes(lat: &Lattice) -> Vec<Vec<f64>> {
    let mut modes = Vec::new();
    for k in 0..6 {
        let (mut t, mut w) = ([0.0; 3], [0.0; 3]);
        if k < 3 {
            t[k] = 1.0
        } else {
            w[k - 3] = 1.0
        }
        let mut v = vec![0.0; lat.dof_count()];
        for n in 0..lat.node_count() {
            let (x, y, z) = lat.coords(n);
            v[6 * n..6 * n + 6].copy_from_slice(&rigid_motion(
                t,
                w,
                [x as f64, y as f64, z as f64],
            ));
        }
        modes.push(v);
    }
    modes
}

#[test]
fn free_lattice_is_symmetric_and_annihilates_rigid_modes() {
    for (l, frac) in [(3, 0.0), (4, 0.2)] {
        let (lat, intact) = damaged(l, frac, 3);
        let p = BeamParams::default();
        let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
        let m = csr.matrix();
        let dense = nalgebra_sparse::convert::serial::convert_csr_dense(m);
        assert_eq!(dense, dense.transpose(), "K must be exactly symmetric");
        let op = LatticeOperator::new(&lat, &p, &intact).unwrap();
        for mode in rigid_modes(&lat) {
            let mut y = vec![0.0; lat.dof_count()];
            csr.apply_stiffness(&mode, &mut y);
            assert!(max_abs(&y) < 1e-12, "CSR: {}", max_abs(&y));
            op.apply_stiffness(&mode, &mut y);
            assert!(max_abs(&y) < 1e-12, "matrix-free: {}", max_abs(&y));
        }
        // positive semidefinite: xᵀKx ≥ 0 for random x
        let mut r = rng(5);
        for _ in 0..5 {
            let x = random_vec(&mut r, lat.dof_count());
            let mut y = vec![0.0; lat.dof_count()];
            op.apply_stiffness(&x, &mut y);
            let e: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
            assert!(e > 0.0);
        }
    }
}

#[test]
fn matrix_free_equals_csr_with_constraints() {
    let (lat, intact) = damaged(5, 0.15, 9);
    let p = BeamParams::default();
    let csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
    let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
    let bc = BoundaryConditions::open_cube(&lat);
    let mut floating = vec![false; lat.node_count()];
    floating[lat.node(2, 2, 2)] = true;
    let free = bc.free_dofs(&floating);
    let mut r = rng(1);
    let x = random_vec(&mut r, lat.dof_count());
    let (mut y1, mut y2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    csr.apply_stiffness(&x, &mut y1);
    op.apply_stiffness(&x, &mut y2);
    assert!(max_abs_diff(&y1, &y2) < 1e-13);
    op.set_free_dofs(&free).unwrap();
    let masked = Masked::new(csr.matrix(), &free).unwrap();
    masked.apply(&x, &mut y1);
    op.apply(&x, &mut y2);
    assert!(max_abs_diff(&y1, &y2) < 1e-13);
    // constrained rows are identity
    for d in 0..x.len() {
        if !free[d] {
            assert_eq!(y2[d], x[d]);
        }
    }
    let (mut b1, mut b2) = (
        vec![0.0; 36 * lat.node_count()],
        vec![0.0; 36 * lat.node_count()],
    );
    masked.diagonal_blocks(6, &mut b1);
    op.diagonal_blocks(6, &mut b2);
    assert!(max_abs_diff(&b1, &b2) < 1e-15);
}

/// L = 9 with 30 % of the beams removed (`seed`), open-cube constraints and the node
/// `floating` constrained as if floating: the operator and its free-DOF flags.
fn open_cube_operator(
    seed: u64,
    floating: (usize, usize, usize),
) -> (Lattice, LatticeOperator, Vec<bool>) {
    loaded_operator(seed, floating, Sides::Open)
}

/// [`open_cube_operator`] with the given sides.
pub fn loaded_operator(
    seed: u64,
    floating: (usize, usize, usize),
    sides: Sides,
) -> (Lattice, LatticeOperator, Vec<bool>) {
    let (lat, intact) = damaged_with(9, 0.3, seed, sides);
    let mut op = LatticeOperator::new(&lat, &BeamParams::default(), &intact).unwrap();
    let mut floats = vec![false; lat.node_count()];
    floats[lat.node(floating.0, floating.1, floating.2)] = true;
    let free = BoundaryConditions::open_cube(&lat).free_dofs(&floats);
    op.set_free_dofs(&free).unwrap();
    (lat, op, free)
}

/// The bit patterns of `v`, for exact comparisons.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|a| a.to_bits()).collect()
}

/// `apply` passes each beam's upper-end forces on within a sweep and splits the lattice
/// into sweeps by thread count; every row must still be the bits of that node's own row
/// (`stiffness_rows`, node by node), masked rows the bits of `P K P x + (I − P) x`.
#[test]
fn sweeps_give_every_row_bit_for_bit_at_any_thread_count() {
    // L = 9: with several threads the sweeps start at planes 0, 4 and 8, so some nodes
    // find their −z forces in the sweep and others compute them
    let (lat, op, free) = open_cube_operator(17, (4, 4, 4));
    rows_are_bit_for_bit_at_any_thread_count(&lat, &op, &free);
}

/// The body of [`sweeps_give_every_row_bit_for_bit_at_any_thread_count`], for any operator.
pub fn rows_are_bit_for_bit_at_any_thread_count(
    lat: &Lattice,
    op: &LatticeOperator,
    free: &[bool],
) {
    let x = random_vec(&mut rng(8), lat.dof_count());
    let other = random_vec(&mut rng(9), lat.dof_count());
    let nodes: Vec<usize> = (0..lat.node_count()).collect();
    let mut rows = vec![0.0; x.len()];
    op.stiffness_rows(&x, &nodes, &mut rows);
    let masked_x: Vec<f64> = x
        .iter()
        .zip(free)
        .map(|(&a, &f)| if f { a } else { 0.0 })
        .collect();
    let mut constrained = vec![0.0; x.len()];
    op.stiffness_rows(&masked_x, &nodes, &mut constrained);
    for d in 0..x.len() {
        if !free[d] {
            constrained[d] = x[d];
        }
    }
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (mut y, mut z) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        pool.install(|| {
            // first another vector, so that nothing left over from a sweep of `x` can pass
            op.apply(&other, &mut y);
            op.apply_stiffness(&x, &mut y);
            op.apply(&other, &mut z);
            op.apply(&x, &mut z);
        });
        assert_eq!(bits(&y), bits(&rows), "K x, {threads} threads");
        assert_eq!(
            bits(&z),
            bits(&constrained),
            "constrained, {threads} threads"
        );
    }
}

/// `apply_streamed` hands out the rows of `apply`, bit for bit, in order and in whole nodes,
/// and never reads an entry of `x` it has handed out: overwriting every piece changes no
/// later row (also with every DOF free, where the bottom plane's entries are read: at L = 9
/// the strides are not multiples of the four lanes). On several threads it declines and
/// leaves `x` alone.
#[test]
fn streamed_rows_are_the_rows_of_apply_and_never_read_a_handed_out_x() {
    let (lat, op, _) = open_cube_operator(21, (2, 6, 3));
    let (_, intact) = damaged(9, 0.3, 22);
    let all_free = LatticeOperator::new(&lat, &BeamParams::default(), &intact).unwrap();
    for op in [&op, &all_free] {
        streams_without_reading_handed_out_entries(&lat, op);
    }
}

pub fn streams_without_reading_handed_out_entries(lat: &Lattice, op: &LatticeOperator) {
    let x = random_vec(&mut rng(31), lat.dof_count());
    let mut expected = vec![0.0; x.len()];
    op.apply(&x, &mut expected);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for align in [1, 2, 3, 6] {
        let mut streamed = x.clone();
        let mut rows = Vec::new();
        let mut pieces = Vec::new();
        let done = one.install(|| {
            op.apply_streamed(align, &mut streamed, &mut |first, xp, yp| {
                assert_eq!(xp.len(), yp.len());
                pieces.push(first..first + yp.len());
                rows.extend_from_slice(yp);
                xp.fill(f64::NAN);
            })
        });
        assert!(done, "one thread streams (align {align})");
        assert_eq!(bits(&rows), bits(&expected), "align {align}");
        assert!(
            streamed.iter().all(|v| v.is_nan()),
            "every piece handed out"
        );
        let mut next = 0;
        for piece in &pieces {
            assert_eq!(piece.start, next, "pieces in order");
            assert!(piece.start % 6 == 0 && piece.end % 6 == 0, "whole nodes");
            next = piece.end;
        }
        assert_eq!(next, x.len());
        assert!(pieces.len() > 1, "handed out in pieces");
    }
    let mut untouched = x.clone();
    assert!(!one.install(|| op.apply_streamed(4, &mut untouched, &mut |_, _, _| {})));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut called = false;
    let done = two.install(|| op.apply_streamed(6, &mut untouched, &mut |_, _, _| called = true));
    assert!(!done && !called, "declines on two threads");
    assert_eq!(bits(&untouched), bits(&x));
}

/// The `f32` product (where the build has it: AVX2, L ≥ 8) is the constrained
/// `f64` product to `f32` accuracy on component-major vectors, constrained DOFs exactly their
/// `x`, padding zero; streamed, it gives the same bits.
#[test]
fn the_f32_product_is_the_constrained_product_in_f32() {
    let (lat, op, free) = open_cube_operator(5, (3, 5, 4));
    check_the_f32_product(&lat, &op, &free);
}

/// The body of [`the_f32_product_is_the_constrained_product_in_f32`].
pub fn check_the_f32_product(lat: &Lattice, op: &LatticeOperator, free: &[bool]) {
    assert_eq!(
        op.operator_f32().is_some(),
        cfg!(all(target_arch = "x86_64", target_feature = "avx2")),
        "an AVX2 build has the f32 product, others none"
    );
    let Some(op_f32) = op.operator_f32() else {
        return;
    };
    let nodes = lat.node_count();
    assert_eq!(op_f32.blocks(), nodes);
    let stride = solver::stride_f32(nodes);
    let x = random_vec(&mut rng(41), lat.dof_count());
    let mut y = vec![0.0; x.len()];
    op.apply(&x, &mut y);
    let xs = solver::to_f32(&x);
    let mut ys = vec![f32::NAN; xs.len()];
    op_f32.apply_f32(&xs, &mut ys);
    let scale = max_abs(&y);
    for d in 0..x.len() {
        let got = ys[solver::index_f32(d, stride)];
        if free[d] {
            assert!(
                (f64::from(got) - y[d]).abs() < 1e-5 * scale,
                "DOF {d}: {got} against {}",
                y[d]
            );
        } else {
            assert_eq!(got, xs[solver::index_f32(d, stride)], "constrained DOF {d}");
        }
    }
    for c in 0..6 {
        assert!(
            ys[c * stride + nodes..(c + 1) * stride]
                .iter()
                .all(|&v| v == 0.0)
        );
    }
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut streamed = vec![0.0f32; xs.len()];
    let done = one.install(|| {
        op_f32.apply_f32_streamed(&mut xs.clone(), &mut |blocks, _, rows| {
            let len = blocks.len();
            for c in 0..6 {
                streamed[c * stride + blocks.start..][..len]
                    .copy_from_slice(&rows[c * len..][..len]);
            }
        })
    });
    assert!(done, "one thread streams");
    let bits = |v: &[f32]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&streamed), bits(&ys));
}

#[test]
fn removal_in_place_equals_fresh_assembly() {
    let (lat, intact) = damaged(4, 0.0, 0);
    let p = BeamParams::default();
    let mut csr = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
    let mut op = LatticeOperator::new(&lat, &p, &intact).unwrap();
    let (_, target) = damaged(4, 0.3, 21);
    for b in lat.beams().filter(|&b| !target.is_intact(b)) {
        csr.remove_beam(b).unwrap();
        op.remove_beam(b).unwrap();
    }
    let fresh = StiffnessCsr::assemble(&lat, &p, &target).unwrap();
    assert_eq!(
        csr.matrix().values(),
        fresh.matrix().values(),
        "bit-identical values"
    );
    assert_eq!(
        csr.matrix().col_indices(),
        fresh.matrix().col_indices(),
        "same pattern"
    );
    let fresh_op = LatticeOperator::new(&lat, &p, &target).unwrap();
    let x = random_vec(&mut rng(2), lat.dof_count());
    let (mut y1, mut y2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    op.apply_stiffness(&x, &mut y1);
    fresh_op.apply_stiffness(&x, &mut y2);
    assert_eq!(y1, y2);
    let b = lat.beams().find(|&b| !target.is_intact(b)).unwrap();
    assert!(op.remove_beam(b).is_err(), "removing twice is an error");
    assert!(csr.remove_beam(b).is_err());
}

/// Dense copy of a (small) CSR matrix.
fn dense(a: &nalgebra_sparse::CsrMatrix<f64>) -> Vec<f64> {
    let n = a.ncols();
    let mut out = vec![0.0; a.nrows() * n];
    for (i, j, &v) in a.triplet_iter() {
        out[i * n + j] = v;
    }
    out
}

#[test]
fn element_layout_holds_the_full_matrix_in_a_third_of_the_entries() {
    let (lat, intact) = damaged(5, 0.0, 0);
    let p = BeamParams::default();
    let mut compact = StiffnessCsr::assemble(&lat, &p, &intact).unwrap();
    let mut full =
        StiffnessCsr::assemble_with_layout(&lat, &p, &intact, BlockLayout::Full).unwrap();
    // 6 rows × (18 diagonal-block + 10 per beam) against 6 × 36 per block, for every node
    let blocks: usize = (0..lat.node_count())
        .map(|n| 1 + lat.incident_beams(n).count())
        .sum();
    let beams: usize = (0..lat.node_count())
        .map(|n| lat.incident_beams(n).count())
        .sum();
    assert_eq!(full.matrix().nnz(), 36 * blocks);
    assert_eq!(compact.matrix().nnz(), 18 * lat.node_count() + 10 * beams);
    let (_, target) = damaged(5, 0.35, 8);
    let x = random_vec(&mut rng(3), lat.dof_count());
    for step in 0..2 {
        assert_eq!(dense(compact.matrix()), dense(full.matrix()), "step {step}");
        let (mut y1, mut y2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        compact.apply_stiffness(&x, &mut y1);
        full.apply_stiffness(&x, &mut y2);
        assert_eq!(y1, y2, "bit-identical products, step {step}");
        if step == 0 {
            for b in lat.beams().filter(|&b| !target.is_intact(b)) {
                compact.remove_beam(b).unwrap();
                full.remove_beam(b).unwrap();
            }
        }
    }
    let fresh = StiffnessCsr::assemble(&lat, &p, &target).unwrap();
    assert_eq!(compact.matrix().values(), fresh.matrix().values());
}

#[test]
fn entries_on_demand_equal_the_assembled_matrix_which_is_exactly_symmetric() {
    let (lat, intact) = damaged(5, 0.0, 0);
    let p = BeamParams::default();
    let (_, target) = damaged(5, 0.3, 4);
    let mut entries = StiffnessEntries::new(&lat, &p, &intact).unwrap();
    for b in lat.beams().filter(|&b| !target.is_intact(b)) {
        entries.remove_beam(b).unwrap();
    }
    assert!(
        entries
            .remove_beam(lat.beams().find(|&b| !target.is_intact(b)).unwrap())
            .is_err()
    );
    let csr = StiffnessCsr::assemble(&lat, &p, &target).unwrap();
    let a = csr.matrix();
    for i in 0..a.nrows() {
        let row = a.row(i);
        let mut out = vec![f64::NAN; row.nnz()];
        entries.row(i, row.col_indices(), &mut out);
        assert_eq!(bits(&out), bits(row.values()), "row {i}");
    }
    // entries outside the structure are zero
    let mut far = [f64::NAN];
    entries.row(0, &[6 * 24], &mut far);
    assert_eq!(far, [0.0]);
    // exact symmetry: what an update that reads columns from rows relies on
    let t = a.transpose();
    assert_eq!(t.col_indices(), a.col_indices());
    assert_eq!(bits(t.values()), bits(a.values()));
    assert_eq!(bits(entries.assemble().matrix().values()), bits(a.values()));
}
