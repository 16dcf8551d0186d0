//! The V-cycle: Chebyshev smoothing in `D⁻¹A` before and after the coarse correction,
//! exact dense solve on the coarsest level.
//!
//! The smoother is the fixed Chebyshev polynomial `x ← x + p(D⁻¹A) D⁻¹ (b − A x)` for the
//! interval `[λ/ratio, λ]`, `λ = safety · λ_max(D⁻¹A)`: the same linear map before and after
//! the coarse correction, so the V-cycle is a symmetric operator; it is positive definite as
//! long as `λ` bounds the spectrum of `D⁻¹A` from above.
//!
//! Cost per level of degree `k`: `k` operator applications before (the first step from the
//! zero guess is free, the last one yields the residual to restrict) and `k` after, plus one
//! application each of `P` and `Pᵀ`.
//!
//! On the fine level the caller's operator only computes `q = A v`; the update of the
//! residual (`r = b − q` or `r ← r − q`) is left [`Pending`] and done by the next smoother
//! step in its own pass over the node blocks, with the same arithmetic, instead of in a
//! pass of its own (five of the six such updates of a V-cycle at degree 3; the last one of
//! the pre-smoothing, whose residual is restricted, keeps its own pass): one pass over the
//! vectors fewer per update (`docs/benchmarks.md` §11).
//!
//! When the caller's operator [streams](LinearOperator::apply_streamed) its product (the
//! lattice operator on one thread), the update and the step are done on each piece of rows
//! as it comes out of the product, while its vectors are still in cache, and `q` is never
//! written: every fine-level product and the pass after it become one pass. Same arithmetic
//! entry by entry, so the same bits, and the vectors are read once where they were read twice
//! (`docs/benchmarks.md` 5c, §11).
//!
//! When the caller's operator has an `f32` product, the fine level runs in `f32`
//! instead, with the same structure ([`super::vcycle_f32`]), and calls [`descend`] for the
//! coarse levels: `vcycle_f32` builds on this module, never the other way round. The smoother's
//! vocabulary both use is [`super::smoother`].

use std::ops::Range;

use nalgebra_sparse::CsrMatrix;

use super::blocks::{BlockInverse, Blocks, block_mul};
use super::grouped::GroupedRows;
use super::hierarchy::{Hierarchy, Level};
use super::par::{self, for_block_groups};
use super::settings::AmgSettings;
use super::smoother::{Chebyshev, Input, LevelWork, Step, Update};
use crate::operator::LinearOperator;

/// A product `q = A v` that a level operator left in `q` for the next smoother step to fold
/// into the residual `r`, in the same pass over the vectors as the step itself.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Pending<'a> {
    /// `r` is up to date.
    Nothing,
    /// `r = b − q` is still to be formed.
    Residual(&'a [f64]),
    /// `r ← r − q` is still to be done.
    Sub,
}

impl Pending<'_> {
    /// Does the pending update of the entries `first .. first + r.len()` of `r` (`r` and
    /// `q` hold just those).
    #[inline(always)]
    fn apply_to(self, first: usize, q: &[f64], r: &mut [f64]) {
        match self {
            Pending::Nothing => {}
            Pending::Residual(b) => {
                let b = &b[first..first + r.len()];
                for ((ri, &bi), &qi) in r.iter_mut().zip(b).zip(q) {
                    *ri = bi - qi;
                }
            }
            Pending::Sub => {
                for (ri, &qi) in r.iter_mut().zip(q) {
                    *ri -= qi;
                }
            }
        }
    }

    /// Does the pending update of the whole of `r` on its own (row-parallel).
    fn settle(self, q: &[f64], r: &mut [f64]) {
        if let Pending::Nothing = self {
            return;
        }
        assert_eq!(q.len(), r.len(), "pending update: length mismatch");
        if let Pending::Residual(b) = self {
            assert_eq!(b.len(), r.len(), "pending residual: length mismatch");
        }
        par::rows(r, |first, r| {
            self.apply_to(first, &q[first..first + r.len()], r)
        });
    }
}

