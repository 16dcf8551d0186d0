//! The V-cycle's fine level in `f32`, when the caller's fine operator has a product in `f32`
//! ([`OperatorF32`], [`LinearOperator::operator_f32`](crate::LinearOperator::operator_f32)).
//!
//! The same V-cycle as in `f64` ([`cycle`](super::cycle)): Chebyshev smoothing in `D⁻¹A`
//! before and after the coarse correction, the residual updates fused into the next
//! smoother step and, on one thread, into the streamed product. Only the fine level's
//! vectors, its `D⁻¹` blocks and its arithmetic are `f32`, in the component-major layout of
//! [`operator_f32`](crate::operator_f32) (DOF `c` of node `k` at `c · stride + k`):
//! eight nodes of one component fill a 256-bit register. The coarse levels stay `f64`; the
//! restriction reads the `f32` residual and sums in `f64`, the prolongation sums in `f64` and
//! adds in `f32`. CG, its product and its vectors are `f64` throughout: the preconditioner
//! only has to be a fixed map close to the `f64` V-cycle.

use std::ops::Range;

use super::cycle::descend;
use super::fine_f32::{FineF32, GROUP, SYM};
use super::hierarchy::Hierarchy;
use super::settings::AmgSettings;
use super::smoother::{Chebyshev, Input, LevelWork, Step, Update};
use crate::operator_f32::{LANES_F32, OperatorF32};

/// The fine level's `f32` work vectors.
#[derive(Debug, Clone)]
pub(crate) struct WorkF32 {
    b: Vec<f32>,
    x: Vec<f32>,
    r: Vec<f32>,
    d: Vec<f32>,
    q: Vec<f32>,
}

impl WorkF32 {
    pub(crate) fn new(fine: &FineF32) -> Self {
        let n = 6 * fine.stride;
        Self {
            b: vec![0.0; n],
            x: vec![0.0; n],
            r: vec![0.0; n],
            d: vec![0.0; n],
            q: vec![0.0; n],
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.b.len()
    }

    /// The right-hand side from the `f64` node-major `r`: free entries rounded, the others
    /// zero.
    pub(crate) fn set_rhs(&mut self, r: &[f64], free: &[bool], stride: usize) {
        let b = components(&mut self.b, stride);
        for (k, (r, f)) in r.chunks_exact(6).zip(free.chunks_exact(6)).enumerate() {
            for c in 0..6 {
                b[c][k] = if f[c] { r[c] as f32 } else { 0.0 };
            }
        }
    }

    /// `z` from the solution: free entries widened, the others `r`.
    pub(crate) fn solution(&self, r: &[f64], free: &[bool], stride: usize, z: &mut [f64]) {
        let mut parts = self.x.chunks_exact(stride);
        let x: [&[f32]; 6] = std::array::from_fn(|_| parts.next().expect("six components"));
        for (k, ((z, r), f)) in z
            .chunks_exact_mut(6)
            .zip(r.chunks_exact(6))
            .zip(free.chunks_exact(6))
            .enumerate()
        {
            for c in 0..6 {
                z[c] = if f[c] { f64::from(x[c][k]) } else { r[c] };
            }
        }
    }
}

/// What a product leaves to do to `r` before a step: nothing, `r = b − q` or `r ← r − q`.
const NOTHING: u8 = 0;
const RESIDUAL: u8 = 1;
const SUB: u8 = 2;

/// Nodes per parallel task of a step that is not streamed.
const PARALLEL_NODES: usize = 2048;

/// The six components of a vector, or of a part of one (a range of nodes).
fn components<T>(v: &mut [T], stride: usize) -> [&mut [T]; 6] {
    let mut parts = v.chunks_exact_mut(stride);
    std::array::from_fn(|_| parts.next().expect("six components"))
}

/// The entries of `nodes` in the six components of `v` (component stride `stride`).
fn part<'a, T>(v: &'a mut [T], stride: usize, nodes: &Range<usize>) -> [&'a mut [T]; 6] {
    components(v, stride).map(|c| &mut c[nodes.clone()])
}

