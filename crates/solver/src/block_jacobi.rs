//! Block-Jacobi preconditioning: exact inverses of the diagonal node blocks.

use rayon::prelude::*;

use crate::error::SolverError;
use crate::operator::LinearOperator;
use crate::preconditioner::Preconditioner;
use crate::vector::CHUNK_LEN;

/// Block-Jacobi preconditioner `M = blockdiag(A_kk)⁻¹` with `B × B` diagonal blocks.
///
/// With `B = 6` (three translations and three rotations per node) this is the
/// preconditioner of choice for 3D Timoshenko beam lattices: it inverts exactly the strong
/// coupling between the DOFs of a node, which plain Jacobi ignores.
///
/// Each block is factored by a Cholesky decomposition `A_kk = L Lᵀ` (only the lower triangle
/// of the block is read; the block is assumed symmetric), which proves it positive definite,
/// and then replaced by its explicit inverse, so that [`apply`](Preconditioner::apply) is one
/// small dense product per block (unrolled for `B = 6`), in parallel over groups of blocks;
/// blocks are independent, so the result does not depend on the thread count.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockJacobi {
    block: usize,
    /// Per block, row-major `B × B`: the inverse of the diagonal block.
    factors: Vec<f64>,
    name: String,
}

impl BlockJacobi {
    /// Builds the preconditioner from the `block × block` diagonal blocks of `op`.
    ///
    /// # Errors
    /// [`SolverError::InvalidBlockSize`] if `block` is zero or does not divide `op.dim()`;
    /// [`SolverError::BlockNotPositiveDefinite`] naming the first block whose Cholesky
    /// factorization fails.
    pub fn new<A: LinearOperator + ?Sized>(op: &A, block: usize) -> Result<Self, SolverError> {
        let dim = op.dim();
        if block == 0 || !dim.is_multiple_of(block) {
            return Err(SolverError::InvalidBlockSize { dim, block });
        }
        let mut this = Self {
            block,
            factors: vec![0.0; dim * block],
            name: format!("block-jacobi({block})"),
        };
        this.update(op)?;
        Ok(this)
    }

    /// The block size `B`.
    pub fn block_size(&self) -> usize {
        self.block
    }

    /// Number of diagonal blocks (`dim / B`).
    pub fn num_blocks(&self) -> usize {
        self.factors.len() / (self.block * self.block)
    }

    /// Rebuilds all blocks in place from an updated operator (no allocation).
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `op` has another dimension;
    /// [`SolverError::BlockNotPositiveDefinite`] as in [`new`](Self::new), after which the
    /// preconditioner must not be used until an update succeeds.
    pub fn update<A: LinearOperator + ?Sized>(&mut self, op: &A) -> Result<(), SolverError> {
        self.check_dim(op.dim())?;
        let b = self.block;
        op.diagonal_blocks(b, &mut self.factors);
        let first_bad = self
            .factors
            .par_chunks_mut(b * b)
            .enumerate()
            .with_min_len(64)
            .filter_map(|(k, f)| {
                factor_and_invert(b, f)
                    .err()
                    .map(|(row, pivot)| (k, row, pivot))
            })
            .min_by_key(|(k, _, _)| *k);
        match first_bad {
            Some((k, row, pivot)) => Err(self.block_error(k, row, pivot)),
            None => Ok(()),
        }
    }

    /// Refreshes only the listed blocks from `op` (e.g. the two end nodes of a broken beam),
    /// reading each with [`LinearOperator::diagonal_block`]. No allocation.
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `op` has another dimension or a block index is
    /// out of range; [`SolverError::BlockNotPositiveDefinite`] for a failing block.
    pub fn update_blocks<A: LinearOperator + ?Sized>(
        &mut self,
        op: &A,
        blocks: &[usize],
    ) -> Result<(), SolverError> {
        self.check_dim(op.dim())?;
        let b = self.block;
        let nblocks = self.num_blocks();
        for &k in blocks {
            if k >= nblocks {
                return Err(SolverError::DimensionMismatch {
                    expected: nblocks,
                    found: k + 1,
                });
            }
            let f = &mut self.factors[k * b * b..(k + 1) * b * b];
            op.diagonal_block(b, k, f);
            factor_and_invert(b, f).map_err(|(row, pivot)| self.block_error(k, row, pivot))?;
        }
        Ok(())
    }