/// One fused smoother step over all blocks: `r` first receives the `pending` update, then
/// the [`Step`].
fn step(
    level: &Level,
    pending: Pending<'_>,
    q: &[f64],
    r: &mut [f64],
    d: &mut [f64],
    x: &mut [f64],
    s: Step,
) {
    let blocks: &Blocks = &level.blocks;
    let dinv = &level.dinv;
    if blocks.uniform_size() == Some(6) {
        let group = |range: Range<usize>, (x, d, r): (&mut [f64], &mut [f64], &mut [f64])| {
            let q = match pending {
                Pending::Nothing => &[][..],
                _ => &q[6 * range.start..6 * range.end],
            };
            step_6x6(dinv, range, pending, q, r, d, x, s);
        };
        for_block_groups(blocks.ptr(), (x, d, r), &group);
        return;
    }
    let Step {
        c_d,
        c_w,
        overwrite,
    } = s;
    pending.settle(q, r);
    let r: &[f64] = r;
    for_block_groups(
        blocks.ptr(),
        (x, d, r),
        &|range: Range<usize>, (x, d, r)| {
            let first = blocks.ptr()[range.start];
            let mut w = [0.0f64; 64];
            for k in range {
                let dofs = blocks.range(k);
                let local = dofs.start - first..dofs.end - first;
                let s = local.len();
                if s > w.len() {
                    // Unusually large block: no scratch on the stack, go entry by entry.
                    let m = dinv.block(k);
                    for a in 0..s {
                        let mut acc = 0.0;
                        for b in 0..s {
                            acc += m[a * s + b] * r[local.start + b];
                        }
                        let i = local.start + a;
                        d[i] = if c_d == 0.0 {
                            c_w * acc
                        } else {
                            c_d * d[i] + c_w * acc
                        };
                        x[i] = if overwrite { d[i] } else { x[i] + d[i] };
                    }
                    continue;
                }
                block_mul(dinv.block(k), &r[local.clone()], &mut w[..s]);
                for (a, &wa) in w[..s].iter().enumerate() {
                    let i = local.start + a;
                    d[i] = if c_d == 0.0 {
                        c_w * wa
                    } else {
                        c_d * d[i] + c_w * wa
                    };
                    x[i] = if overwrite { d[i] } else { x[i] + d[i] };
                }
            }
        },
    );
}

/// [`step`] over the `6 × 6` blocks `nodes` (the fine level of a frame lattice); `q`, `r`,
/// `d` and `x` hold just their entries (`q` may be empty if nothing is `pending`). The step's
/// two branches (`c_d = 0`, `overwrite`) are picked once, and the loop over the blocks is
/// compiled once per choice with them as constants. Same arithmetic as the generic path of
/// [`step`]: `D⁻¹` blocks are exactly symmetric, so row `a` of a block is read as its
/// column `a`, summed in the same order.
#[allow(clippy::too_many_arguments)]
#[inline]
fn step_6x6(
    dinv: &BlockInverse,
    nodes: Range<usize>,
    pending: Pending<'_>,
    q: &[f64],
    r: &mut [f64],
    d: &mut [f64],
    x: &mut [f64],
    s: Step,
) {
    /// The loop over the blocks, the branches as constants.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn each_block<const ZERO_D: bool, const OVERWRITE: bool>(
        dinv: &BlockInverse,
        nodes: Range<usize>,
        pending: Pending<'_>,
        q: &[f64],
        r: &mut [f64],
        d: &mut [f64],
        x: &mut [f64],
        c_d: f64,
        c_w: f64,
    ) {
        let first = nodes.start;
        for k in nodes {
            let m: &[f64; 36] = dinv.block(k).try_into().expect("6 × 6 block");
            let o = 6 * (k - first);
            let rk: &mut [f64; 6] = (&mut r[o..o + 6]).try_into().expect("6 entries");
            if !matches!(pending, Pending::Nothing) {
                pending.apply_to(6 * k, &q[o..o + 6], rk);
            }
            let rk: &[f64; 6] = rk;
            let mut acc = [0.0f64; 6];
            for b in 0..6 {
                let col: &[f64; 6] = m[6 * b..6 * b + 6].try_into().expect("6 entries");
                for a in 0..6 {
                    acc[a] += col[a] * rk[b];
                }
            }
            let dk: &mut [f64; 6] = (&mut d[o..o + 6]).try_into().expect("6 entries");
            let xk: &mut [f64; 6] = (&mut x[o..o + 6]).try_into().expect("6 entries");
            for a in 0..6 {
                dk[a] = if ZERO_D {
                    c_w * acc[a]
                } else {
                    c_d * dk[a] + c_w * acc[a]
                };
                xk[a] = if OVERWRITE { dk[a] } else { xk[a] + dk[a] };
            }
        }
    }

    let Step {
        c_d,
        c_w,
        overwrite,
    } = s;
    match (c_d == 0.0, overwrite) {
        (true, true) => each_block::<true, true>(dinv, nodes, pending, q, r, d, x, c_d, c_w),
        (true, false) => each_block::<true, false>(dinv, nodes, pending, q, r, d, x, c_d, c_w),
        (false, true) => each_block::<false, true>(dinv, nodes, pending, q, r, d, x, c_d, c_w),
        (false, false) => each_block::<false, false>(dinv, nodes, pending, q, r, d, x, c_d, c_w),
    }
}

