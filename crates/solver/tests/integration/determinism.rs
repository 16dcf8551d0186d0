//! Results are bit-identical whatever the rayon thread count.

use rayon::ThreadPoolBuilder;
use solver::vector::{self, CHUNK_LEN, PARALLEL_MIN_LEN};
use solver::{
    BlockJacobi, CgSettings, CgWorkspace, ConjugateGradient, LinearOperator, Preconditioner,
};

use super::common::{B, bits, grid_matrix, random_vector};

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

#[test]
fn dot_product_is_bit_identical_across_thread_counts() {
    let n = 25 * CHUNK_LEN + 123;
    assert!(n > 4 * PARALLEL_MIN_LEN);
    let x = random_vector(n, 91);
    let y = random_vector(n, 92);
    let one = in_pool(1, || vector::dot(&x, &y));
    let two = in_pool(2, || vector::dot(&x, &y));
    let three = in_pool(3, || vector::dot(&x, &y));
    assert_eq!(one.to_bits(), two.to_bits());
    assert_eq!(one.to_bits(), three.to_bits());
    // And it is a correct dot product.
    let naive: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
    assert!((one - naive).abs() <= 1e-10 * naive.abs().max(1.0));
}

#[test]
fn cg_solution_is_bit_identical_across_thread_counts() {
    // 100 × 90 nodes × 6 DOFs = 54 000 DOFs: several chunks, above the parallel threshold.
    let a = grid_matrix(100, 90, 2.0, 93);
    let n = a.nrows();
    assert!(n > PARALLEL_MIN_LEN);
    assert!(n > 6 * CHUNK_LEN);
    let b = random_vector(n, 94);
    let precond = BlockJacobi::new(&a, B).expect("SPD blocks");
    let settings = CgSettings {
        rel_tol: 1e-8,
        max_iter: 2000,
    };
    let run = |threads| {
        in_pool(threads, || {
            let mut x = vec![0.0; n];
            let mut ws = CgWorkspace::new(n);
            let report = ConjugateGradient::new(settings)
                .solve(&a, &precond, &b, &mut x, &mut ws)
                .expect("converges");
            let mut ax = vec![0.0; n];
            a.apply(&x, &mut ax);
            let mut z = vec![0.0; n];
            precond.apply(&b, &mut z);
            (x, report, ax, z)
        })
    };
    let (x1, r1, ax1, z1) = run(1);
    let (x2, r2, ax2, z2) = run(2);
    assert!(r1.iterations > 5);
    assert_eq!(r1, r2);
    assert_eq!(bits(&x1), bits(&x2));
    assert_eq!(bits(&ax1), bits(&ax2));
    assert_eq!(bits(&z1), bits(&z2));
}
