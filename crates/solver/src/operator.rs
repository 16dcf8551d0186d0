//! The operator abstraction every solver in this crate works against.
//!
//! A [`LinearOperator`] is a symmetric (positive definite, on the subspace being solved)
//! linear map `y = A x` of dimension [`dim`](LinearOperator::dim). Besides the product it
//! exposes its diagonal and its `B×B` diagonal blocks, which is all Jacobi and block-Jacobi
//! preconditioning needs. Implementations must be deterministic: the same `x` gives the same
//! `y` bit for bit, whatever the number of rayon threads.

use crate::operator_f32::OperatorF32;

/// What [`LinearOperator::apply_streamed`] hands each finished piece of `A x` to:
/// `(first row, x entries of the piece, A x entries of the piece)`.
pub type FinishPiece<'a> = dyn FnMut(usize, &mut [f64], &[f64]) + 'a;

/// A square linear operator `y = A x` on `f64` vectors.
pub trait LinearOperator: Sync {
    /// Number of rows (= columns).
    fn dim(&self) -> usize;

    /// Computes `y = A x`. `x` and `y` have length [`dim`](Self::dim); `y` is overwritten.
    fn apply(&self, x: &[f64], y: &mut [f64]);

    /// Writes the diagonal `A_ii` into `out` (length `dim`).
    fn diagonal(&self, out: &mut [f64]);

    /// Writes the `block × block` diagonal blocks of `A` into `out`, block after block, each
    /// row-major: `out[k*block*block + r*block + c] = A[k*block + r, k*block + c]`.
    /// `dim` must be a multiple of `block`; `out` has length `dim * block`.
    fn diagonal_blocks(&self, block: usize, out: &mut [f64]);

    /// Writes the single diagonal block number `k` (rows and columns `k*block .. (k+1)*block`)
    /// into `out` (length `block * block`), row-major like
    /// [`diagonal_blocks`](Self::diagonal_blocks).
    ///
    /// Used to refresh only a few blocks of a preconditioner after a local change (a broken
    /// beam changes the blocks of its two end nodes only). The provided implementation is
    /// slow: it applies the operator to `block` unit vectors and allocates two vectors of
    /// length `dim`. Operators with cheap entry access (CSR, [`Masked`](crate::Masked))
    /// override it.
    ///
    /// # Panics
    /// If `(k + 1) * block > dim` or `out.len() != block * block`.
    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        let n = self.dim();
        assert!(
            (k + 1) * block <= n,
            "diagonal block {k} of size {block} out of range"
        );
        assert_eq!(out.len(), block * block, "diagonal block buffer length");
        let mut e = vec![0.0; n];
        let mut column = vec![0.0; n];
        let first = k * block;
        for c in 0..block {
            e[first + c] = 1.0;
            self.apply(&e, &mut column);
            e[first + c] = 0.0;
            for r in 0..block {
                out[r * block + c] = column[first + r];
            }
        }
    }

    /// Computes the masked product `y = P A P x + (I − P) x`, where `P` zeroes the entries
    /// whose `free` flag is `false` (see [`Masked`](crate::Masked)).
    ///
    /// `scratch` is a reusable buffer: the provided implementation resizes it to `dim` on
    /// first use (one allocation) and stores `P x` there. Implementations that can skip the
    /// constrained entries on the fly (CSR) override it and leave `scratch` untouched.
    ///
    /// # Panics
    /// If `free`, `x` or `y` do not have length `dim`.
    fn apply_masked(&self, free: &[bool], x: &[f64], y: &mut [f64], scratch: &mut Vec<f64>) {
        let n = self.dim();
        assert_eq!(free.len(), n, "mask length");
        assert_eq!(x.len(), n, "x length");
        assert_eq!(y.len(), n, "y length");
        scratch.resize(n, 0.0);
        for ((s, &xi), &f) in scratch.iter_mut().zip(x).zip(free) {
            *s = if f { xi } else { 0.0 };
        }
        self.apply(scratch, y);
        for ((yi, &xi), &f) in y.iter_mut().zip(x).zip(free) {
            if !f {
                *yi = xi;
            }
        }
    }

    /// Computes `y = A x` in pieces, in increasing order of the rows, and hands every
    /// finished piece to `finish(first, x_piece, y_piece)`: rows `first .. first + len` of
    /// `y`, with the same entries of `x`, which `finish` may overwrite (once a piece is handed
    /// out, the operator reads none of those entries of `x` again). Every piece starts and
    /// ends at a multiple of `align`; the pieces cover all rows, each once.
    ///
    /// Returns `false`, without touching `x` or calling `finish`, when the operator does not
    /// compute its rows in order (the provided implementation, or a parallel product). The
    /// caller then applies the operator and makes its own pass over the result.
    ///
    /// Use it to fuse the product with a pass that consumes `A x` row by row and updates `x`
    /// (a smoother step: the [`Amg`](crate::Amg) V-cycle's fine level), so that `y` is never
    /// written to memory and the vectors are read while they are still in cache. Results
    /// must not depend on whether the product was streamed.
    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        let _ = (align, x, finish);
        false
    }

    /// The same operator's product in `f32` on component-major vectors, if it
    /// has one (see [`OperatorF32`]); used by the [`Amg`](crate::Amg) V-cycle's fine
    /// level. Operators with blocks of six DOFs may offer it; the default has none.
    fn operator_f32(&self) -> Option<&dyn OperatorF32> {
        None
    }
}

impl<T: LinearOperator + ?Sized> LinearOperator for &T {
    fn dim(&self) -> usize {
        (**self).dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        (**self).apply(x, y)
    }

    fn diagonal(&self, out: &mut [f64]) {
        (**self).diagonal(out)
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        (**self).diagonal_blocks(block, out)
    }

    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        (**self).diagonal_block(block, k, out)
    }

    fn apply_masked(&self, free: &[bool], x: &[f64], y: &mut [f64], scratch: &mut Vec<f64>) {
        (**self).apply_masked(free, x, y, scratch)
    }

    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        (**self).apply_streamed(align, x, finish)
    }

    fn operator_f32(&self) -> Option<&dyn OperatorF32> {
        (**self).operator_f32()
    }
}

impl<T: LinearOperator + ?Sized> LinearOperator for Box<T> {
    fn dim(&self) -> usize {
        (**self).dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        (**self).apply(x, y)
    }

    fn diagonal(&self, out: &mut [f64]) {
        (**self).diagonal(out)
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        (**self).diagonal_blocks(block, out)
    }

    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        (**self).diagonal_block(block, k, out)
    }

    fn apply_masked(&self, free: &[bool], x: &[f64], y: &mut [f64], scratch: &mut Vec<f64>) {
        (**self).apply_masked(free, x, y, scratch)
    }

    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        (**self).apply_streamed(align, x, finish)
    }

    fn operator_f32(&self) -> Option<&dyn OperatorF32> {
        (**self).operator_f32()
    }
}
