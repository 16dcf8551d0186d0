//! Products in `f32` on component-major vectors, for the [`Amg`](crate::Amg)
//! V-cycle's fine level.
//!
//! The V-cycle only has to be a fixed linear map close to the exact inverse, not the exact
//! one: its fine level (six of the seven operator applications of a CG iteration and every
//! smoother step) can run in `f32`, twice as many numbers per register and per byte of
//! cache as in `f64`, while CG itself (its product, residual and the solution) stays `f64`.
//! An operator offers such a product through
//! [`LinearOperator::operator_f32`](crate::LinearOperator::operator_f32); the V-cycle
//! then converts the residual to `f32` on entry and its correction back to `f64` on exit.
//!
//! # Layout
//!
//! A vector of `blocks` blocks of six DOFs is stored component-major: DOF `c` of block `k`
//! at `c · stride + k`, with `stride = `[`stride_f32`]`(blocks)` (a multiple of 8, so that
//! eight consecutive blocks of one component fill a 256-bit register). The padding entries
//! `blocks .. stride` of every component are zero in every vector the V-cycle hands over and
//! must be zero in every product.
//!
//! The stride is not the smallest multiple of 8: it is chosen so that the six components of
//! a block lie 672 bytes apart modulo 4 KiB, never at the same place in a 4 KiB page. With a
//! stride of a multiple of 4 KiB (`L = 16`: 4096 nodes) a store to one component and the
//! next load of another at the same block share their address bits 0–11: the CPU's
//! store-to-load check takes them for dependent ("4K aliasing") and the six components fall
//! into one set of the L1 cache, and the smoother step took as long as the product
//! (`docs/benchmarks.md` 5h). It costs at most 1023 padding entries per component.
//!
//! # Contract
//!
//! The product is the operator's own (the *constrained* one: identity on the DOFs that are
//! not free), computed in `f32` arithmetic; it need not equal the rounded `f64` product but
//! must be deterministic: the same `x` gives the same bits whatever the number of threads.

use std::ops::Range;

/// Blocks of an `f32` vector per register-wide group.
pub const LANES_F32: usize = 8;

/// The stride of one component in the `f32` layout of `blocks` blocks: the
/// smallest multiple of [`LANES_F32`] that holds them and lies 168 entries past a multiple
/// of 1024 (4 KiB of `f32`; module documentation, "Layout").
pub fn stride_f32(blocks: usize) -> usize {
    let least = blocks.next_multiple_of(LANES_F32);
    least + (COMPONENT_SKEW + PAGE_ENTRIES - least % PAGE_ENTRIES) % PAGE_ENTRIES
}

/// `f32` entries in 4 KiB.
const PAGE_ENTRIES: usize = 1024;

/// Where a component starts past the previous one, modulo 4 KiB, in `f32` entries (672 bytes:
/// the six components of a block spread over the page, a multiple of 32 bytes apart).
const COMPONENT_SKEW: usize = 168;

/// Where DOF `dof` (node-major: `6 k + c`) lies in the `f32` layout of component
/// stride `stride`.
pub fn index_f32(dof: usize, stride: usize) -> usize {
    (dof % 6) * stride + dof / 6
}

/// The node-major `v` (`6 k + c`), rounded, in the `f32` layout (padding zero).
pub fn to_f32(v: &[f64]) -> Vec<f32> {
    let stride = stride_f32(v.len() / 6);
    let mut out = vec![0.0; 6 * stride];
    for (dof, &a) in v.iter().enumerate() {
        out[index_f32(dof, stride)] = a as f32;
    }
    out
}

/// What [`OperatorF32::apply_f32_streamed`] hands each finished piece of `A x` to:
/// `(blocks of the piece, the whole of x, A x of the piece)`. `A x` of the piece is
/// component-major with the piece's length as stride: entry `c · len + i` is DOF `c` of block
/// `blocks.start + i`. The closure may overwrite the piece's entries of `x` (those of
/// `blocks`, in every component), which the operator never reads again, and no others.
pub type PieceF32<'a> = dyn FnMut(Range<usize>, &mut [f32], &[f32]) + 'a;

/// A `6 × 6`-block operator's product in `f32` (see the module documentation).
pub trait OperatorF32: Sync {
    /// Number of blocks (the operator's dimension over 6).
    fn blocks(&self) -> usize;

    /// `y = A x` on `f32` vectors (length `6 · stride_f32(blocks)`).
    fn apply_f32(&self, x: &[f32], y: &mut [f32]);

    /// `y = A x` in pieces of whole groups of [`LANES_F32`] blocks (the last one maybe
    /// shorter), in increasing order, each handed to `finish` as soon as it is computed
    /// (see [`PieceF32`]); the same bits as [`apply_f32`](Self::apply_f32). Returns
    /// `false`, without calling `finish`, when it does not compute the rows in order (a
    /// parallel product).
    fn apply_f32_streamed(&self, x: &mut [f32], finish: &mut PieceF32<'_>) -> bool;
}
