//! DOF blocks of a level (nodes on the fine level, aggregates below) and the explicit
//! inverses of the diagonal blocks, `D⁻¹`, used by the smoother and by prolongator
//! smoothing.

use std::ops::Range;

use nalgebra_sparse::CsrMatrix;

use super::par::for_block_groups;
use super::share::{Shared, intern};
use crate::error::SolverError;

/// Contiguous DOF ranges: block `k` owns DOFs `ptr[k] .. ptr[k + 1]`. Blocks may be empty.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Blocks {
    ptr: Vec<usize>,
    /// `Some(s)` when every block has `s` DOFs.
    uniform: Option<usize>,
}

impl Blocks {
    /// `count` blocks of `size` DOFs each.
    pub(crate) fn uniform(count: usize, size: usize) -> Self {
        Self {
            ptr: (0..=count).map(|k| k * size).collect(),
            uniform: Some(size),
        }
    }

    /// Blocks with the given sizes, in order.
    pub(crate) fn from_sizes(sizes: impl IntoIterator<Item = usize>) -> Self {
        let mut ptr = vec![0];
        let mut end = 0;
        let mut uniform = None;
        let mut same = true;
        for s in sizes {
            end += s;
            ptr.push(end);
            match uniform {
                None => uniform = Some(s),
                Some(u) => same &= u == s,
            }
        }
        Self {
            ptr,
            uniform: if same { uniform } else { None },
        }
    }

    /// `Some(s)` when every block has `s` DOFs (`None` for no blocks or mixed sizes).
    pub(crate) fn uniform_size(&self) -> Option<usize> {
        self.uniform
    }

    /// Number of blocks.
    pub(crate) fn len(&self) -> usize {
        self.ptr.len() - 1
    }

    /// Number of DOFs.
    pub(crate) fn dofs(&self) -> usize {
        self.ptr[self.ptr.len() - 1]
    }

    /// DOFs of block `k`.
    pub(crate) fn range(&self, k: usize) -> Range<usize> {
        self.ptr[k]..self.ptr[k + 1]
    }

    /// The block pointer array.
    pub(crate) fn ptr(&self) -> &[usize] {
        &self.ptr
    }

    /// Block of every DOF.
    pub(crate) fn dof_to_block(&self) -> Vec<u32> {
        let mut out = vec![0; self.dofs()];
        for k in 0..self.len() {
            out[self.range(k)].fill(k as u32);
        }
        out
    }

    /// Sum of the squared block sizes (storage of the block inverses).
    fn squared_sizes(&self) -> Vec<usize> {
        let mut off = Vec::with_capacity(self.ptr.len());
        let mut acc = 0;
        off.push(0);
        for k in 0..self.len() {
            let s = self.ptr[k + 1] - self.ptr[k];
            acc += s * s;
            off.push(acc);
        }
        off
    }
}

/// Explicit inverses of the diagonal blocks of a level operator (row-major per block).
///
/// With a mask, the block of the masked operator `P A P + (I − P)` is inverted and the rows
/// and columns of the constrained DOFs are then zeroed: `D⁻¹` maps into the free subspace
/// and ignores constrained entries.
///
/// On the fine level (built with a mask) blocks with bit-identical inverses share one copy
/// of their values: a lattice has few distinct node blocks (one per pattern of intact beams
/// and constraints, up to rounding), so the smoother reads a small table that stays in
/// cache instead of one block per node.
#[derive(Debug, Clone)]
pub(crate) struct BlockInverse {
    /// Start of block `k`'s values in `values` (equal blocks may share them).
    start: Vec<usize>,
    /// Number of values (squared size) of block `k`.
    len: Vec<u32>,
    values: Vec<f64>,
    /// When sharing: hash of a block's bit pattern → starts of the stored blocks with that
    /// hash. Only looked up, never iterated, so results do not depend on its order.
    shared: Option<Shared>,
}

impl PartialEq for BlockInverse {
    /// Same blocks (bitwise), however stored.
    fn eq(&self, other: &Self) -> bool {
        self.start.len() == other.start.len()
            && (0..self.start.len()).all(|k| {
                let (x, y) = (self.block(k), other.block(k));
                x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits())
            })
    }
}

