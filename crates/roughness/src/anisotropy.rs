//! Anisotropy of an ensemble of surfaces: `W_x/W_y` with its standard error.
//!
//! Use it to ask whether the surfaces are as rough along x as along y: a crack of an
//! unnotched cube is isotropic by symmetry (the ratio is 1 within its error), while a notch
//! front singles out one direction (Nukala et al. found their notched surfaces isotropic).
//!
//! Over `n` samples with squared widths `a_i = W_x²`, `b_i = W_y²` (paired: both from one
//! surface), the ratio is `ρ = √R`, `R = ā / b̄`, the ratio of the ensemble widths
//! `√⟨W_x²⟩ / √⟨W_y²⟩`. Its error is the delta-method error of a ratio of paired means:
//! `se(R)² = Σ (a_i − R b_i)² / ((n − 1) · n · b̄²)` and `se(ρ) = se(R) / (2ρ)`. Pairing
//! matters: `W_x` and `W_y` of one surface are correlated (a rough sample is rough both
//! ways), and treating them as independent would overstate the error.
//!
//! ```
//! use roughness::{Roughness, anisotropy};
//! let samples = [Roughness::from_squares(1.0, 1.0), Roughness::from_squares(4.0, 1.0)];
//! let a = anisotropy(&samples).unwrap();
//! assert!((a.ratio - 2.5f64.sqrt()).abs() < 1e-12);
//! assert!((a.ratio_err.unwrap() - 1.5 / (2.0 * 2.5f64.sqrt())).abs() < 1e-12);
//! ```
//!
//! # Reference
//! The variance of the ratio estimator: W. G. Cochran, *Sampling Techniques* (3rd ed., 1977),
//! ch. 6, without the finite-population factor.

use crate::width::Roughness;

/// `W_x/W_y` over an ensemble.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anisotropy {
    /// `√(⟨W_x²⟩ / ⟨W_y²⟩)`.
    pub ratio: f64,
    /// Its standard error (delta method, paired samples); `None` with one sample.
    pub ratio_err: Option<f64>,
    /// Number of samples.
    pub count: usize,
}

/// `W_x/W_y` of `samples` and its error (module docs); `None` without samples, when every
/// `W_y` is zero or when a width is not finite.
pub fn anisotropy(samples: &[Roughness]) -> Option<Anisotropy> {
    let n = samples.len();
    if n == 0
        || samples
            .iter()
            .any(|r| !(r.w_x.is_finite() && r.w_y.is_finite()))
    {
        return None;
    }
    let mean_a = samples.iter().map(Roughness::w_x_squared).sum::<f64>() / n as f64;
    let mean_b = samples.iter().map(Roughness::w_y_squared).sum::<f64>() / n as f64;
    if mean_b <= 0.0 {
        return None;
    }
    let r = mean_a / mean_b;
    let ratio = r.sqrt();
    let ratio_err = (n > 1).then(|| {
        let ss: f64 = samples
            .iter()
            .map(|s| (s.w_x_squared() - r * s.w_y_squared()).powi(2))
            .sum();
        let se_r = (ss / ((n - 1) as f64 * n as f64 * mean_b * mean_b)).sqrt();
        if ratio > 0.0 {
            se_r / (2.0 * ratio)
        } else {
            0.0
        }
    });
    Some(Anisotropy {
        ratio,
        ratio_err,
        count: n,
    })
}
