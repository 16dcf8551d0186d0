//! Where an update of the hierarchy reads the new values of the changed fine rows: the
//! caller's whole matrix, or a function that computes the entries on demand.
//!
//! A file of its own so that `hierarchy` (which reads the rows) and the [`Amg`](super::Amg)
//! methods in `mod.rs` (which take them from the caller) both depend on it, and `hierarchy`
//! on nothing of `mod.rs`.

use nalgebra_sparse::CsrMatrix;

/// Entries of a matrix computed on demand: `rows(i, cols, out)` sets `out[k] = A[i, cols[k]]`
/// (see [`Amg::update_rows_with`](super::Amg::update_rows_with)).
pub type MatrixRows<'a> = dyn Fn(usize, &[usize], &mut [f64]) + 'a;

/// Where [`Hierarchy::update`](super::hierarchy::Hierarchy::update) reads the new values of
/// the changed fine rows.
#[derive(Clone, Copy)]
pub(crate) enum FineRows<'a> {
    /// The caller's whole matrix (same pattern as the fine copy).
    Csr(&'a CsrMatrix<f64>),
    /// `rows(i, cols, out)`: `out[k] = A[i, cols[k]]` over the fine copy's pattern; the
    /// entries of unchanged rows in changed columns follow by symmetry.
    Computed(&'a MatrixRows<'a>),
}