    /// Replaces block `k` by the row-major `B × B` matrix `block_values` and refactors it.
    ///
    /// # Errors
    /// [`SolverError::DimensionMismatch`] if `k` is out of range or `block_values` does not
    /// have `B²` entries; [`SolverError::BlockNotPositiveDefinite`] if it is not SPD.
    pub fn update_block(&mut self, k: usize, block_values: &[f64]) -> Result<(), SolverError> {
        let b = self.block;
        let nblocks = self.num_blocks();
        if k >= nblocks {
            return Err(SolverError::DimensionMismatch {
                expected: nblocks,
                found: k + 1,
            });
        }
        if block_values.len() != b * b {
            return Err(SolverError::DimensionMismatch {
                expected: b * b,
                found: block_values.len(),
            });
        }
        let f = &mut self.factors[k * b * b..(k + 1) * b * b];
        f.copy_from_slice(block_values);
        factor_and_invert(b, f).map_err(|(row, pivot)| self.block_error(k, row, pivot))
    }

    fn check_dim(&self, found: usize) -> Result<(), SolverError> {
        let expected = self.factors.len() / self.block;
        if found == expected {
            Ok(())
        } else {
            Err(SolverError::DimensionMismatch { expected, found })
        }
    }

    fn block_error(&self, block: usize, row: usize, pivot: f64) -> SolverError {
        SolverError::BlockNotPositiveDefinite {
            block,
            first_dof: block * self.block,
            end_dof: (block + 1) * self.block,
            row,
            pivot,
        }
    }
}

