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

use std::ops::Range;

use super::blocks::{Blocks, block_mul};
use super::hierarchy::{Hierarchy, Level};
use super::par::{self, for_block_groups};
use super::settings::AmgSettings;

/// Work vectors of one level.
#[derive(Debug, Clone)]
pub(crate) struct LevelWork {
    /// Right-hand side.
    b: Vec<f64>,
    /// Approximate solution.
    x: Vec<f64>,
    /// Residual.
    r: Vec<f64>,
    /// Chebyshev direction.
    d: Vec<f64>,
}

/// Work vectors of every level, allocated once per hierarchy.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    levels: Vec<LevelWork>,
}

impl Workspace {
    pub(crate) fn new(h: &Hierarchy) -> Self {
        let levels = (0..h.depth())
            .map(|l| {
                let n = h.operator(l).nrows();
                let smoothed = l < h.levels.len();
                let m = if smoothed { n } else { 0 };
                LevelWork {
                    b: vec![0.0; n],
                    x: vec![0.0; n],
                    r: vec![0.0; m],
                    d: vec![0.0; m],
                }
            })
            .collect();
        Self { levels }
    }

    /// Whether the buffers still fit the hierarchy.
    pub(crate) fn fits(&self, h: &Hierarchy) -> bool {
        self.levels.len() == h.depth()
            && self
                .levels
                .iter()
                .enumerate()
                .all(|(l, w)| w.b.len() == h.operator(l).nrows())
    }
}

/// Chebyshev coefficients of one level.
#[derive(Debug, Clone, Copy)]
struct Chebyshev {
    theta: f64,
    delta: f64,
    sigma: f64,
    degree: usize,
}

impl Chebyshev {
    fn new(level: &Level, settings: &AmgSettings) -> Self {
        let hi = settings.eigen_safety * level.lambda;
        let lo = hi / settings.chebyshev_ratio;
        let theta = 0.5 * (hi + lo);
        let delta = 0.5 * (hi - lo);
        Self {
            theta,
            delta,
            sigma: theta / delta,
            degree: settings.smoother_degree,
        }
    }
}

/// One fused smoother step over all blocks: `d ← c_d d + c_w D⁻¹ r`, then `x ← d`
/// (`overwrite`) or `x ← x + d`.
fn step(
    level: &Level,
    r: &[f64],
    d: &mut [f64],
    x: &mut [f64],
    c_d: f64,
    c_w: f64,
    overwrite: bool,
) {
    let blocks: &Blocks = &level.blocks;
    let dinv = &level.dinv;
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

/// Pre-smoothing from the zero guess: `x = S b`, leaving `r = b − A x`.
fn pre_smooth(level: &Level, cheb: Chebyshev, w: &mut LevelWork) {
    let LevelWork { b, x, r, d } = w;
    step(level, b, d, x, 0.0, 1.0 / cheb.theta, true);
    par::residual(&level.a, b, x, r);
    chebyshev_tail(level, cheb, x, r, d, true);
}

/// Post-smoothing from the current `x`: `x ← x + S (b − A x)`.
fn post_smooth(level: &Level, cheb: Chebyshev, w: &mut LevelWork) {
    let LevelWork { b, x, r, d } = w;
    par::residual(&level.a, b, x, r);
    step(level, r, d, x, 0.0, 1.0 / cheb.theta, false);
    chebyshev_tail(level, cheb, x, r, d, false);
}

/// Steps `2 ..= degree`; `r` is the residual of `x` on entry. Pre-smoothing
/// (`residual_after`) keeps `r` up to date after every step, so that it ends as the residual
/// of the result; post-smoothing updates `r` only before each step.
fn chebyshev_tail(
    level: &Level,
    cheb: Chebyshev,
    x: &mut [f64],
    r: &mut [f64],
    d: &mut [f64],
    residual_after: bool,
) {
    let mut rho_old = 1.0 / cheb.sigma;
    for _ in 1..cheb.degree {
        if !residual_after {
            par::matvec_sub(&level.a, d, r);
        }
        let rho = 1.0 / (2.0 * cheb.sigma - rho_old);
        step(level, r, d, x, rho * rho_old, 2.0 * rho / cheb.delta, false);
        rho_old = rho;
        if residual_after {
            par::matvec_sub(&level.a, d, r);
        }
    }
}

/// Runs one V-cycle for the right-hand side in `ws.levels[0].b`, leaving the result in
/// `ws.levels[0].x`.
pub(crate) fn vcycle(h: &Hierarchy, settings: &AmgSettings, ws: &mut Workspace) {
    descend(h, settings, &mut ws.levels, 0);
}

fn descend(h: &Hierarchy, settings: &AmgSettings, ws: &mut [LevelWork], l: usize) {
    if l == h.levels.len() {
        let w = &mut ws[0];
        w.x.copy_from_slice(&w.b);
        h.coarsest.chol.solve_in_place(&mut w.x);
        return;
    }
    let level = &h.levels[l];
    let cheb = Chebyshev::new(level, settings);
    let (here, below) = ws.split_at_mut(1);
    let w = &mut here[0];
    pre_smooth(level, cheb, w);
    par::matvec(&level.pt, &w.r, &mut below[0].b);
    descend(h, settings, below, l + 1);
    par::matvec_add(&level.p, &below[0].x, &mut w.x);
    post_smooth(level, cheb, w);
}

/// Access to the fine-level vectors for [`Amg::apply`](crate::Amg).
impl Workspace {
    pub(crate) fn fine_rhs(&mut self) -> &mut [f64] {
        &mut self.levels[0].b
    }

    pub(crate) fn fine_solution(&self) -> &[f64] {
        &self.levels[0].x
    }
}
