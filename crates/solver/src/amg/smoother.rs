//! The smoother's vocabulary, shared by the `f64` V-cycle ([`super::cycle`]) and its
//! `f32` fine level ([`super::vcycle_f32`]): a level's work vectors, its Chebyshev
//! coefficients and the steps and products they are made of.

use super::hierarchy::Level;
use super::settings::AmgSettings;

/// Work vectors of one level.
#[derive(Debug, Clone)]
pub(crate) struct LevelWork {
    /// Right-hand side.
    pub(super) b: Vec<f64>,
    /// Approximate solution.
    pub(super) x: Vec<f64>,
    /// Residual.
    pub(super) r: Vec<f64>,
    /// Chebyshev direction.
    pub(super) d: Vec<f64>,
    /// Operator product scratch (fine level only: used with a caller's operator).
    pub(super) q: Vec<f64>,
}

impl LevelWork {
    /// The right-hand side.
    pub(crate) fn b_mut(&mut self) -> &mut [f64] {
        &mut self.b
    }

    /// The approximate solution.
    pub(crate) fn x(&self) -> &[f64] {
        &self.x
    }
}

/// Chebyshev coefficients of one level.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chebyshev {
    theta: f64,
    delta: f64,
    sigma: f64,
    degree: usize,
}

impl Chebyshev {
    /// Steps `2 ..= degree` (the first one is the caller's: from zero, or after the residual
    /// of the current `x`).
    pub(crate) fn steps(self) -> impl Iterator<Item = Step> {
        let mut rho_old = 1.0 / self.sigma;
        (1..self.degree).map(move |_| {
            let rho = 1.0 / (2.0 * self.sigma - rho_old);
            let s = Step {
                c_d: rho * rho_old,
                c_w: 2.0 * rho / self.delta,
                overwrite: false,
            };
            rho_old = rho;
            s
        })
    }

    /// The first step: `d = D⁻¹ r / θ`, then `x = d` (`overwrite`, from the zero guess) or
    /// `x ← x + d`.
    pub(crate) fn first(self, overwrite: bool) -> Step {
        Step {
            c_d: 0.0,
            c_w: 1.0 / self.theta,
            overwrite,
        }
    }

    /// The smoother of level `l` (0 = fine).
    pub(crate) fn new(level: &Level, l: usize, settings: &AmgSettings) -> Self {
        let hi = settings.eigen_safety * level.lambda;
        let lo = hi / settings.chebyshev_ratio;
        let theta = 0.5 * (hi + lo);
        let delta = 0.5 * (hi - lo);
        Self {
            theta,
            delta,
            sigma: theta / delta,
            degree: if l == 0 {
                settings.smoother_degree
            } else {
                settings.coarse_smoother_degree
            },
        }
    }
}

/// The coefficients of one smoother step: `d ← c_d d + c_w D⁻¹ r`, then `x ← d`
/// (`overwrite`) or `x ← x + d`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    pub(crate) c_d: f64,
    pub(crate) c_w: f64,
    pub(crate) overwrite: bool,
}

/// The vector a smoother's product is of.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Input {
    /// The approximate solution `x`.
    X,
    /// The Chebyshev direction `d`.
    D,
}

/// What a smoother's product `q = A v` does to the residual.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Update {
    /// `r = b − q`.
    Residual,
    /// `r ← r − q`.
    Sub,
}
