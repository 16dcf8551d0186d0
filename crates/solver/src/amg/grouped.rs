//! Sparse matrices stored by row groups for the V-cycle's transfers (`P`, `Pᵀ`): the rows
//! of one group (a block: a fine node, a coarse aggregate) share one list of columns (the
//! union of their patterns) and a dense column-major value block, so a product reads one
//! column index per group instead of per entry and updates the group's rows together.
//!
//! The values are stored in `f32` (rounded once from the `f64` matrix)
//! and every product is computed in `f64`: these matrices are only ever the V-cycle's, which
//! needs a fixed linear map close to the exact one, not the exact one, and their values are
//! what the V-cycle reads most (`docs/benchmarks.md`, "Figures moved from the type docs",
//! "transfers"). `Pᵀ` built from `P` rounds the same numbers, so it stays the exact
//! transpose of the stored `P` and the V-cycle stays symmetric.
//!
//! The transfers never change between rebuilds ([`GroupedRows::fixed`]), and on a regular
//! lattice most of their row groups repeat the same values in other columns (a fine node's
//! prolongator rows depend on its place in its aggregate and on the beams around it): a
//! fixed matrix keeps one copy of each distinct value block, bit for bit, and its groups
//! point to it. Where the transfers no longer fit in the caches this makes the breaks
//! faster, with the same bits (`docs/benchmarks.md` §11, "Cost of a V-cycle").
//!
//! Each row is summed over its columns in increasing order, as
//! [`par::matvec`](super::par::matvec) sums a CSR row; the padding entries are zeros, so the
//! products equal the CSR products of the rounded matrix (up to the sign of zero results).

use std::ops::Range;

use nalgebra_sparse::CsrMatrix;

use super::blocks::Blocks;
use super::par::for_block_groups;
use super::share::{Shared, share_tail};

/// A matrix stored by row groups (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct GroupedRows {
    /// Row blocks.
    rows: Blocks,
    /// Per group, its range in `cols`.
    col_ptr: Vec<usize>,
    /// Per group, the start of its `rows × cols` values in `vals`; groups of a fixed matrix
    /// whose values are equal bit for bit share one copy.
    val_start: Vec<usize>,
    cols: Vec<u32>,
    /// Per group, column-major `rows × cols` values, rounded to `f32`.
    vals: Vec<f32>,
    ncols: usize,
    /// Position in `vals` of every stored entry of the CSR matrix it was built from (empty
    /// for a copy that is never refreshed, [`GroupedRows::fixed`]).
    pos: Vec<u32>,
}

/// What a product does with the rows it computes (`acc`, a row of `A x`), as a constant:
/// `y = acc`.
const SET: u8 = 0;
/// `y ← y + acc`.
const ADD: u8 = 1;
/// `y ← y − acc`.
const SUB: u8 = 2;
/// `y = b − acc`.
const RESIDUAL: u8 = 3;

impl GroupedRows {
    /// Regroups the CSR matrix `a` by the row blocks `rows` (`rows.dofs() == a.nrows()`),
    /// keeping the map that [`refresh_rows`](Self::refresh_rows) needs.
    pub(crate) fn new(a: &CsrMatrix<f64>, rows: &Blocks) -> Self {
        Self::build(a, rows, true)
    }

    /// As [`new`](Self::new), for a matrix whose values never change (the prolongators):
    /// without the refresh map (4 bytes per entry).
    pub(crate) fn fixed(a: &CsrMatrix<f64>, rows: &Blocks) -> Self {
        Self::build(a, rows, false)
    }

