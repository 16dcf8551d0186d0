//! The V-cycle with its fine level in `f32` (`LinearOperator::operator_f32`):
//! close to the `f64` V-cycle, the same whether the product is streamed or not, refreshed by
//! `update_rows`, and CG converges as with the `f64` one.

use nalgebra_sparse::CsrMatrix;
use solver::{
    AmgSettings, FinishPiece, LinearOperator, Masked, OperatorF32, PieceF32, index_f32, stride_f32,
    to_f32,
};

use super::super::common::{bits, random_vector, rel_diff};
use super::lattice::{Lattice, cg_solve};

/// The crate's masked operator, with an `f32` product: the `f64` product of the
/// widened input, rounded (the contract allows any deterministic `f32` product). With
/// `STREAMS` it hands the product out in pieces of 8, 16, 24, … nodes.
struct Rounded<'a, const STREAMS: bool>(Masked<'a, &'a CsrMatrix<f64>>);

impl<const STREAMS: bool> Rounded<'_, STREAMS> {
    fn nodes(&self) -> usize {
        self.0.dim() / 6
    }

    /// `A x` of an `f32` vector, in the same layout.
    fn product(&self, x: &[f32]) -> Vec<f32> {
        let (n, stride) = (self.0.dim(), stride_f32(self.nodes()));
        assert_eq!(x.len(), 6 * stride, "f32 layout length");
        let wide: Vec<f64> = (0..n).map(|i| f64::from(x[index_f32(i, stride)])).collect();
        let mut y = vec![0.0; n];
        self.0.apply(&wide, &mut y);
        to_f32(&y)
    }
}

impl<const STREAMS: bool> LinearOperator for Rounded<'_, STREAMS> {
    fn dim(&self) -> usize {
        self.0.dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.0.apply(x, y);
    }

    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        self.0.apply_streamed(align, x, finish)
    }

    fn diagonal(&self, out: &mut [f64]) {
        self.0.diagonal(out);
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        self.0.diagonal_blocks(block, out);
    }

    fn operator_f32(&self) -> Option<&dyn OperatorF32> {
        Some(self)
    }
}

impl<const STREAMS: bool> OperatorF32 for Rounded<'_, STREAMS> {
    fn blocks(&self) -> usize {
        self.nodes()
    }

    fn apply_f32(&self, x: &[f32], y: &mut [f32]) {
        y.copy_from_slice(&self.product(x));
    }

    fn apply_f32_streamed(&self, x: &mut [f32], finish: &mut PieceF32<'_>) -> bool {
        if !STREAMS {
            return false;
        }
        let (nodes, stride) = (self.nodes(), stride_f32(self.nodes()));
        let y = self.product(x);
        let (mut first, mut size) = (0, 0);
        while first < nodes {
            size = size % 3 + 1;
            let end = (first + 8 * size).min(nodes);
            let len = end - first;
            let mut piece = vec![0.0f32; 6 * len];
            for c in 0..6 {
                piece[c * len..(c + 1) * len]
                    .copy_from_slice(&y[c * stride + first..c * stride + end]);
            }
            finish(first..end, x, &piece);
            first = end;
        }
        true
    }
}

/// Lattices of `L = 8` (two levels) and `13` (three; not a multiple of 8 nodes, large enough
/// for the parallel kernels), damaged.
fn cases() -> Vec<(Lattice, CsrMatrix<f64>, Vec<bool>)> {
    [(8, 0.2, 5), (13, 0.1, 6)]
        .into_iter()
        .map(|(l, damage, seed)| {
            let mut lat = Lattice::new(l);
            lat.damage(damage, seed);
            let a = lat.assemble();
            let free = lat.mask();
            (lat, a, free)
        })
        .collect()
}

#[test]
fn the_f32_vcycle_is_close_to_the_f64_one() {
    for (lat, a, free) in cases() {
        let amg = lat.amg(&a, &free);
        let n = a.nrows();
        let double = Masked::new(&a, &free).expect("mask length");
        let op_f32 = Rounded::<false>(Masked::new(&a, &free).expect("mask length"));
        for s in 0..3 {
            let r = random_vector(n, 70 + s);
            let (mut z, mut z_f32) = (vec![0.0; n], vec![0.0; n]);
            amg.apply_with(&double, &r, &mut z);
            amg.apply_with(&op_f32, &r, &mut z_f32);
            let diff = rel_diff(&z_f32, &z);
            println!("L = {}, vector {s}: rel. diff {diff:e}", lat.l);
            assert!(diff <= 1e-5, "{diff:e}");
            assert!(diff > 0.0, "the f32 path was not taken");
            for i in (0..n).filter(|&i| !free[i]) {
                assert_eq!(z_f32[i], r[i], "constrained entries pass through");
            }
        }
    }
}

#[test]
fn a_streamed_f32_product_gives_the_vcycle_bit_for_bit() {
    for (lat, a, free) in cases() {
        let amg = lat.amg(&a, &free);
        let n = a.nrows();
        let passes = Rounded::<false>(Masked::new(&a, &free).expect("mask length"));
        let streamed = Rounded::<true>(Masked::new(&a, &free).expect("mask length"));
        for s in 0..2 {
            let r = random_vector(n, 80 + s);
            let (mut z, mut z_streamed) = (vec![0.0; n], vec![0.0; n]);
            amg.apply_with(&passes, &r, &mut z);
            amg.apply_with(&streamed, &r, &mut z_streamed);
            assert_eq!(bits(&z_streamed), bits(&z), "L = {}, vector {s}", lat.l);
        }
    }
}

