//! The V-cycle with the fine level applied by the caller's operator (`Amg::apply_with`,
//! `Amg::with_fine`) is the V-cycle with the hierarchy's own CSR copy, up to rounding.

use nalgebra_sparse::CsrMatrix;
use solver::{FinishPiece, LinearOperator, Masked, Preconditioner};

use super::super::common::{random_vector, rel_diff};
use super::lattice::{Lattice, cg_solve, dot};

/// The masked operator `P A P + (I − P)` (or `P A P` with `ZERO_ROWS`), every row summed in
/// reverse stored order: the same matrix as the hierarchy's fine copy with different
/// rounding.
struct Reversed<'a, const ZERO_ROWS: bool> {
    a: &'a CsrMatrix<f64>,
    free: &'a [bool],
}

impl<const ZERO_ROWS: bool> LinearOperator for Reversed<'_, ZERO_ROWS> {
    fn dim(&self) -> usize {
        self.a.nrows()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let (off, cols, vals) = self.a.csr_data();
        for (i, yi) in y.iter_mut().enumerate() {
            if !self.free[i] {
                *yi = if ZERO_ROWS { 0.0 } else { x[i] };
                continue;
            }
            let mut s = 0.0;
            for p in (off[i]..off[i + 1]).rev() {
                if self.free[cols[p]] {
                    s += vals[p] * x[cols[p]];
                }
            }
            *yi = s;
        }
    }

    fn diagonal(&self, _out: &mut [f64]) {
        unimplemented!("not needed by the V-cycle")
    }

    fn diagonal_blocks(&self, _block: usize, _out: &mut [f64]) {
        unimplemented!("not needed by the V-cycle")
    }
}

#[test]
fn vcycle_with_a_caller_operator_matches_the_csr_vcycle() {
    // Two levels (L = 8) and three (L = 12), damaged, with floating-free masks.
    for (l, damage, seed) in [(8, 0.2, 5), (12, 0.1, 6)] {
        let mut lat = Lattice::new(l);
        lat.damage(damage, seed);
        let a = lat.assemble();
        let free = lat.mask();
        let amg = lat.amg(&a, &free);
        let n = a.nrows();
        let masked = Masked::new(&a, &free).expect("mask length");
        let identity_rows = Reversed::<false> { a: &a, free: &free };
        let zero_rows = Reversed::<true> { a: &a, free: &free };
        for s in 0..3 {
            let r = random_vector(n, 40 + s);
            let mut z = vec![0.0; n];
            amg.apply(&r, &mut z);
            let mut z_masked = vec![0.0; n];
            amg.apply_with(&masked, &r, &mut z_masked);
            let mut z_identity = vec![0.0; n];
            amg.with_fine(&identity_rows).apply(&r, &mut z_identity);
            let mut z_zero = vec![0.0; n];
            amg.with_fine(&zero_rows).apply(&r, &mut z_zero);
            for (name, other) in [
                ("Masked", &z_masked),
                ("identity rows", &z_identity),
                ("zero rows", &z_zero),
            ] {
                let diff = rel_diff(other, &z);
                println!(
                    "L = {l}, {} levels, {name}: rel. diff {diff:e}",
                    amg.num_levels()
                );
                assert!(diff <= 1e-12, "{name}: {diff:e}");
            }
            // Constrained entries pass through unchanged.
            for i in 0..n {
                if !free[i] {
                    assert_eq!(z_identity[i], r[i]);
                }
            }
        }
        // Still symmetric positive definite.
        let pre = amg.with_fine(&identity_rows);
        assert_eq!(pre.dim(), Some(n));
        assert_eq!(pre.name(), amg.name());
        let x = random_vector(n, 90);
        let y = random_vector(n, 91);
        let (mut mx, mut my) = (vec![0.0; n], vec![0.0; n]);
        pre.apply(&x, &mut mx);
        pre.apply(&y, &mut my);
        let scale = dot(&x, &mx).abs().max(dot(&y, &my).abs());
        assert!((dot(&x, &my) - dot(&y, &mx)).abs() <= 1e-12 * scale);
        assert!(dot(&x, &mx) > 0.0);
    }
}

