//! The fine level's `f32` data, built with the hierarchy and kept by its updates:
//! the `D⁻¹` blocks in the layout of [`crate::operator_f32`] and the restriction reading that
//! layout. The V-cycle that uses them is [`super::vcycle_f32`].

use super::blocks::BlockInverse;
use super::grouped::GroupedRows;
use crate::operator_f32::{LANES_F32, index_f32, stride_f32};

/// Entry of row `a`, column `b` of a symmetric `6 × 6` block among its 21 stored ones.
pub(super) const SYM: [[usize; 6]; 6] = {
    let mut t = [[0; 6]; 6];
    let mut e = 0;
    let mut a = 0;
    while a < 6 {
        let mut b = a;
        while b < 6 {
            t[a][b] = e;
            t[b][a] = e;
            e += 1;
            b += 1;
        }
        a += 1;
    }
    t
};

/// Entries of `D⁻¹` per group of eight nodes.
pub(super) const GROUP: usize = 21 * LANES_F32;

/// The fine level's `f32` data: `D⁻¹` and the restriction in its layout.
#[derive(Debug, Clone)]
pub(crate) struct FineF32 {
    /// Nodes (blocks of 6).
    pub(super) nodes: usize,
    /// [`stride_f32`] of the nodes.
    pub(super) stride: usize,
    /// The 21 entries of every node's (symmetric) `D⁻¹` block, rounded, eight nodes at a
    /// time: entry `e` of node `k` at `GROUP · (k / 8) + 8 e + k % 8` (zero for the padding).
    pub(super) dinv: Vec<f32>,
    /// `Pᵀ` reading the `f32` layout.
    pub(super) pt: GroupedRows,
}

impl FineF32 {
    /// The `f32` copy of a fine level of `nodes` nodes (`6 × 6` blocks) with the
    /// restriction `pt_rows` and the block inverses `dinv`.
    pub(crate) fn new(nodes: usize, pt_rows: &GroupedRows, dinv: &BlockInverse) -> Self {
        let stride = stride_f32(nodes);
        let pt = pt_rows.with_columns(6 * stride, |j| index_f32(j, stride));
        let mut s = Self {
            nodes,
            stride,
            dinv: vec![0.0; 21 * stride],
            pt,
        };
        s.refresh_all(dinv);
        s
    }

    /// Copies every node's block from `dinv` (after the fine level's block inverses were
    /// recomputed; the restriction stays, as the prolongators do).
    pub(crate) fn refresh_all(&mut self, dinv: &BlockInverse) {
        for k in 0..self.nodes {
            self.refresh(dinv, k);
        }
    }

    /// Copies node `k`'s block from `dinv` (after its update).
    pub(crate) fn refresh(&mut self, dinv: &BlockInverse, k: usize) {
        let m = dinv.block(k);
        for a in 0..6 {
            for b in a..6 {
                let at = GROUP * (k / LANES_F32) + LANES_F32 * SYM[a][b] + k % LANES_F32;
                self.dinv[at] = m[6 * a + b] as f32;
            }
        }
    }

    /// The layout's stride.
    pub(crate) fn stride(&self) -> usize {
        self.stride
    }

    /// Whether this is the `f32` copy of a fine level of `nodes` nodes.
    pub(crate) fn fits(&self, nodes: usize) -> bool {
        self.nodes == nodes
    }
}