impl BlockInverse {
    /// Inverts all diagonal blocks of `a`; with a mask (the fine level) equal blocks share
    /// their values.
    pub(crate) fn new(
        a: &CsrMatrix<f64>,
        blocks: &Blocks,
        free: Option<&[bool]>,
    ) -> Result<Self, SolverError> {
        let mut offsets = blocks.squared_sizes();
        let mut values = vec![0.0; offsets[offsets.len() - 1]];
        // Blocks are independent: parallel over groups, first failure by block index.
        let first_bad = for_block_groups_result(blocks, &offsets, &mut values, |k, out| {
            invert_block(a, blocks.range(k), free, out)
        });
        if let Some((k, row, pivot)) = first_bad {
            return Err(block_error(blocks, k, row, pivot));
        }
        let n = blocks.len();
        let len: Vec<u32> = (0..n)
            .map(|k| u32::try_from(offsets[k + 1] - offsets[k]).expect("block size"))
            .collect();
        if free.is_none() {
            offsets.truncate(n);
            return Ok(Self {
                start: offsets,
                len,
                values,
                shared: None,
            });
        }
        // Share equal blocks, in block order.
        let mut shared = Shared::new();
        let mut unique = Vec::new();
        let start = (0..n)
            .map(|k| {
                intern(
                    &mut unique,
                    &mut shared,
                    &values[offsets[k]..offsets[k + 1]],
                )
            })
            .collect();
        Ok(Self {
            start,
            len,
            values: unique,
            shared: Some(shared),
        })
    }

    /// Recomputes the inverse of block `k` from `a`.
    pub(crate) fn update(
        &mut self,
        a: &CsrMatrix<f64>,
        blocks: &Blocks,
        free: Option<&[bool]>,
        k: usize,
    ) -> Result<(), SolverError> {
        let len = self.len[k] as usize;
        let Some(shared) = &mut self.shared else {
            let out = &mut self.values[self.start[k]..self.start[k] + len];
            return invert_block(a, blocks.range(k), free, out)
                .map_err(|(row, pivot)| block_error(blocks, k, row, pivot));
        };
        let mut local = [0.0f64; 64];
        let mut heap = Vec::new();
        let out: &mut [f64] = if len <= local.len() {
            &mut local[..len]
        } else {
            heap.resize(len, 0.0);
            &mut heap
        };
        invert_block(a, blocks.range(k), free, out)
            .map_err(|(row, pivot)| block_error(blocks, k, row, pivot))?;
        self.start[k] = intern(&mut self.values, shared, out);
        Ok(())
    }

    /// The inverse of block `k`, row-major.
    #[inline]
    pub(crate) fn block(&self, k: usize) -> &[f64] {
        let start = self.start[k];
        &self.values[start..start + self.len[k] as usize]
    }

    /// Number of distinct stored blocks' values (all blocks without sharing).
    #[cfg(test)]
    pub(crate) fn stored(&self) -> usize {
        self.values.len()
    }

    /// `z = D⁻¹ r`.
    pub(crate) fn apply(&self, blocks: &Blocks, r: &[f64], z: &mut [f64]) {
        for_block_groups(blocks.ptr(), (z, r), &|range: Range<usize>, (z, r)| {
            let first = blocks.ptr()[range.start];
            for k in range {
                let dofs = blocks.range(k);
                let local = dofs.start - first..dofs.end - first;
                block_mul(self.block(k), &r[local.clone()], &mut z[local]);
            }
        });
    }
}

/// `z = M r` for a square row-major block `M`.
#[inline]
pub(crate) fn block_mul(m: &[f64], r: &[f64], z: &mut [f64]) {
    let s = r.len();
    for (i, zi) in z.iter_mut().enumerate() {
        let row = &m[i * s..(i + 1) * s];
        let mut acc = 0.0;
        for (mij, rj) in row.iter().zip(r) {
            acc += mij * rj;
        }
        *zi = acc;
    }
}