/// A product's entries by component, the first being node `first`'s.
#[derive(Clone, Copy)]
struct Piece<'a> {
    q: [&'a [f32]; 6],
    first: usize,
}

/// The vectors of a step on the nodes from `base`, by component.
struct Vectors<'a> {
    base: usize,
    b: [&'a [f32]; 6],
    r: [&'a mut [f32]; 6],
    d: [&'a mut [f32]; 6],
    x: [&'a mut [f32]; 6],
}

impl<'a> Vectors<'a> {
    /// The vectors of `nodes` (whole vectors of component stride `stride`).
    fn of(
        nodes: &Range<usize>,
        stride: usize,
        (b, r, d, x): (&'a [f32], &'a mut [f32], &'a mut [f32], &'a mut [f32]),
    ) -> Self {
        let mut bs = b.chunks_exact(stride);
        Self {
            base: nodes.start,
            b: std::array::from_fn(|_| &bs.next().expect("six components")[nodes.clone()]),
            r: part(r, stride, nodes),
            d: part(d, stride, nodes),
            x: part(x, stride, nodes),
        }
    }

    /// The first `mid` nodes and the rest.
    fn split(self, mid: usize) -> (Self, Self) {
        fn halves(v: [&mut [f32]; 6], mid: usize) -> ([&mut [f32]; 6], [&mut [f32]; 6]) {
            let mut lo: [&mut [f32]; 6] = Default::default();
            let mut hi: [&mut [f32]; 6] = Default::default();
            for (c, v) in v.into_iter().enumerate() {
                (lo[c], hi[c]) = v.split_at_mut(mid);
            }
            (lo, hi)
        }
        let (r0, r1) = halves(self.r, mid);
        let (d0, d1) = halves(self.d, mid);
        let (x0, x1) = halves(self.x, mid);
        let b0 = self.b.map(|b| &b[..mid]);
        let b1 = self.b.map(|b| &b[mid..]);
        (
            Self {
                base: self.base,
                b: b0,
                r: r0,
                d: d0,
                x: x0,
            },
            Self {
                base: self.base + mid,
                b: b1,
                r: r1,
                d: d1,
                x: x1,
            },
        )
    }

    fn nodes(&self) -> usize {
        self.b[0].len()
    }
}

/// The smoother step `s` (or, without one, just the pending update of `r`) on the nodes of
/// `v`; in parallel halves for large vectors on several threads (every entry is computed
/// alone, so the bits do not depend on the split).
fn step(fine: &FineF32, pending: u8, q: Piece<'_>, v: Vectors<'_>, s: Option<Step>) {
    let n = v.nodes();
    if n > PARALLEL_NODES && rayon::current_num_threads() > 1 {
        let mid = (n / 2).next_multiple_of(LANES_F32);
        let (lo, hi) = v.split(mid);
        rayon::join(
            || step(fine, pending, q, lo, s),
            || step(fine, pending, q, hi, s),
        );
        return;
    }
    let Some(s) = s else {
        return match pending {
            RESIDUAL => settle::<RESIDUAL>(q, v),
            SUB => settle::<SUB>(q, v),
            _ => {}
        };
    };
    let (c_d, c_w) = (s.c_d as f32, s.c_w as f32);
    macro_rules! go {
        ($z:expr, $o:expr) => {
            match pending {
                RESIDUAL => step_with::<$z, $o, RESIDUAL>(fine, q, v, c_d, c_w),
                SUB => step_with::<$z, $o, SUB>(fine, q, v, c_d, c_w),
                _ => step_with::<$z, $o, NOTHING>(fine, q, v, c_d, c_w),
            }
        };
    }
    match (s.c_d == 0.0, s.overwrite) {
        (true, true) => go!(true, true),
        (true, false) => go!(true, false),
        (false, true) => go!(false, true),
        (false, false) => go!(false, false),
    }
}

/// The pending update alone.
fn settle<const P: u8>(q: Piece<'_>, v: Vectors<'_>) {
    let (first, n) = (v.base - q.first, v.nodes());
    for (c, r) in v.r.into_iter().enumerate() {
        let q = &q.q[c][first..first + n];
        if P == RESIDUAL {
            for ((ri, &bi), &qi) in r.iter_mut().zip(v.b[c]).zip(q) {
                *ri = bi - qi;
            }
        } else {
            for (ri, &qi) in r.iter_mut().zip(q) {
                *ri -= qi;
            }
        }
    }
}

fn step_with<const ZERO_D: bool, const OVERWRITE: bool, const P: u8>(
    fine: &FineF32,
    q: Piece<'_>,
    mut v: Vectors<'_>,
    c_d: f32,
    c_w: f32,
) {
    let n = v.nodes();
    let mut i = 0;
    while i + LANES_F32 <= n {
        group::<ZERO_D, OVERWRITE, P, true>(fine, i, LANES_F32, q, &mut v, c_d, c_w);
        i += LANES_F32;
    }
    if i < n {
        group::<ZERO_D, OVERWRITE, P, false>(fine, i, n - i, q, &mut v, c_d, c_w);
    }
}

/// Eight lanes of `f32`.
type Lanes = [f32; LANES_F32];

/// The first `lanes` entries of `s` (all eight when `FULL`), the others zero.
#[inline(always)]
fn load<const FULL: bool>(s: &[f32], lanes: usize) -> Lanes {
    if FULL {
        s[..LANES_F32].try_into().expect("eight lanes")
    } else {
        let mut v = [0.0; LANES_F32];
        v[..lanes].copy_from_slice(&s[..lanes]);
        v
    }
}

/// Writes the first `lanes` entries of `v` (all eight when `FULL`) to `s`.
#[inline(always)]
fn store<const FULL: bool>(s: &mut [f32], v: &Lanes, lanes: usize) {
    if FULL {
        s[..LANES_F32].copy_from_slice(v);
    } else {
        s[..lanes].copy_from_slice(&v[..lanes]);
    }
}

/// The step on the `lanes` nodes from the `i`-th of `v` (eight when `FULL`, fewer for the
/// last ones), in eight lanes: `D⁻¹` is read for eight nodes (those of a last partial group
/// are padding).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn group<const ZERO_D: bool, const OVERWRITE: bool, const P: u8, const FULL: bool>(
    fine: &FineF32,
    i: usize,
    lanes: usize,
    q: Piece<'_>,
    v: &mut Vectors<'_>,
    c_d: f32,
    c_w: f32,
) {
    let k = v.base + i;
    let m: &[f32; GROUP] = fine.dinv[GROUP * (k / LANES_F32)..][..GROUP]
        .try_into()
        .expect("one group");
    let rk: [Lanes; 6] = std::array::from_fn(|c| {
        let mut r = load::<FULL>(&v.r[c][i..], lanes);
        if P != NOTHING {
            let qc = load::<FULL>(&q.q[c][k - q.first..], lanes);
            if P == RESIDUAL {
                let b = load::<FULL>(&v.b[c][i..], lanes);
                for l in 0..LANES_F32 {
                    r[l] = b[l] - qc[l];
                }
            } else {
                for l in 0..LANES_F32 {
                    r[l] -= qc[l];
                }
            }
            store::<FULL>(&mut v.r[c][i..], &r, lanes);
        }
        r
    });
    for (a, row) in SYM.iter().enumerate() {
        let mut acc = [0.0f32; LANES_F32];
        for (&e, rb) in row.iter().zip(&rk) {
            let me = &m[LANES_F32 * e..][..LANES_F32];
            for l in 0..LANES_F32 {
                acc[l] += me[l] * rb[l];
            }
        }
        let mut d = load::<FULL>(&v.d[a][i..], lanes);
        let mut x = load::<FULL>(&v.x[a][i..], lanes);
        for l in 0..LANES_F32 {
            d[l] = if ZERO_D {
                c_w * acc[l]
            } else {
                c_d * d[l] + c_w * acc[l]
            };
            x[l] = if OVERWRITE { d[l] } else { x[l] + d[l] };
        }
        store::<FULL>(&mut v.d[a][i..], &d, lanes);
        store::<FULL>(&mut v.x[a][i..], &x, lanes);
    }
}

/// The product of `input` with its `update` of `r`, then the step `s` (if any): on the
/// pieces of a streamed product as they come, or after the whole product.
fn update_then_step(
    op: &dyn OperatorF32,
    fine: &FineF32,
    w: &mut WorkF32,
    input: Input,
    update: Update,
    s: Option<Step>,
) {
    let WorkF32 { b, x, r, d, q } = w;
    let stride = fine.stride;
    let (v, other) = match input {
        Input::X => (x, d),
        Input::D => (d, x),
    };
    let pending = match update {
        Update::Residual => RESIDUAL,
        Update::Sub => SUB,
    };
    let streamed = op.apply_f32_streamed(v, &mut |nodes, v: &mut [f32], q: &[f32]| {
        let mut qs = q.chunks_exact(nodes.len());
        let piece = Piece {
            q: std::array::from_fn(|_| qs.next().expect("six components")),
            first: nodes.start,
        };
        let (x, d) = match input {
            Input::X => (&mut *v, &mut other[..]),
            Input::D => (&mut other[..], &mut *v),
        };
        let vectors = Vectors::of(&nodes, stride, (b, r, d, x));
        step(fine, pending, piece, vectors, s);
    });
    if !streamed {
        op.apply_f32(v, q);
        let mut qs = q.chunks_exact(stride);
        let piece = Piece {
            q: std::array::from_fn(|_| qs.next().expect("six components")),
            first: 0,
        };
        let (x, d) = match input {
            Input::X => (v, other),
            Input::D => (other, v),
        };
        let vectors = Vectors::of(&(0..fine.nodes), stride, (b, r, d, x));
        step(fine, pending, piece, vectors, s);
    }
}

/// The fine level of the V-cycle in `f32`: right-hand side in `w.b`, result in
/// `w.x`; the levels below in `below` (`f64`).
pub(crate) fn fine_level(
    h: &Hierarchy,
    fine: &FineF32,
    settings: &AmgSettings,
    op: &dyn OperatorF32,
    w: &mut WorkF32,
    below: &mut [LevelWork],
) {
    let level = &h.levels[0];
    let cheb = Chebyshev::new(level, 0, settings);
    // pre-smoothing from zero; the residual of its result is restricted
    {
        let WorkF32 { b, x, r, d, .. } = w;
        // the first step reads `r = b`
        r.copy_from_slice(b);
        let none = Piece {
            q: [&[]; 6],
            first: 0,
        };
        let vectors = Vectors::of(&(0..fine.nodes), fine.stride, (b, r, d, x));
        step(fine, NOTHING, none, vectors, Some(cheb.first(true)));
    }
    let (mut input, mut update) = (Input::X, Update::Residual);
    for s in cheb.steps() {
        update_then_step(op, fine, w, input, update, Some(s));
        (input, update) = (Input::D, Update::Sub);
    }
    update_then_step(op, fine, w, input, update, None);
    fine.pt.apply::<false>(&w.r, below[0].b_mut());
    descend(h, settings, below, 1);
    level.p_rows.add_to_f32(below[0].x(), &mut w.x, fine.stride);
    // post-smoothing from the current `x`
    update_then_step(
        op,
        fine,
        w,
        Input::X,
        Update::Residual,
        Some(cheb.first(false)),
    );
    for s in cheb.steps() {
        update_then_step(op, fine, w, Input::D, Update::Sub, Some(s));
    }
}

/// Runs one V-cycle with the fine level in `f32` ([`super::vcycle_f32`]) for the
/// residual `r` (node-major `f64`), leaving `z = M r` (constrained entries `r`).
pub(crate) fn vcycle(
    h: &Hierarchy,
    settings: &AmgSettings,
    w: &mut WorkF32,
    levels: &mut [LevelWork],
    op: &dyn OperatorF32,
    r: &[f64],
    z: &mut [f64],
) {
    let Some(fine) = &h.fine_f32 else {
        unreachable!("f32 V-cycle without its fine copy");
    };
    let stride = fine.stride();
    w.set_rhs(r, &h.free, stride);
    fine_level(h, fine, settings, op, w, &mut levels[1..]);
    w.solution(r, &h.free, stride, z);
}