#[test]
fn cg_with_the_f32_vcycle_converges_like_the_f64_one() {
    for (lat, a, free) in cases() {
        let amg = lat.amg(&a, &free);
        let double = Masked::new(&a, &free).expect("mask length");
        let op_f32 = Rounded::<true>(Masked::new(&a, &free).expect("mask length"));
        let (b, x0) = lat.tension_rhs(&a, &free);
        let (x, iterations) = cg_solve(&a, &free, &amg.with_fine(&double), &b, &x0, 1e-10);
        let (x_s, iterations_s) = cg_solve(&a, &free, &amg.with_fine(&op_f32), &b, &x0, 1e-10);
        println!(
            "L = {}: {iterations} iterations in f64, {iterations_s} in f32",
            lat.l
        );
        assert!(
            iterations_s <= iterations + 1,
            "{iterations_s} against {iterations}"
        );
        assert!(rel_diff(&x_s, &x) <= 1e-8);
    }
}

#[test]
fn without_the_f32_fine_level_the_f64_vcycle_runs() {
    let (lat, a, free) = cases().swap_remove(0);
    let settings = AmgSettings {
        fine_f32: false,
        ..AmgSettings::default()
    };
    let amg = lat.amg_with(&a, &free, settings);
    let n = a.nrows();
    let double = Masked::new(&a, &free).expect("mask length");
    let op_f32 = Rounded::<true>(Masked::new(&a, &free).expect("mask length"));
    let r = random_vector(n, 90);
    let (mut z, mut z_f32) = (vec![0.0; n], vec![0.0; n]);
    amg.apply_with(&double, &r, &mut z);
    amg.apply_with(&op_f32, &r, &mut z_f32);
    assert_eq!(bits(&z_f32), bits(&z));
}

/// After beams break (`update_rows`) and after `recompute_operators` the `f32`
/// level follows: still close to the `f64` V-cycle.
#[test]
fn the_f32_fine_level_follows_updates() {
    let (mut lat, _, _) = cases().swap_remove(1);
    let a0 = lat.assemble();
    let free0 = lat.mask();
    let mut amg = lat.amg(&a0, &free0);
    let (a, free, broken) = lat.break_every(41, 12, &mut amg);
    let n = a.nrows();
    let double = Masked::new(&a, &free).expect("mask length");
    let op_f32 = Rounded::<true>(Masked::new(&a, &free).expect("mask length"));
    let r = random_vector(n, 95);
    let (mut z, mut z_f32) = (vec![0.0; n], vec![0.0; n]);
    amg.apply_with(&double, &r, &mut z);
    amg.apply_with(&op_f32, &r, &mut z_f32);
    let diff = rel_diff(&z_f32, &z);
    println!("after {} breaks: rel. diff {diff:e}", broken.len());
    assert!(diff <= 1e-5, "{diff:e}");
    // and after more breaks, with the operators recomputed from scratch instead (same
    // prolongators)
    for b in (0..lat.beams.len())
        .filter(|&b| lat.intact[b])
        .step_by(37)
        .take(12)
        .collect::<Vec<_>>()
    {
        lat.intact[b] = false;
    }
    let (a, free) = (lat.assemble(), lat.mask());
    amg.recompute_operators(&a, &free).expect("recompute");
    let double = Masked::new(&a, &free).expect("mask length");
    let op_f32 = Rounded::<true>(Masked::new(&a, &free).expect("mask length"));
    amg.apply_with(&double, &r, &mut z);
    amg.apply_with(&op_f32, &r, &mut z_f32);
    let diff = rel_diff(&z_f32, &z);
    println!("recomputed: rel. diff {diff:e}");
    assert!(diff <= 1e-5, "{diff:e}");
}

/// The `f32` V-cycle has the same bits on any number of threads.
#[test]
fn the_f32_vcycle_does_not_depend_on_the_thread_count() {
    for (lat, a, free) in cases() {
        let amg = lat.amg(&a, &free);
        let n = a.nrows();
        let op_f32 = Rounded::<false>(Masked::new(&a, &free).expect("mask length"));
        let r = random_vector(n, 99);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            let mut z = vec![0.0; n];
            pool.install(|| amg.apply_with(&op_f32, &r, &mut z));
            bits(&z)
        };
        let one = run(1);
        for threads in [2, 3] {
            assert_eq!(run(threads), one, "L = {}, {threads} threads", lat.l);
        }
    }
}

/// The layout's stride holds the blocks in whole groups of eight, wastes less than a page per
/// component, and puts the six components of a block at six different places of a 4 KiB page
/// (at least 640 bytes apart: no 4K aliasing between them), at every size.
#[test]
fn the_components_of_a_block_never_share_their_place_in_a_page() {
    let sizes = (1..5000).chain([4096 * 2, 13_824, 32_768, 110_592, 262_144, 1 << 21]);
    for blocks in sizes {
        let stride = stride_f32(blocks);
        assert!(
            stride.is_multiple_of(8) && stride >= blocks && stride < blocks + 1024 + 8,
            "{blocks} blocks: stride {stride}"
        );
        for apart in 1..6 {
            let bytes = (apart * 4 * stride) % 4096;
            assert!(
                bytes.min(4096 - bytes) >= 640,
                "{blocks} blocks: components {apart} apart are {bytes} bytes apart in a page"
            );
        }
        // the padding of `to_f32` is zero, whatever its length
        let v = to_f32(&vec![1.0; 6 * blocks]);
        assert_eq!(v.len(), 6 * stride);
        assert_eq!(v.iter().filter(|&&a| a == 1.0).count(), 6 * blocks);
        assert_eq!(v[index_f32(6 * blocks - 1, stride)], 1.0);
    }
}
