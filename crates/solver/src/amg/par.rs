//! Deterministic parallel kernels of the hierarchy: work is split only between independent
//! rows or blocks (never inside a sum), so results do not depend on the thread count.

use std::ops::Range;

use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

/// Rows (or DOFs) per task.
const GROUP: usize = 2048;

/// Below this many rows (DOFs) everything runs sequentially.
const PARALLEL_MIN: usize = 4 * GROUP;

/// A bundle of slices indexed alike that can be split at a DOF offset.
pub(crate) trait Split: Send + Sized {
    /// Splits at `mid` (left part holds the first `mid` entries).
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl Split for &mut [f64] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl Split for &[f64] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[f64]>::split_at(self, mid)
    }
}

impl<A: Split, B: Split> Split for (A, B) {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        ((a0, b0), (a1, b1))
    }
}

impl<A: Split, B: Split, C: Split> Split for (A, B, C) {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        let (c0, c1) = self.2.split_at(mid);
        ((a0, b0, c0), (a1, b1, c1))
    }
}

/// Calls `f(blocks, lanes)` on groups of consecutive blocks (`ptr` is the block pointer
/// array), the lanes of each call starting at the group's first DOF. Groups run in parallel
/// for large levels; the grouping depends only on `ptr`.
pub(crate) fn for_block_groups<S, F>(ptr: &[usize], lanes: S, f: &F)
where
    S: Split,
    F: Fn(Range<usize>, S) + Sync,
{
    let nblocks = ptr.len() - 1;
    let parallel = ptr[nblocks] >= PARALLEL_MIN;
    recurse(ptr, 0, nblocks, lanes, f, parallel);
}

fn recurse<S, F>(ptr: &[usize], lo: usize, hi: usize, lanes: S, f: &F, parallel: bool)
where
    S: Split,
    F: Fn(Range<usize>, S) + Sync,
{
    if hi - lo < 2 || ptr[hi] - ptr[lo] <= GROUP {
        f(lo..hi, lanes);
        return;
    }
    let mid = lo + (hi - lo) / 2;
    let (left, right) = lanes.split_at(ptr[mid] - ptr[lo]);
    if parallel {
        rayon::join(
            || recurse(ptr, lo, mid, left, f, parallel),
            || recurse(ptr, mid, hi, right, f, parallel),
        );
    } else {
        recurse(ptr, lo, mid, left, f, parallel);
        recurse(ptr, mid, hi, right, f, parallel);
    }
}

/// Row-parallel driver: `f(first_row, y_chunk)` over chunks of `y`.
pub(crate) fn rows<F>(y: &mut [f64], f: F)
where
    F: Fn(usize, &mut [f64]) + Sync,
{
    if y.len() >= PARALLEL_MIN {
        y.par_chunks_mut(GROUP)
            .enumerate()
            .for_each(|(c, y)| f(c * GROUP, y));
    } else {
        f(0, y);
    }
}

/// `Σ_j a_ij x_j` over row `i`, in stored order.
#[inline]
fn row_dot(a: &CsrMatrix<f64>, i: usize, x: &[f64]) -> f64 {
    let (offsets, cols, vals) = a.csr_data();
    let range = offsets[i]..offsets[i + 1];
    let mut sum = 0.0;
    for (&j, &v) in cols[range.clone()].iter().zip(&vals[range]) {
        sum += v * x[j];
    }
    sum
}

/// `y = A x` for a (possibly rectangular) CSR matrix.
pub(crate) fn matvec(a: &CsrMatrix<f64>, x: &[f64], y: &mut [f64]) {
    assert!(
        x.len() == a.ncols() && y.len() == a.nrows(),
        "matvec: length mismatch"
    );
    rows(y, |first, y| {
        for (k, yi) in y.iter_mut().enumerate() {
            *yi = row_dot(a, first + k, x);
        }
    });
}

/// `y ← y + A x`.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn matvec_add(a: &CsrMatrix<f64>, x: &[f64], y: &mut [f64]) {
    assert!(
        x.len() == a.ncols() && y.len() == a.nrows(),
        "matvec_add: length mismatch"
    );
    rows(y, |first, y| {
        for (k, yi) in y.iter_mut().enumerate() {
            *yi += row_dot(a, first + k, x);
        }
    });
}