/// The operator a smoothed level is applied with: the level's CSR matrix, or (fine level
/// only) a caller's operator representing the same masked matrix.
/// Both may leave the update of `r` [`Pending`] on the product in `q` (scratch of the
/// level's length), for the next smoother step or [`Pending::settle`] to do.
pub(crate) trait LevelOperator {
    /// `r = b − A x`.
    fn residual<'b>(&self, b: &'b [f64], x: &[f64], r: &mut [f64], q: &mut [f64]) -> Pending<'b>;
    /// `r ← r − A x`.
    fn matvec_sub(&self, x: &[f64], r: &mut [f64], q: &mut [f64]) -> Pending<'static>;

    /// The product of `input` with its `update` of `r`, then the smoother step `s` (if any).
    fn update_then_step(
        &self,
        level: &Level,
        w: &mut LevelWork,
        input: Input,
        update: Update,
        s: Option<Step>,
    ) {
        update_then_step_in_passes(self, level, w, input, update, s);
    }
}

/// [`LevelOperator::update_then_step`] as a product followed by a pass of its own.
fn update_then_step_in_passes<O: LevelOperator + ?Sized>(
    a: &O,
    level: &Level,
    w: &mut LevelWork,
    input: Input,
    update: Update,
    s: Option<Step>,
) {
    let LevelWork { b, x, r, d, q } = w;
    let v = match input {
        Input::X => &x[..],
        Input::D => &d[..],
    };
    let pending = match update {
        Update::Residual => a.residual(b, v, r, q),
        Update::Sub => a.matvec_sub(v, r, q),
    };
    match s {
        Some(s) => step(level, pending, q, r, d, x, s),
        None => pending.settle(q, r),
    }
}

impl LevelOperator for CsrMatrix<f64> {
    #[inline]
    fn residual<'b>(&self, b: &'b [f64], x: &[f64], r: &mut [f64], _q: &mut [f64]) -> Pending<'b> {
        par::residual(self, b, x, r);
        Pending::Nothing
    }

    #[inline]
    fn matvec_sub(&self, x: &[f64], r: &mut [f64], _q: &mut [f64]) -> Pending<'static> {
        par::matvec_sub(self, x, r);
        Pending::Nothing
    }
}

impl LevelOperator for GroupedRows {
    #[inline]
    fn residual<'b>(&self, b: &'b [f64], x: &[f64], r: &mut [f64], _q: &mut [f64]) -> Pending<'b> {
        GroupedRows::residual(self, b, x, r);
        Pending::Nothing
    }

    #[inline]
    fn matvec_sub(&self, x: &[f64], r: &mut [f64], _q: &mut [f64]) -> Pending<'static> {
        self.apply_sub(x, r);
        Pending::Nothing
    }
}

/// A caller's fine operator ([`LinearOperator`]): one application into `q`, the vector
/// update left pending (it then costs no pass of its own); or, when the operator can
/// [stream](LinearOperator::apply_streamed) its rows (on one thread), the update and the
/// smoother step done on each piece of rows as it comes, without `q`.
pub(crate) struct Fine<'a, A: ?Sized>(pub(crate) &'a A);

impl<A: LinearOperator + ?Sized> LevelOperator for Fine<'_, A> {
    fn residual<'b>(&self, b: &'b [f64], x: &[f64], _r: &mut [f64], q: &mut [f64]) -> Pending<'b> {
        self.0.apply(x, q);
        Pending::Residual(b)
    }

    fn matvec_sub(&self, x: &[f64], _r: &mut [f64], q: &mut [f64]) -> Pending<'static> {
        self.0.apply(x, q);
        Pending::Sub
    }

    fn update_then_step(
        &self,
        level: &Level,
        w: &mut LevelWork,
        input: Input,
        update: Update,
        s: Option<Step>,
    ) {
        if level.blocks.uniform_size() != Some(6) || !stream(self.0, level, w, input, update, s) {
            update_then_step_in_passes(self, level, w, input, update, s);
        }
    }
}