fn block_error(blocks: &Blocks, k: usize, row: usize, pivot: f64) -> SolverError {
    let r = blocks.range(k);
    SolverError::BlockNotPositiveDefinite {
        block: k,
        first_dof: r.start,
        end_dof: r.end,
        row,
        pivot,
    }
}

/// Runs `f(k, out_k)` for every block (parallel over groups of blocks) and returns the first
/// failure by block index.
fn for_block_groups_result<F>(
    blocks: &Blocks,
    offsets: &[usize],
    values: &mut [f64],
    f: F,
) -> Option<(usize, usize, f64)>
where
    F: Fn(usize, &mut [f64]) -> Result<(), (usize, f64)> + Sync,
{
    use rayon::prelude::*;
    let n = blocks.len();
    // Split the value array into per-block slices once (setup only, allocation is fine).
    let mut slices: Vec<&mut [f64]> = Vec::with_capacity(n);
    let mut rest = values;
    for k in 0..n {
        let (head, tail) = rest.split_at_mut(offsets[k + 1] - offsets[k]);
        slices.push(head);
        rest = tail;
    }
    slices
        .into_par_iter()
        .enumerate()
        .with_min_len(256)
        .filter_map(|(k, out)| f(k, out).err().map(|(row, pivot)| (k, row, pivot)))
        .min_by_key(|e| e.0)
}

/// Inverts the diagonal block of DOFs `dofs` of the masked operator into `out` (row-major).
/// On failure returns the row of the block and the Cholesky pivot.
fn invert_block(
    a: &CsrMatrix<f64>,
    dofs: Range<usize>,
    free: Option<&[bool]>,
    out: &mut [f64],
) -> Result<(), (usize, f64)> {
    let s = dofs.len();
    if s == 0 {
        return Ok(());
    }
    let is_free = |i: usize| free.is_none_or(|f| f[i]);
    // Gather the block (fixed small buffers; blocks larger than 32 use a heap buffer).
    let mut local = [0.0f64; 32 * 32];
    let mut heap = Vec::new();
    let m: &mut [f64] = if s <= 32 {
        &mut local[..s * s]
    } else {
        heap.resize(s * s, 0.0);
        &mut heap
    };
    m.fill(0.0);
    let (offsets, cols, vals) = a.csr_data();
    for r in 0..s {
        let row = dofs.start + r;
        if !is_free(row) {
            m[r * s + r] = 1.0;
            continue;
        }
        let range = offsets[row]..offsets[row + 1];
        let row_cols = &cols[range.clone()];
        let row_vals = &vals[range];
        let start = row_cols.partition_point(|&j| j < dofs.start);
        for (&j, &v) in row_cols[start..].iter().zip(&row_vals[start..]) {
            if j >= dofs.end {
                break;
            }
            if is_free(j) {
                m[r * s + (j - dofs.start)] = v;
            }
        }
    }
    cholesky_in_place(s, m)?;
    // out = (L Lᵀ)⁻¹, column by column.
    let mut col = [0.0f64; 32];
    let mut col_heap = Vec::new();
    let e: &mut [f64] = if s <= 32 {
        &mut col[..s]
    } else {
        col_heap.resize(s, 0.0);
        &mut col_heap
    };
    for c in 0..s {
        e.fill(0.0);
        e[c] = 1.0;
        cholesky_solve(s, m, e);
        for r in 0..s {
            out[r * s + c] = e[r];
        }
    }
    // Symmetrize exactly and zero the constrained rows and columns.
    for r in 0..s {
        for c in r + 1..s {
            let v = 0.5 * (out[r * s + c] + out[c * s + r]);
            out[r * s + c] = v;
            out[c * s + r] = v;
        }
    }
    for r in 0..s {
        if !is_free(dofs.start + r) {
            for c in 0..s {
                out[r * s + c] = 0.0;
                out[c * s + r] = 0.0;
            }
        }
    }
    Ok(())
}

