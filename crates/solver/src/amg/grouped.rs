//! Sparse matrices stored by row groups for the V-cycle's transfers (`P`, `Pᵀ`): the rows
//! of one group (a block: a fine node, a coarse aggregate) share one list of columns (the
//! union of their patterns) and a dense column-major value block, so a product reads one
//! column index per group instead of per entry and updates the group's rows together.
//!
//! Each row is summed over its columns in increasing order, as [`par::matvec`] sums a CSR
//! row; the padding entries are zeros, so the products equal the CSR ones (up to the sign
//! of zero results).

use std::ops::Range;

use nalgebra_sparse::CsrMatrix;

use super::blocks::Blocks;
use super::par::for_block_groups;

/// A matrix stored by row groups (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct GroupedRows {
    /// Row blocks.
    rows: Blocks,
    /// Per group, its range in `cols` (and, times the group's row count, in `vals`).
    col_ptr: Vec<usize>,
    /// Per group, start of its values.
    val_ptr: Vec<usize>,
    cols: Vec<u32>,
    /// Per group, column-major `rows × cols` values.
    vals: Vec<f64>,
    ncols: usize,
}

impl GroupedRows {
    /// Regroups the CSR matrix `a` by the row blocks `rows` (`rows.dofs() == a.nrows()`).
    pub(crate) fn new(a: &CsrMatrix<f64>, rows: &Blocks) -> Self {
        assert_eq!(rows.dofs(), a.nrows(), "row groups must cover the rows");
        let (off, a_cols, a_vals) = a.csr_data();
        let mut col_ptr = Vec::with_capacity(rows.len() + 1);
        let mut val_ptr = Vec::with_capacity(rows.len() + 1);
        let mut cols: Vec<u32> = Vec::new();
        let mut vals: Vec<f64> = Vec::new();
        let mut slot = vec![u32::MAX; a.ncols()];
        let mut union: Vec<usize> = Vec::new();
        col_ptr.push(0);
        val_ptr.push(0);
        for g in 0..rows.len() {
            let range = rows.range(g);
            union.clear();
            for i in range.clone() {
                for &j in &a_cols[off[i]..off[i + 1]] {
                    if slot[j] == u32::MAX {
                        slot[j] = 0;
                        union.push(j);
                    }
                }
            }
            union.sort_unstable();
            let s = range.len();
            let base = vals.len();
            vals.resize(base + s * union.len(), 0.0);
            for (c, &j) in union.iter().enumerate() {
                slot[j] = c as u32;
                cols.push(u32::try_from(j).expect("column index fits in u32"));
            }
            for (r, i) in range.enumerate() {
                for p in off[i]..off[i + 1] {
                    let c = slot[a_cols[p]] as usize;
                    vals[base + c * s + r] = a_vals[p];
                }
            }
            for &j in &union {
                slot[j] = u32::MAX;
            }
            col_ptr.push(cols.len());
            val_ptr.push(vals.len());
        }
        Self {
            rows: rows.clone(),
            col_ptr,
            val_ptr,
            cols,
            vals,
            ncols: a.ncols(),
        }
    }

    /// Stored values, padding included.
    #[cfg(test)]
    pub(crate) fn stored(&self) -> usize {
        self.vals.len()
    }

    /// `y = A x` (`ADD = false`) or `y ← y + A x` (`ADD = true`).
    pub(crate) fn apply<const ADD: bool>(&self, x: &[f64], y: &mut [f64]) {
        assert!(
            x.len() == self.ncols && y.len() == self.rows.dofs(),
            "grouped product: length mismatch"
        );
        for_block_groups(self.rows.ptr(), y, &|range: Range<usize>, y: &mut [f64]| {
            let first = self.rows.ptr()[range.start];
            for g in range {
                let dofs = self.rows.range(g);
                let out = &mut y[dofs.start - first..dofs.end - first];
                let cols = &self.cols[self.col_ptr[g]..self.col_ptr[g + 1]];
                let vals = &self.vals[self.val_ptr[g]..self.val_ptr[g + 1]];
                match out.len() {
                    0 => {}
                    6 => group::<6, ADD>(cols, vals, x, out),
                    3 => group::<3, ADD>(cols, vals, x, out),
                    s => {
                        let mut acc = [0.0f64; 64];
                        if s <= acc.len() {
                            for (c, &j) in cols.iter().enumerate() {
                                let xj = x[j as usize];
                                for (a, &v) in acc[..s].iter_mut().zip(&vals[c * s..(c + 1) * s]) {
                                    *a += v * xj;
                                }
                            }
                            for (o, &a) in out.iter_mut().zip(&acc[..s]) {
                                *o = if ADD { *o + a } else { a };
                            }
                        } else {
                            for (r, o) in out.iter_mut().enumerate() {
                                let mut a = 0.0;
                                for (c, &j) in cols.iter().enumerate() {
                                    a += vals[c * s + r] * x[j as usize];
                                }
                                *o = if ADD { *o + a } else { a };
                            }
                        }
                    }
                }
            }
        });
    }
}

/// One group of `S` rows.
#[inline(always)]
fn group<const S: usize, const ADD: bool>(cols: &[u32], vals: &[f64], x: &[f64], out: &mut [f64]) {
    let mut acc = [0.0f64; S];
    for (&j, v) in cols.iter().zip(vals.chunks_exact(S)) {
        let xj = x[j as usize];
        for a in 0..S {
            acc[a] += v[a] * xj;
        }
    }
    for (o, &a) in out.iter_mut().zip(&acc) {
        *o = if ADD { *o + a } else { a };
    }
}

#[cfg(test)]
mod tests {
    use nalgebra_sparse::CooMatrix;

    use super::*;
    use crate::amg::par;

    #[test]
    fn grouped_products_equal_csr_products() {
        let (m, n) = (14, 9);
        let mut coo = CooMatrix::new(m, n);
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as f64 / (1u64 << 31) as f64
        };
        for i in 0..m {
            for j in 0..n {
                if next() < 0.4 {
                    coo.push(i, j, next() - 0.5);
                }
            }
        }
        let a = CsrMatrix::from(&coo);
        let x: Vec<f64> = (0..n).map(|_| next() - 0.5).collect();
        for blocks in [
            Blocks::uniform(7, 2),
            Blocks::from_sizes([6, 0, 3, 5]),
            Blocks::from_sizes([14]),
        ] {
            let g = GroupedRows::new(&a, &blocks);
            assert!(g.stored() >= a.nnz());
            let mut y_csr = vec![0.0; m];
            par::matvec(&a, &x, &mut y_csr);
            let mut y = vec![1.0; m];
            g.apply::<false>(&x, &mut y);
            assert_eq!(y, y_csr);
            let mut y_add = vec![1.0; m];
            g.apply::<true>(&x, &mut y_add);
            let mut y_ref = vec![1.0; m];
            par::matvec_add(&a, &x, &mut y_ref);
            assert_eq!(y_add, y_ref);
        }
    }
}