/// `r ← r − A x`.
pub(crate) fn matvec_sub(a: &CsrMatrix<f64>, x: &[f64], r: &mut [f64]) {
    assert!(
        x.len() == a.ncols() && r.len() == a.nrows(),
        "matvec_sub: length mismatch"
    );
    rows(r, |first, r| {
        for (k, ri) in r.iter_mut().enumerate() {
            *ri -= row_dot(a, first + k, x);
        }
    });
}

/// `r = b − A x`.
pub(crate) fn residual(a: &CsrMatrix<f64>, b: &[f64], x: &[f64], r: &mut [f64]) {
    assert!(
        x.len() == a.ncols() && r.len() == a.nrows() && b.len() == r.len(),
        "residual: length mismatch"
    );
    rows(r, |first, r| {
        for (k, ri) in r.iter_mut().enumerate() {
            *ri = b[first + k] - row_dot(a, first + k, x);
        }
    });
}

/// Computes the rows of a sparse matrix in parallel (`row(i, cols, vals)` appends row `i`'s
/// entries), concatenated in row order into a CSR matrix with `ncols` columns. Every row is
/// computed independently, so the result does not depend on the thread count.
pub(crate) fn build_rows<S, I, F>(nrows: usize, ncols: usize, init: I, row: F) -> CsrMatrix<f64>
where
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize, &mut Vec<usize>, &mut Vec<f64>) + Sync + Send,
{
    // Chunks of rows computed in parallel, each into its own buffers.
    let chunk = GROUP / 4;
    let parts: Vec<(Vec<usize>, Vec<usize>, Vec<f64>)> = (0..nrows.div_ceil(chunk))
        .into_par_iter()
        .map_init(&init, |state, c| {
            let rows = c * chunk..((c + 1) * chunk).min(nrows);
            let mut counts = Vec::with_capacity(rows.len());
            let mut cols = Vec::new();
            let mut vals = Vec::new();
            for i in rows {
                let before = cols.len();
                row(state, i, &mut cols, &mut vals);
                counts.push(cols.len() - before);
            }
            (counts, cols, vals)
        })
        .collect();
    let nnz: usize = parts.iter().map(|p| p.1.len()).sum();
    let mut offsets = Vec::with_capacity(nrows + 1);
    let mut cols = Vec::with_capacity(nnz);
    let mut vals = Vec::with_capacity(nnz);
    offsets.push(0);
    for (counts, c, v) in parts {
        let mut end = cols.len();
        for k in counts {
            end += k;
            offsets.push(end);
        }
        cols.extend_from_slice(&c);
        vals.extend_from_slice(&v);
    }
    CsrMatrix::try_from_csr_data(nrows, ncols, offsets, cols, vals)
        .expect("rows are built with sorted, unique, in-range column indices")
}

/// The transpose of a CSR matrix (sequential counting sort: entries of each row of the
/// transpose come in increasing column order, so the result is deterministic).
pub(crate) fn transpose(a: &CsrMatrix<f64>) -> CsrMatrix<f64> {
    let (offsets, cols, vals) = a.csr_data();
    let (m, n) = (a.nrows(), a.ncols());
    let mut t_off = vec![0usize; n + 1];
    for &j in cols {
        t_off[j + 1] += 1;
    }
    for j in 0..n {
        t_off[j + 1] += t_off[j];
    }
    let mut next = t_off.clone();
    let mut t_cols = vec![0usize; cols.len()];
    let mut t_vals = vec![0.0; cols.len()];
    for i in 0..m {
        for p in offsets[i]..offsets[i + 1] {
            let j = cols[p];
            let q = next[j];
            next[j] += 1;
            t_cols[q] = i;
            t_vals[q] = vals[p];
        }
    }
    CsrMatrix::try_from_csr_data(n, m, t_off, t_cols, t_vals)
        .expect("transpose of a valid CSR matrix is valid")
}

/// Position of entry `(i, j)` in the value array, if stored.
#[inline]
pub(crate) fn find(a: &CsrMatrix<f64>, i: usize, j: usize) -> Option<usize> {
    let (offsets, cols, _) = a.csr_data();
    let range = offsets[i]..offsets[i + 1];
    cols[range.clone()]
        .binary_search(&j)
        .ok()
        .map(|p| range.start + p)
}
