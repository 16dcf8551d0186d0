//! [`LinearOperator`] for `nalgebra_sparse::CsrMatrix<f64>`.
//!
//! The product is a row-parallel sparse matrix–vector product: rows are split into chunks of
//! [`ROW_CHUNK`] rows handled by rayon tasks, and each row's sum runs over its entries in the
//! stored (column-sorted) order with a single accumulator. No row is ever split between
//! tasks, so `y` is bit-identical whatever the number of threads.
//!
//! The matrix must be square; it is assumed symmetric (only the preconditioners and the
//! solvers care).

use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

use crate::operator::LinearOperator;

/// Rows per rayon task in the CSR product.
pub const ROW_CHUNK: usize = 1024;

/// Matrices with fewer rows than this are multiplied sequentially.
const PARALLEL_MIN_ROWS: usize = 4 * ROW_CHUNK;

impl LinearOperator for CsrMatrix<f64> {
    fn dim(&self) -> usize {
        self.nrows()
    }

    /// # Panics
    /// If the matrix is not square or `x`, `y` do not have length `dim`.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        check_square_and_lengths(self, x.len(), y.len());
        let (offsets, cols, vals) = self.csr_data();
        let rows = |first_row: usize, y: &mut [f64]| {
            for (i, yi) in y.iter_mut().enumerate() {
                let row = first_row + i;
                let range = offsets[row]..offsets[row + 1];
                let mut sum = 0.0;
                for (&j, &v) in cols[range.clone()].iter().zip(&vals[range]) {
                    sum += v * x[j];
                }
                *yi = sum;
            }
        };
        if y.len() >= PARALLEL_MIN_ROWS {
            y.par_chunks_mut(ROW_CHUNK)
                .enumerate()
                .for_each(|(c, y)| rows(c * ROW_CHUNK, y));
        } else {
            rows(0, y);
        }
    }

    /// # Panics
    /// If `out` does not have length `dim`.
    fn diagonal(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.nrows(), "diagonal buffer length");
        for (i, d) in out.iter_mut().enumerate() {
            *d = entry(self, i, i);
        }
    }

    /// # Panics
    /// If `block` is zero or does not divide `dim`, or `out` does not have length
    /// `dim * block`.
    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        let n = self.nrows();
        assert!(
            block > 0 && n.is_multiple_of(block),
            "block size {block} does not divide {n}"
        );
        assert_eq!(out.len(), n * block, "diagonal block buffer length");
        out.par_chunks_mut(block * block)
            .enumerate()
            .with_min_len(64)
            .for_each(|(k, out)| write_block(self, block, k, out));
    }

    /// # Panics
    /// If `(k + 1) * block > dim` or `out.len() != block * block`.
    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        assert!(
            (k + 1) * block <= self.nrows(),
            "diagonal block {k} out of range"
        );
        assert_eq!(out.len(), block * block, "diagonal block buffer length");
        write_block(self, block, k, out);
    }

    /// Fused masked product: skips constrained columns on the fly, never touches `scratch`.
    fn apply_masked(&self, free: &[bool], x: &[f64], y: &mut [f64], _scratch: &mut Vec<f64>) {
        check_square_and_lengths(self, x.len(), y.len());
        assert_eq!(free.len(), self.nrows(), "mask length");
        let (offsets, cols, vals) = self.csr_data();
        let rows = |first_row: usize, y: &mut [f64]| {
            for (i, yi) in y.iter_mut().enumerate() {
                let row = first_row + i;
                if !free[row] {
                    *yi = x[row];
                    continue;
                }
                let range = offsets[row]..offsets[row + 1];
                let mut sum = 0.0;
                for (&j, &v) in cols[range.clone()].iter().zip(&vals[range]) {
                    if free[j] {
                        sum += v * x[j];
                    }
                }
                *yi = sum;
            }
        };
        if y.len() >= PARALLEL_MIN_ROWS {
            y.par_chunks_mut(ROW_CHUNK)
                .enumerate()
                .for_each(|(c, y)| rows(c * ROW_CHUNK, y));
        } else {
            rows(0, y);
        }
    }
}

fn check_square_and_lengths(a: &CsrMatrix<f64>, x_len: usize, y_len: usize) {
    assert_eq!(a.nrows(), a.ncols(), "CSR operator must be square");
    assert_eq!(x_len, a.ncols(), "x length");
    assert_eq!(y_len, a.nrows(), "y length");
}

/// `A[i, j]`, zero when not stored (column indices are sorted within a row).
fn entry(a: &CsrMatrix<f64>, i: usize, j: usize) -> f64 {
    let (offsets, cols, vals) = a.csr_data();
    let range = offsets[i]..offsets[i + 1];
    match cols[range.clone()].binary_search(&j) {
        Ok(pos) => vals[range.start + pos],
        Err(_) => 0.0,
    }
}

/// Writes diagonal block `k` (row-major) into `out`.
fn write_block(a: &CsrMatrix<f64>, block: usize, k: usize, out: &mut [f64]) {
    let (offsets, cols, vals) = a.csr_data();
    out.fill(0.0);
    let first = k * block;
    let end = first + block;
    for r in 0..block {
        let row = first + r;
        let range = offsets[row]..offsets[row + 1];
        let row_cols = &cols[range.clone()];
        let row_vals = &vals[range];
        let start = row_cols.partition_point(|&j| j < first);
        for (&j, &v) in row_cols[start..].iter().zip(&row_vals[start..]) {
            if j >= end {
                break;
            }
            out[r * block + (j - first)] = v;
        }
    }
}