/// [`LevelOperator::update_then_step`] on the pieces of a streamed product (`false` when
/// the operator does not stream). Each entry gets the arithmetic of the passes.
fn stream<A: LinearOperator + ?Sized>(
    a: &A,
    level: &Level,
    w: &mut LevelWork,
    input: Input,
    update: Update,
    s: Option<Step>,
) -> bool {
    let LevelWork { b, x, r, d, .. } = w;
    let (v, other) = match input {
        Input::X => (x, d),
        Input::D => (d, x),
    };
    let pending = match update {
        Update::Residual => Pending::Residual(b),
        Update::Sub => Pending::Sub,
    };
    let dinv = &level.dinv;
    a.apply_streamed(6, v, &mut |first, v: &mut [f64], q: &[f64]| {
        let dofs = first..first + q.len();
        let r = &mut r[dofs.clone()];
        match s {
            None => pending.apply_to(first, q, r),
            Some(s) => {
                let other = &mut other[dofs.clone()];
                let (x, d) = match input {
                    Input::X => (v, other),
                    Input::D => (other, v),
                };
                step_6x6(dinv, dofs.start / 6..dofs.end / 6, pending, q, r, d, x, s);
            }
        }
    })
}

/// Pre-smoothing from the zero guess: `x = S b`, leaving `r = b − A x`.
fn pre_smooth<O: LevelOperator + ?Sized>(level: &Level, a: &O, cheb: Chebyshev, w: &mut LevelWork) {
    let LevelWork { b, x, d, q, .. } = w;
    step(level, Pending::Nothing, q, b, d, x, cheb.first(true));
    // residual after every step: that of the result is restricted
    let (mut input, mut update) = (Input::X, Update::Residual);
    for s in cheb.steps() {
        a.update_then_step(level, w, input, update, Some(s));
        (input, update) = (Input::D, Update::Sub);
    }
    a.update_then_step(level, w, input, update, None);
}

/// Post-smoothing from the current `x`: `x ← x + S (b − A x)`.
fn post_smooth<O: LevelOperator + ?Sized>(
    level: &Level,
    a: &O,
    cheb: Chebyshev,
    w: &mut LevelWork,
) {
    a.update_then_step(
        level,
        w,
        Input::X,
        Update::Residual,
        Some(cheb.first(false)),
    );
    for s in cheb.steps() {
        a.update_then_step(level, w, Input::D, Update::Sub, Some(s));
    }
}

/// Runs one V-cycle for the right-hand side in `ws[0].b`, leaving the result in `ws[0].x`; the fine level is applied with `fine` (when given) instead of its CSR
/// copy.
pub(crate) fn vcycle<A: LinearOperator + ?Sized>(
    h: &Hierarchy,
    settings: &AmgSettings,
    ws: &mut [LevelWork],
    fine: Option<&A>,
) {
    match fine {
        Some(op) if !h.levels.is_empty() => descend_with(h, settings, ws, 0, &Fine(op)),
        _ => descend(h, settings, ws, 0),
    }
}

pub(crate) fn descend(h: &Hierarchy, settings: &AmgSettings, ws: &mut [LevelWork], l: usize) {
    if l == h.levels.len() {
        let w = &mut ws[0];
        w.x.copy_from_slice(&w.b);
        h.coarsest.chol.solve_in_place(&mut w.x);
        return;
    }
    match &h.levels[l].a_rows {
        Some(grouped) => descend_with(h, settings, ws, l, grouped),
        None => descend_with(h, settings, ws, l, &h.levels[l].a),
    }
}

/// One level of the V-cycle with the level operator `a`.
fn descend_with<O: LevelOperator + ?Sized>(
    h: &Hierarchy,
    settings: &AmgSettings,
    ws: &mut [LevelWork],
    l: usize,
    a: &O,
) {
    let level = &h.levels[l];
    let cheb = Chebyshev::new(level, l, settings);
    let (here, below) = ws.split_at_mut(1);
    let w = &mut here[0];
    pre_smooth(level, a, cheb, w);
    level.pt_rows.apply::<false>(&w.r, &mut below[0].b);
    descend(h, settings, below, l + 1);
    level.p_rows.apply::<true>(&below[0].x, &mut w.x);
    post_smooth(level, a, cheb, w);
}
