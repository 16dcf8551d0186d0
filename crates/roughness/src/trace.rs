//! One-dimensional traces: least-squares drift removal and the population
//! variance of the residuals.
//!
//! The abscissa of a profile `h[0..n]` is the site index `i = 0, 1, …, n−1`.
//! Means are subtracted before any product is formed, so a large constant
//! offset (e.g. heights around 10⁶ with roughness of order 1) does not cause
//! catastrophic cancellation.

use serde::{Deserialize, Serialize};

/// A straight line `h ≈ intercept + slope · i` over the site index `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// Height change per site.
    pub slope: f64,
    /// Value of the line at `i = 0`.
    pub intercept: f64,
}

impl Line {
    /// The line's value at site `i`.
    pub fn at(&self, i: usize) -> f64 {
        self.intercept + self.slope * i as f64
    }
}

/// Least-squares straight line through the profile (abscissa `0..n`).
///
/// An empty profile gives the zero line; a single point gives a flat line
/// through it.
pub fn least_squares_line(profile: &[f64]) -> Line {
    let (mean, slope) = mean_and_slope(profile.len(), |i| profile[i]);
    let x_mean = (profile.len() as f64 - 1.0) / 2.0;
    Line {
        slope,
        intercept: if profile.is_empty() {
            0.0
        } else {
            mean - slope * x_mean
        },
    }
}

/// The residuals of the profile after subtracting its least-squares line.
pub fn detrend(profile: &[f64]) -> Vec<f64> {
    let n = profile.len();
    let (mean, slope) = mean_and_slope(n, |i| profile[i]);
    let x_mean = (n as f64 - 1.0) / 2.0;
    profile
        .iter()
        .enumerate()
        .map(|(i, &h)| (h - mean) - slope * (i as f64 - x_mean))
        .collect()
}

/// Population variance (divided by `n`) of the profile after least-squares
/// drift removal: the squared width of one trace.
///
/// Profiles of length 0, 1 or 2 give exactly `0.0` (a line through two points
/// leaves no residual; an empty profile is taken to have no roughness).
/// Non-finite input propagates to a non-finite result; [`HeightMap`](crate::HeightMap)
/// guarantees finite heights.
pub fn detrended_variance(profile: &[f64]) -> f64 {
    detrended_variance_by(profile.len(), |i| profile[i])
}

/// Width of one trace: the square root of [`detrended_variance`].
pub fn trace_width(profile: &[f64]) -> f64 {
    detrended_variance(profile).sqrt()
}

/// Mean and least-squares slope of `h(0..n)` against the index.
pub(crate) fn mean_and_slope(n: usize, h: impl Fn(usize) -> f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 0.0);
    }
    let nf = n as f64;
    let mean = mean_of(n, &h);
    if n == 1 {
        return (mean, 0.0);
    }
    let x_mean = (nf - 1.0) / 2.0;
    // Σ (i − x̄)² over i = 0..n, exactly n (n² − 1) / 12.
    let sxx = nf * (nf * nf - 1.0) / 12.0;
    let sxy: f64 = (0..n).map(|i| (i as f64 - x_mean) * (h(i) - mean)).sum();
    (mean, sxy / sxx)
}

/// Mean with one refinement pass (sum of deviations from the first estimate).
fn mean_of(n: usize, h: &impl Fn(usize) -> f64) -> f64 {
    let nf = n as f64;
    let first = (0..n).map(h).sum::<f64>() / nf;
    let correction = (0..n).map(|i| h(i) - first).sum::<f64>() / nf;
    first + correction
}

/// Population variance (divided by `n`) of a periodic profile: only its mean
/// removed (docs/model.md "Model variants": periodic traces). Empty and one-point
/// profiles give `0.0`.
pub fn periodic_variance(profile: &[f64]) -> f64 {
    periodic_variance_by(profile.len(), |i| profile[i])
}

/// [`periodic_variance`] for a profile given by an index function.
pub(crate) fn periodic_variance_by(n: usize, h: impl Fn(usize) -> f64) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let mean = mean_of(n, &h);
    let ss: f64 = (0..n)
        .map(|i| {
            let r = h(i) - mean;
            r * r
        })
        .sum();
    ss / n as f64
}

/// [`detrended_variance`] for a profile given by an index function.
pub(crate) fn detrended_variance_by(n: usize, h: impl Fn(usize) -> f64) -> f64 {
    if n < 3 {
        return 0.0;
    }
    let (mean, slope) = mean_and_slope(n, &h);
    let x_mean = (n as f64 - 1.0) / 2.0;
    let ss: f64 = (0..n)
        .map(|i| {
            let r = (h(i) - mean) - slope * (i as f64 - x_mean);
            r * r
        })
        .sum();
    ss / n as f64
}
