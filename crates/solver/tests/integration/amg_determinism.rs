//! Setup, V-cycle, incremental update and CG with AMG are bit-identical whatever the rayon
//! thread count.

use rayon::ThreadPoolBuilder;
use solver::vector::PARALLEL_MIN_LEN;

use super::super::common::bits;
use super::lattice::{Lattice, cg_solve};

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

#[test]
fn amg_is_bit_identical_across_thread_counts() {
    // 18³ nodes × 6 = 34 992 DOFs: above every parallel threshold.
    let l = 18;
    let mut lat = Lattice::new(l);
    lat.damage(0.15, 71);
    let a = lat.assemble();
    let free = lat.mask();
    assert!(a.nrows() >= PARALLEL_MIN_LEN);
    let (b, x0) = lat.tension_rhs(&a, &free);
    let mut lat2 = lat.clone();
    let beam = (0..lat2.beams.len())
        .find(|&bm| lat2.intact[bm] && lat2.beams[bm].0 == super::lattice::node(l, 9, 9, 9))
        .expect("intact beam");
    lat2.intact[beam] = false;
    let a2 = lat2.assemble();
    let free2 = lat2.mask();
    let (lo, hi, _) = lat2.beams[beam];
    let run = |threads| {
        in_pool(threads, || {
            let mut amg = lat.amg(&a, &free);
            let (x, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-8);
            amg.update_rows(&a2, &free2, &[lo, hi]).expect("update");
            let (x2, iterations2) = cg_solve(&a2, &free2, &amg, &b, &x, 1e-8);
            let coarse: Vec<Vec<u64>> = (0..amg.num_levels())
                .map(|lev| bits(amg.level_operator(lev).expect("level").values()))
                .collect();
            (bits(&x), iterations, bits(&x2), iterations2, coarse)
        })
    };
    let one = run(1);
    let two = run(2);
    println!("L = {l}: {} and {} iterations", one.1, one.3);
    assert!(one.1 > 3);
    assert_eq!(one.1, two.1);
    assert_eq!(one.3, two.3);
    assert!(
        one.0 == two.0,
        "CG solutions differ between 1 and 2 threads"
    );
    assert!(one.2 == two.2, "CG solutions after update differ");
    assert!(one.4 == two.4, "level operators differ");
}