/// In-place Cholesky of a row-major `b × b` block (lower triangle read). On success the
/// strictly lower part holds `L` and the diagonal `1 / L_ii`; on failure returns the row and
/// the offending pivot.
fn factor_in_place(b: usize, a: &mut [f64]) -> Result<(), (usize, f64)> {
    for j in 0..b {
        let mut d = a[j * b + j];
        for k in 0..j {
            d -= a[j * b + k] * a[j * b + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err((j, d));
        }
        let inv = 1.0 / d.sqrt();
        a[j * b + j] = inv;
        for i in j + 1..b {
            let mut s = a[i * b + j];
            for k in 0..j {
                s -= a[i * b + k] * a[j * b + k];
            }
            a[i * b + j] = s * inv;
        }
    }
    Ok(())
}

/// Cholesky-factors a row-major `b × b` block (proving it SPD) and overwrites it with its
/// explicit inverse. On failure returns the row and the offending pivot.
fn factor_and_invert(b: usize, a: &mut [f64]) -> Result<(), (usize, f64)> {
    factor_in_place(b, a)?;
    let mut small = [0.0; 64];
    let mut large = Vec::new();
    let inv: &mut [f64] = if b * b <= small.len() {
        &mut small[..b * b]
    } else {
        large.resize(b * b, 0.0);
        &mut large
    };
    let mut e = vec_or_stack(b);
    let mut col = vec_or_stack(b);
    for c in 0..b {
        e.as_mut()[..b].fill(0.0);
        e.as_mut()[c] = 1.0;
        solve_block(b, a, &e.as_ref()[..b], &mut col.as_mut()[..b]);
        for r in 0..b {
            inv[r * b + c] = col.as_ref()[r];
        }
    }
    // symmetrise exactly (the two triangular solves are not bit-symmetric)
    for r in 0..b {
        for c in r + 1..b {
            let v = 0.5 * (inv[r * b + c] + inv[c * b + r]);
            inv[r * b + c] = v;
            inv[c * b + r] = v;
        }
    }
    a.copy_from_slice(inv);
    Ok(())
}

/// A length-`b` buffer on the stack when small.
enum Buffer {
    Stack([f64; 16]),
    Heap(Vec<f64>),
}

impl AsRef<[f64]> for Buffer {
    fn as_ref(&self) -> &[f64] {
        match self {
            Buffer::Stack(a) => a,
            Buffer::Heap(v) => v,
        }
    }
}

impl AsMut<[f64]> for Buffer {
    fn as_mut(&mut self) -> &mut [f64] {
        match self {
            Buffer::Stack(a) => a,
            Buffer::Heap(v) => v,
        }
    }
}

fn vec_or_stack(b: usize) -> Buffer {
    if b <= 16 {
        Buffer::Stack([0.0; 16])
    } else {
        Buffer::Heap(vec![0.0; b])
    }
}

/// `z = A⁻¹ r` for one block holding the explicit inverse.
#[inline]
fn apply_inverse(b: usize, inv: &[f64], r: &[f64], z: &mut [f64]) {
    if b == 6 {
        apply_inverse_fixed::<6>(inv, r, z);
    } else {
        for (i, zi) in z.iter_mut().enumerate().take(b) {
            let row = &inv[i * b..(i + 1) * b];
            *zi = row.iter().zip(r).map(|(a, x)| a * x).sum();
        }
    }
}

#[inline(always)]
fn apply_inverse_fixed<const B: usize>(inv: &[f64], r: &[f64], z: &mut [f64]) {
    let inv: &[f64; 36] = inv.try_into().expect("6×6 block");
    let r: &[f64; B] = r.try_into().expect("block of r");
    let z: &mut [f64; B] = z.try_into().expect("block of z");
    for i in 0..B {
        let mut s = 0.0;
        for k in 0..B {
            s += inv[i * B + k] * r[k];
        }
        z[i] = s;
    }
}

/// `z = (L Lᵀ)⁻¹ r` for one factored block.
#[inline]
fn solve_block(b: usize, f: &[f64], r: &[f64], z: &mut [f64]) {
    // Forward: L y = r.
    for i in 0..b {
        let mut s = r[i];
        for k in 0..i {
            s -= f[i * b + k] * z[k];
        }
        z[i] = s * f[i * b + i];
    }
    // Backward: Lᵀ z = y.
    for i in (0..b).rev() {
        let mut s = z[i];
        for k in i + 1..b {
            s -= f[k * b + i] * z[k];
        }
        z[i] = s * f[i * b + i];
    }
}

impl Preconditioner for BlockJacobi {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let b = self.block;
        let n = self.factors.len() / b;
        assert!(r.len() == n && z.len() == n, "BlockJacobi: length mismatch");
        // Whole blocks per task, about CHUNK_LEN entries each.
        let blocks_per_task = (CHUNK_LEN / b).max(1);
        let kernel = |f: &[f64], r: &[f64], z: &mut [f64]| {
            for ((f, r), z) in f
                .chunks_exact(b * b)
                .zip(r.chunks_exact(b))
                .zip(z.chunks_exact_mut(b))
            {
                apply_inverse(b, f, r, z);
            }
        };
        if n >= crate::vector::PARALLEL_MIN_LEN {
            z.par_chunks_mut(blocks_per_task * b)
                .zip(r.par_chunks(blocks_per_task * b))
                .zip(self.factors.par_chunks(blocks_per_task * b * b))
                .for_each(|((z, r), f)| kernel(f, r, z));
        } else {
            kernel(&self.factors, r, z);
        }
    }

    fn dim(&self) -> Option<usize> {
        Some(self.factors.len() / self.block)
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn refresh(&mut self, op: &dyn LinearOperator) -> Result<(), SolverError> {
        self.update(op)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_solve_inverts_a_small_spd_block() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let mut f = a;
        factor_in_place(3, &mut f).expect("SPD block");
        let r = [1.0, -2.0, 0.5];
        let mut z = [0.0; 3];
        solve_block(3, &f, &r, &mut z);
        for i in 0..3 {
            let az: f64 = (0..3).map(|j| a[i * 3 + j] * z[j]).sum();
            assert!((az - r[i]).abs() < 1e-14, "row {i}: {az} vs {}", r[i]);
        }
    }

    #[test]
    fn indefinite_block_reports_row_and_pivot() {
        let mut f = [1.0, 2.0, 2.0, 1.0];
        assert_eq!(factor_in_place(2, &mut f), Err((1, -3.0)));
    }
}