    fn build(a: &CsrMatrix<f64>, rows: &Blocks, refreshable: bool) -> Self {
        assert_eq!(rows.dofs(), a.nrows(), "row groups must cover the rows");
        let (off, a_cols, a_vals) = a.csr_data();
        let mut col_ptr = Vec::with_capacity(rows.len() + 1);
        let mut val_start = Vec::with_capacity(rows.len());
        let mut shared = Shared::new();
        let mut cols: Vec<u32> = Vec::new();
        let mut vals: Vec<f32> = Vec::new();
        let mut pos = vec![0u32; if refreshable { a.nnz() } else { 0 }];
        let mut slot = vec![u32::MAX; a.ncols()];
        let mut union: Vec<usize> = Vec::new();
        col_ptr.push(0);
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
                    let at = base + slot[a_cols[p]] as usize * s + r;
                    vals[at] = a_vals[p] as f32;
                    if refreshable {
                        pos[p] = u32::try_from(at).expect("value index fits in u32");
                    }
                }
            }
            for &j in &union {
                slot[j] = u32::MAX;
            }
            col_ptr.push(cols.len());
            val_start.push(if refreshable {
                base
            } else {
                share_tail(&mut vals, &mut shared, base)
            });
        }
        Self {
            rows: rows.clone(),
            col_ptr,
            val_start,
            cols,
            vals,
            ncols: a.ncols(),
            pos,
        }
    }

    /// Copies the values of rows `rows` from `a` (the CSR matrix this was built from, same
    /// pattern, new values).
    pub(crate) fn refresh_rows(&mut self, a: &CsrMatrix<f64>, rows: &[usize]) {
        assert_eq!(a.nnz(), self.pos.len(), "grouped refresh: pattern changed");
        let (off, _, a_vals) = a.csr_data();
        for &i in rows {
            for p in off[i]..off[i + 1] {
                self.vals[self.pos[p] as usize] = a_vals[p] as f32;
            }
        }
    }

    /// Stored values, padding included.
    #[cfg(test)]
    pub(crate) fn stored(&self) -> usize {
        self.vals.len()
    }

    /// The same matrix with every column index `j` replaced by `map(j)`, `ncols` columns:
    /// the restriction `Pᵀ` reading a fine vector in another layout.
    pub(crate) fn with_columns(&self, ncols: usize, map: impl Fn(usize) -> usize) -> Self {
        let cols = self
            .cols
            .iter()
            .map(|&j| {
                let m = map(j as usize);
                assert!(m < ncols, "mapped column out of range");
                u32::try_from(m).expect("column index fits in u32")
            })
            .collect();
        Self {
            cols,
            ncols,
            ..self.clone()
        }
    }

    /// `y ← y + A x` for row groups of 6 (the fine nodes of `P`), `y` in the `f32`
    /// layout with `stride` ([`stride_f32`](crate::stride_f32)): row `a` of group `g`
    /// at `a · stride + g`, each row summed in `f64` as [`apply`](Self::apply) does and
    /// added in `f32`.
    pub(crate) fn add_to_f32(&self, x: &[f64], y: &mut [f32], stride: usize) {
        assert!(
            self.rows.uniform_size() == Some(6)
                && x.len() == self.ncols
                && y.len() == 6 * stride
                && stride >= self.rows.len(),
            "grouped f32 product: length mismatch"
        );
        for g in 0..self.rows.len() {
            let cols = &self.cols[self.col_ptr[g]..self.col_ptr[g + 1]];
            let start = self.val_start[g];
            let vals = &self.vals[start..start + 6 * cols.len()];
            let mut acc = [0.0f64; 6];
            for (&j, v) in cols.iter().zip(vals.chunks_exact(6)) {
                let xj = x[j as usize];
                for a in 0..6 {
                    acc[a] += f64::from(v[a]) * xj;
                }
            }
            for (a, &v) in acc.iter().enumerate() {
                y[a * stride + g] += v as f32;
            }
        }
    }

    /// `y = A x` (`ADD = false`) or `y ← y + A x` (`ADD = true`), `x` in `f64` or `f32`.
    pub(crate) fn apply<const PLUS: bool>(&self, x: &[impl Entry], y: &mut [f64]) {
        if PLUS {
            self.product::<ADD, _>(x, &[], y);
        } else {
            self.product::<SET, _>(x, &[], y);
        }
    }

    /// `r = b − A x`.
    pub(crate) fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        assert_eq!(b.len(), r.len(), "grouped residual: length mismatch");
        self.product::<RESIDUAL, _>(x, b, r);
    }

    /// `r ← r − A x`.
    pub(crate) fn apply_sub(&self, x: &[f64], r: &mut [f64]) {
        self.product::<SUB, _>(x, &[], r);
    }

    /// The product, its rows combined with `y` (and `b`) as the constant `M` says.
    fn product<const M: u8, T: Entry>(&self, x: &[T], b: &[f64], y: &mut [f64]) {
        assert!(
            x.len() == self.ncols && y.len() == self.rows.dofs(),
            "grouped product: length mismatch"
        );
        for_block_groups(self.rows.ptr(), y, &|range: Range<usize>, y: &mut [f64]| {
            let first = self.rows.ptr()[range.start];
            for g in range {
                let dofs = self.rows.range(g);
                let out = &mut y[dofs.start - first..dofs.end - first];
                let b = if M == RESIDUAL { &b[dofs] } else { &[][..] };
                let cols = &self.cols[self.col_ptr[g]..self.col_ptr[g + 1]];
                let start = self.val_start[g];
                let vals = &self.vals[start..start + out.len() * cols.len()];
                match out.len() {
                    0 => {}
                    6 => group::<6, M, T>(cols, vals, x, b, out),
                    3 => group::<3, M, T>(cols, vals, x, b, out),
                    s => group_any::<M, T>(s, cols, vals, x, b, out),
                }
            }
        });
    }
}

/// The vector entries a product reads (`f64`, or `f32` on an `f32` fine level).
pub(crate) trait Entry: Copy + Into<f64> + Sync {}

impl Entry for f64 {}

impl Entry for f32 {}

/// The new value of output entry `r`.
#[inline(always)]
fn combine<const M: u8>(old: f64, acc: f64, b: &[f64], r: usize) -> f64 {
    match M {
        SET => acc,
        ADD => old + acc,
        SUB => old - acc,
        _ => b[r] - acc,
    }
}

/// One group of `S` rows.
#[inline(always)]
fn group<const S: usize, const M: u8, T: Entry>(
    cols: &[u32],
    vals: &[f32],
    x: &[T],
    b: &[f64],
    out: &mut [f64],
) {
    let mut acc = [0.0f64; S];
    for (&j, v) in cols.iter().zip(vals.chunks_exact(S)) {
        let xj: f64 = x[j as usize].into();
        for a in 0..S {
            acc[a] += f64::from(v[a]) * xj;
        }
    }
    for (r, (o, &a)) in out.iter_mut().zip(&acc).enumerate() {
        *o = combine::<M>(*o, a, b, r);
    }
}