/// In-place Cholesky of a row-major `s × s` block (lower triangle read); `L` overwrites the
/// lower triangle.
fn cholesky_in_place(s: usize, a: &mut [f64]) -> Result<(), (usize, f64)> {
    for j in 0..s {
        let mut d = a[j * s + j];
        for k in 0..j {
            d -= a[j * s + k] * a[j * s + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err((j, d));
        }
        let l = d.sqrt();
        a[j * s + j] = l;
        for i in j + 1..s {
            let mut v = a[i * s + j];
            for k in 0..j {
                v -= a[i * s + k] * a[j * s + k];
            }
            a[i * s + j] = v / l;
        }
    }
    Ok(())
}

/// `x ← (L Lᵀ)⁻¹ x` with the factor of [`cholesky_in_place`].
fn cholesky_solve(s: usize, l: &[f64], x: &mut [f64]) {
    for i in 0..s {
        let mut v = x[i];
        for k in 0..i {
            v -= l[i * s + k] * x[k];
        }
        x[i] = v / l[i * s + i];
    }
    for i in (0..s).rev() {
        let mut v = x[i];
        for k in i + 1..s {
            v -= l[k * s + i] * x[k];
        }
        x[i] = v / l[i * s + i];
    }
}

#[cfg(test)]
mod tests {
    use nalgebra_sparse::CooMatrix;

    use super::*;

    #[test]
    fn masked_block_inverse_inverts_the_free_part_and_zeroes_the_rest() {
        let mut coo = CooMatrix::new(3, 3);
        for (i, j, v) in [
            (0, 0, 4.0),
            (0, 1, 1.0),
            (1, 0, 1.0),
            (1, 1, 3.0),
            (2, 2, 7.0),
            (0, 2, 0.5),
            (2, 0, 0.5),
        ] {
            coo.push(i, j, v);
        }
        let a = CsrMatrix::from(&coo);
        let blocks = Blocks::uniform(1, 3);
        let free = [true, true, false];
        let inv = BlockInverse::new(&a, &blocks, Some(&free)).expect("SPD");
        let m = inv.block(0);
        // Inverse of [[4, 1], [1, 3]] = [[3, -1], [-1, 4]] / 11.
        let expected = [
            3.0 / 11.0,
            -1.0 / 11.0,
            0.0,
            -1.0 / 11.0,
            4.0 / 11.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        for (x, y) in m.iter().zip(&expected) {
            assert!((x - y).abs() < 1e-15, "{m:?}");
        }
    }

    #[test]
    fn equal_fine_blocks_share_their_values_and_updates_keep_them_apart() {
        // Block diagonal 4 blocks of 2: blocks 0, 2 and 3 equal, block 1 different.
        let mut coo = CooMatrix::new(8, 8);
        for k in 0..4 {
            let d = if k == 1 { 5.0 } else { 3.0 };
            coo.push(2 * k, 2 * k, d);
            coo.push(2 * k + 1, 2 * k + 1, 2.0);
            coo.push(2 * k, 2 * k + 1, 1.0);
            coo.push(2 * k + 1, 2 * k, 1.0);
        }
        let a = CsrMatrix::from(&coo);
        let blocks = Blocks::uniform(4, 2);
        let free = [true; 8];
        let mut shared = BlockInverse::new(&a, &blocks, Some(&free)).expect("SPD");
        let plain = BlockInverse::new(&a, &blocks, None).expect("SPD");
        assert_eq!(shared.stored(), 2 * 4);
        assert_eq!(plain.stored(), 4 * 4);
        assert_eq!(shared, plain);
        // Block 2 changes: its own copy; block 0 and 3 unchanged.
        let mut a2 = a.clone();
        let (off, cols, vals) = a2.csr_data_mut();
        for p in off[4]..off[5] {
            if cols[p] == 4 {
                vals[p] = 7.0;
            }
        }
        shared.update(&a2, &blocks, Some(&free), 2).expect("SPD");
        let fresh = BlockInverse::new(&a2, &blocks, None).expect("SPD");
        assert_eq!(shared, fresh);
        assert_eq!(shared.stored(), 3 * 4);
        // Back to the original values: shares the first copy again, nothing new stored.
        shared.update(&a, &blocks, Some(&free), 2).expect("SPD");
        assert_eq!(shared, plain);
        assert_eq!(shared.stored(), 3 * 4);
    }
}