/// The crate's masked operator `P A P + (I − P)` ([`Masked`]), which can also hand out its
/// product in pieces of uneven sizes (`STREAMS`): all rows are computed first, so `finish`
/// may overwrite `x`.
struct Pieces<'a, const STREAMS: bool>(Masked<'a, &'a CsrMatrix<f64>>);

impl<const STREAMS: bool> LinearOperator for Pieces<'_, STREAMS> {
    fn dim(&self) -> usize {
        self.0.dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.0.apply(x, y);
    }

    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        if !STREAMS {
            return false;
        }
        let mut y = vec![0.0; x.len()];
        self.apply(x, &mut y);
        let (mut first, mut size) = (0, 0);
        while first < x.len() {
            size = size % 5 + 1;
            let end = (first + size * align).min(x.len());
            finish(first, &mut x[first..end], &y[first..end]);
            first = end;
        }
        true
    }

    fn diagonal(&self, out: &mut [f64]) {
        self.0.diagonal(out);
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        self.0.diagonal_blocks(block, out);
    }
}

/// Streaming the fine products (the smoother steps then run on each piece as it comes)
/// changes no bit of the V-cycle, nor of a CG solve with it.
#[test]
fn a_streamed_fine_operator_gives_the_vcycle_bit_for_bit() {
    for (l, damage, seed) in [(8, 0.2, 5), (12, 0.1, 6)] {
        let mut lat = Lattice::new(l);
        lat.damage(damage, seed);
        let a = lat.assemble();
        let free = lat.mask();
        let amg = lat.amg(&a, &free);
        let n = a.nrows();
        let passes = Pieces::<false>(Masked::new(&a, &free).expect("mask length"));
        let streamed = Pieces::<true>(Masked::new(&a, &free).expect("mask length"));
        let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
        for s in 0..3 {
            let r = random_vector(n, 60 + s);
            let (mut z, mut z_streamed) = (vec![0.0; n], vec![0.0; n]);
            amg.with_fine(&passes).apply(&r, &mut z);
            amg.with_fine(&streamed).apply(&r, &mut z_streamed);
            assert_eq!(bits(&z_streamed), bits(&z), "L = {l}, vector {s}");
            assert!(z.iter().any(|v| *v != 0.0), "a non-trivial result");
        }
        let (b, x0) = lat.tension_rhs(&a, &free);
        let (x, iterations) = cg_solve(&a, &free, &amg.with_fine(&passes), &b, &x0, 1e-10);
        let (x_s, iterations_s) = cg_solve(&a, &free, &amg.with_fine(&streamed), &b, &x0, 1e-10);
        assert_eq!(iterations_s, iterations);
        assert_eq!(bits(&x_s), bits(&x));
    }
}

#[test]
fn cg_with_a_caller_fine_operator_converges_like_the_csr_vcycle() {
    let mut lat = Lattice::new(10);
    lat.damage(0.15, 8);
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg(&a, &free);
    let (b, x0) = lat.tension_rhs(&a, &free);
    let (x, iterations) = cg_solve(&a, &free, &amg, &b, &x0, 1e-10);
    let op = Reversed::<false> { a: &a, free: &free };
    let (x_fine, iterations_fine) = cg_solve(&a, &free, &amg.with_fine(&op), &b, &x0, 1e-10);
    println!("{iterations} iterations with the CSR V-cycle, {iterations_fine} with the caller's");
    assert!(iterations_fine.abs_diff(iterations) <= 1);
    assert!(rel_diff(&x_fine, &x) <= 1e-8);
}

#[test]
#[should_panic(expected = "fine operator dimension")]
fn a_fine_operator_of_the_wrong_dimension_is_refused() {
    let lat = Lattice::new(6);
    let a = lat.assemble();
    let free = lat.mask();
    let amg = lat.amg(&a, &free);
    let small = Lattice::new(5);
    let a5 = small.assemble();
    let free5 = small.mask();
    let op = Masked::new(&a5, &free5).expect("mask length");
    let _ = amg.with_fine(&op);
}