/// One group of `s` rows, any `s`.
fn group_any<const M: u8, T: Entry>(
    s: usize,
    cols: &[u32],
    vals: &[f32],
    x: &[T],
    b: &[f64],
    out: &mut [f64],
) {
    let mut acc = [0.0f64; 64];
    if s <= acc.len() {
        for (c, &j) in cols.iter().enumerate() {
            let xj: f64 = x[j as usize].into();
            for (a, &v) in acc[..s].iter_mut().zip(&vals[c * s..(c + 1) * s]) {
                *a += f64::from(v) * xj;
            }
        }
        for (r, o) in out.iter_mut().enumerate() {
            *o = combine::<M>(*o, acc[r], b, r);
        }
    } else {
        for (r, o) in out.iter_mut().enumerate() {
            let mut a = 0.0;
            for (c, &j) in cols.iter().enumerate() {
                a += f64::from(vals[c * s + r]) * x[j as usize].into();
            }
            *o = combine::<M>(*o, a, b, r);
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra_sparse::CooMatrix;

    use super::*;
    use crate::amg::par;

    #[test]
    fn values_are_stored_rounded_to_f32() {
        let mut coo = CooMatrix::new(2, 2);
        coo.push(0, 0, 0.1);
        coo.push(0, 1, 1.0 / 3.0);
        coo.push(1, 1, 2.0);
        let a = CsrMatrix::from(&coo);
        let g = GroupedRows::new(&a, &Blocks::uniform(1, 2));
        let mut y = vec![0.0; 2];
        g.apply::<false>(&[1.0, 1.0], &mut y);
        assert_eq!(y[0], f64::from(0.1f32) + f64::from(1.0f32 / 3.0));
        assert_ne!(y[0], 0.1 + 1.0 / 3.0);
        assert_eq!(y[1], 2.0);
    }

    /// A fixed matrix keeps one copy of the value blocks its row groups repeat (bit for
    /// bit), and its products are still the CSR products; a refreshable one keeps them all.
    #[test]
    fn fixed_matrices_share_equal_blocks() {
        // rows 0-1, 4-5 and 6-7 carry the same values (in other columns for 6-7), rows 2-3
        // differ from them in one bit
        let block = [[0.5, -0.25, 0.0], [0.125, 0.0, 2.0]];
        let mut coo = CooMatrix::new(8, 6);
        for (rows, first_col) in [(0, 0), (4, 0), (6, 3)] {
            for (r, row) in block.iter().enumerate() {
                for (c, &v) in row.iter().enumerate() {
                    if v != 0.0 {
                        coo.push(rows + r, first_col + c, v);
                    }
                }
            }
        }
        for (r, row) in block.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    let v = if (r, c) == (1, 2) {
                        f64::from(2.0f32.next_up())
                    } else {
                        v
                    };
                    coo.push(2 + r, c, v);
                }
            }
        }
        let a = CsrMatrix::from(&coo);
        let blocks = Blocks::uniform(4, 2);
        let fixed = GroupedRows::fixed(&a, &blocks);
        let refreshable = GroupedRows::new(&a, &blocks);
        let per_group = refreshable.stored() / 4;
        assert_eq!(
            fixed.stored(),
            2 * per_group,
            "one copy of the three equal blocks"
        );
        assert_eq!(refreshable.stored(), 4 * per_group);
        let x = [1.0, -2.0, 3.5, 0.25, 4.0, -1.5];
        let (mut y, mut y_csr) = (vec![0.0; 8], vec![0.0; 8]);
        fixed.apply::<false>(&x, &mut y);
        par::matvec(&a, &x, &mut y_csr);
        assert_eq!(y, y_csr);
    }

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
                    // values exact in f32, so that the stored copy is the matrix itself
                    coo.push(i, j, f64::from((next() - 0.5) as f32));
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
            // refresh after a change of values
            let mut a2 = a.clone();
            for v in a2.values_mut() {
                *v *= 2.0;
            }
            let mut g2 = g.clone();
            g2.refresh_rows(&a2, &(0..m).collect::<Vec<_>>());
            let mut y2 = vec![0.0; m];
            g2.apply::<false>(&x, &mut y2);
            let mut y2_ref = vec![0.0; m];
            par::matvec(&a2, &x, &mut y2_ref);
            assert_eq!(y2, y2_ref);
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
            let b: Vec<f64> = (0..m).map(|i| i as f64 - 3.5).collect();
            let mut r = vec![0.0; m];
            g.residual(&b, &x, &mut r);
            let mut r_ref = vec![0.0; m];
            par::residual(&a, &b, &x, &mut r_ref);
            assert_eq!(r, r_ref);
            g.apply_sub(&x, &mut r);
            par::matvec_sub(&a, &x, &mut r_ref);
            assert_eq!(r, r_ref);
        }
    }
}
