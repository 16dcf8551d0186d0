//! Scaling-exponent fits: `ln W = intercept + ζ ln L` over a window of sizes.
//!
//! * [`fit_power_law_weighted`]: weighted least squares with weights `1/σ²`,
//!   where `σ = se(W) / W` is the error of `ln W`. The parameter errors come
//!   from the input errors (they are *not* rescaled by `χ²/dof`; use
//!   [`PowerLawFit::zeta_err_scaled`] for that).
//! * [`fit_power_law_unweighted`]: ordinary least squares, for when errors
//!   are not available. Parameter errors are estimated from the scatter of
//!   the residuals and need at least three sizes.
//! * [`fit_power_law`]: weighted if every point in the window has an error,
//!   unweighted otherwise.
//!
//! The window is any range of `L` values, e.g. `16.0..=512.0` or `..` for
//! all points.

use std::ops::{Bound, RangeBounds};

use serde::{Deserialize, Serialize};

use crate::error::RoughnessError;

/// One point of a finite-size scaling plot: the width `W` at size `L`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SizePoint {
    /// System size `L`.
    pub l: f64,
    /// Width `W(L)`.
    pub w: f64,
    /// Standard error of `W(L)`, if known.
    pub w_err: Option<f64>,
}

impl SizePoint {
    /// A point with a known error.
    pub fn new(l: f64, w: f64, w_err: f64) -> Self {
        SizePoint {
            l,
            w,
            w_err: Some(w_err),
        }
    }

    /// A point without error.
    pub fn without_error(l: f64, w: f64) -> Self {
        SizePoint { l, w, w_err: None }
    }

    /// Error of `ln W`, `se(W) / W`.
    pub fn ln_w_err(&self) -> Option<f64> {
        self.w_err.map(|e| e / self.w)
    }
}

/// How a [`PowerLawFit`] was weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitKind {
    /// Weights `1/σ²` with `σ = se(W)/W`.
    Weighted,
    /// All points weighted equally.
    Unweighted,
}

/// Result of a straight-line fit of `ln W` against `ln L`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowerLawFit {
    /// Roughness exponent ζ (slope).
    pub zeta: f64,
    /// Standard error of ζ. Always present for weighted fits; for unweighted
    /// fits `None` with only two sizes.
    pub zeta_err: Option<f64>,
    /// `ln` of the prefactor: `ln W ≈ intercept + ζ ln L`.
    pub intercept: f64,
    /// Standard error of the intercept (same availability as `zeta_err`).
    pub intercept_err: Option<f64>,
    /// Covariance of ζ and the intercept (same availability as `zeta_err`).
    pub covariance: Option<f64>,
    /// Weighted sum of squared residuals of `ln W` (χ²); for unweighted
    /// fits, the plain sum of squared residuals.
    pub chi2: f64,
    /// Degrees of freedom, number of points − 2.
    pub dof: usize,
    /// `chi2 / dof`, `None` when `dof == 0`. For unweighted fits this is the
    /// residual variance of `ln W`.
    pub chi2_per_dof: Option<f64>,
    /// Which weighting was used.
    pub kind: FitKind,
    /// The sizes `L` that entered the fit, in input order.
    pub sizes: Vec<f64>,
}

impl PowerLawFit {
    /// The prefactor `c` of `W ≈ c L^ζ`.
    pub fn prefactor(&self) -> f64 {
        self.intercept.exp()
    }

    /// The fitted width at size `l`, `c l^ζ`.
    pub fn predict(&self, l: f64) -> f64 {
        (self.intercept + self.zeta * l.ln()).exp()
    }

    /// `zeta_err` multiplied by `sqrt(chi2_per_dof)`: the error when the
    /// scatter, not the input errors, is trusted. For unweighted fits this
    /// equals `zeta_err`. `None` when either factor is unavailable.
    pub fn zeta_err_scaled(&self) -> Option<f64> {
        match self.kind {
            FitKind::Unweighted => self.zeta_err,
            FitKind::Weighted => Some(self.zeta_err? * self.chi2_per_dof?.sqrt()),
        }
    }
}

/// Fits `W ~ L^ζ` over the window: weighted if every point in the window has
/// an error (`w_err` is `Some`), unweighted otherwise.
///
/// # Errors
/// As [`fit_power_law_weighted`] or [`fit_power_law_unweighted`].
pub fn fit_power_law(
    points: &[SizePoint],
    window: impl RangeBounds<f64>,
) -> Result<PowerLawFit, RoughnessError> {
    let selected = select(points, &window)?;
    if selected.iter().all(|p| p.w_err.is_some()) {
        fit_selected(&selected, FitKind::Weighted)
    } else {
        fit_selected(&selected, FitKind::Unweighted)
    }
}

/// Weighted least-squares fit of `ln W` against `ln L` over the window, with
/// weights `1/σ²`, `σ = se(W)/W`.
///
/// # Errors
/// [`RoughnessError::InvalidWindow`] for a NaN or empty window,
/// [`RoughnessError::InvalidSize`] for any point with non-finite or
/// non-positive `L`, and for points in the window:
/// [`RoughnessError::NonPositiveWidth`], [`RoughnessError::MissingWidthError`],
/// [`RoughnessError::InvalidWidthError`] (non-finite or non-positive error),
/// [`RoughnessError::TooFewSizes`] (fewer than 2),
/// [`RoughnessError::DegenerateSizes`] (all `L` equal).
pub fn fit_power_law_weighted(
    points: &[SizePoint],
    window: impl RangeBounds<f64>,
) -> Result<PowerLawFit, RoughnessError> {
    let selected = select(points, &window)?;
    fit_selected(&selected, FitKind::Weighted)
}

/// Ordinary (unweighted) least-squares fit of `ln W` against `ln L` over the
/// window; any `w_err` is ignored. Parameter errors are estimated from the
/// residual scatter and are `None` with only two sizes.
///
/// # Errors
/// As [`fit_power_law_weighted`], except those about errors.
pub fn fit_power_law_unweighted(
    points: &[SizePoint],
    window: impl RangeBounds<f64>,
) -> Result<PowerLawFit, RoughnessError> {
    let selected = select(points, &window)?;
    fit_selected(&selected, FitKind::Unweighted)
}

/// Validates the window and every point's `L`, and returns the points whose
/// `L` is in the window.
fn select<'a>(
    points: &'a [SizePoint],
    window: &impl RangeBounds<f64>,
) -> Result<Vec<&'a SizePoint>, RoughnessError> {
    let value = |b: Bound<&f64>| match b {
        Bound::Included(v) | Bound::Excluded(v) => Some(*v),
        Bound::Unbounded => None,
    };
    let (lo, hi) = (value(window.start_bound()), value(window.end_bound()));
    if lo.is_some_and(f64::is_nan) || hi.is_some_and(f64::is_nan) {
        return Err(RoughnessError::InvalidWindow {
            message: "a bound is NaN".to_owned(),
        });
    }
    if let (Some(lo), Some(hi)) = (lo, hi) {
        let both_included = matches!(window.start_bound(), Bound::Included(_))
            && matches!(window.end_bound(), Bound::Included(_));
        if lo > hi || (lo == hi && !both_included) {
            return Err(RoughnessError::InvalidWindow {
                message: format!("the window from {lo} to {hi} contains no size"),
            });
        }
    }
    for (index, p) in points.iter().enumerate() {
        if !p.l.is_finite() || p.l <= 0.0 {
            return Err(RoughnessError::InvalidSize { index, l: p.l });
        }
    }
    Ok(points.iter().filter(|p| window.contains(&p.l)).collect())
}

fn fit_selected(points: &[&SizePoint], kind: FitKind) -> Result<PowerLawFit, RoughnessError> {
    let mut xs = Vec::with_capacity(points.len());
    let mut ys = Vec::with_capacity(points.len());
    let mut ws = Vec::with_capacity(points.len());
    for p in points {
        if !p.w.is_finite() || p.w <= 0.0 {
            return Err(RoughnessError::NonPositiveWidth { l: p.l, w: p.w });
        }
        let weight = match kind {
            FitKind::Unweighted => 1.0,
            FitKind::Weighted => {
                let err = p
                    .w_err
                    .ok_or(RoughnessError::MissingWidthError { l: p.l })?;
                let sigma = err / p.w;
                if !err.is_finite() || err <= 0.0 || !sigma.is_finite() || sigma <= 0.0 {
                    return Err(RoughnessError::InvalidWidthError { l: p.l, err });
                }
                let weight = 1.0 / (sigma * sigma);
                if !weight.is_finite() {
                    return Err(RoughnessError::InvalidWidthError { l: p.l, err });
                }
                weight
            }
        };
        xs.push(p.l.ln());
        ys.push(p.w.ln());
        ws.push(weight);
    }
    let n = xs.len();
    if n < 2 {
        return Err(RoughnessError::TooFewSizes {
            found: n,
            needed: 2,
        });
    }
    if xs.iter().all(|&x| x == xs[0]) {
        return Err(RoughnessError::DegenerateSizes { l: points[0].l });
    }

    let line = WeightedLine::fit(&xs, &ys, &ws);
    let (zeta, intercept, chi2) = (line.slope, line.intercept, line.chi2);
    let (s, x_mean, sxx) = (line.weight_sum, line.x_mean, line.sxx);
    let dof = n - 2;
    let chi2_per_dof = (dof > 0).then(|| chi2 / dof as f64);

    // Unscaled covariance matrix of (intercept, ζ) for weights ws.
    let var_zeta = 1.0 / sxx;
    let var_intercept = 1.0 / s + x_mean * x_mean / sxx;
    let cov = -x_mean / sxx;
    let scale = match kind {
        FitKind::Weighted => Some(1.0),
        FitKind::Unweighted => chi2_per_dof,
    };

    Ok(PowerLawFit {
        zeta,
        zeta_err: scale.map(|k| (k * var_zeta).sqrt()),
        intercept,
        intercept_err: scale.map(|k| (k * var_intercept).sqrt()),
        covariance: scale.map(|k| k * cov),
        chi2,
        dof,
        chi2_per_dof,
        kind,
        sizes: points.iter().map(|p| p.l).collect(),
    })
}

/// Weighted least-squares straight line `y ≈ intercept + slope · x`, shared by
/// the size fits here and the local-exponent fits of `local_fit.rs`.
pub(crate) struct WeightedLine {
    pub(crate) slope: f64,
    pub(crate) intercept: f64,
    /// Σ wᵢ (yᵢ − intercept − slope xᵢ)².
    pub(crate) chi2: f64,
    /// Σ wᵢ.
    pub(crate) weight_sum: f64,
    /// Weighted mean of x.
    pub(crate) x_mean: f64,
    /// Σ wᵢ (xᵢ − x̄)².
    pub(crate) sxx: f64,
}

impl WeightedLine {
    /// Fits the line; the caller guarantees at least two distinct `x` and
    /// positive finite weights.
    pub(crate) fn fit(xs: &[f64], ys: &[f64], ws: &[f64]) -> WeightedLine {
        let n = xs.len();
        // Centred weighted sums avoid cancellation.
        let s: f64 = ws.iter().sum();
        let x_mean = xs.iter().zip(ws).map(|(x, w)| w * x).sum::<f64>() / s;
        let y_mean = ys.iter().zip(ws).map(|(y, w)| w * y).sum::<f64>() / s;
        let mut sxx = 0.0;
        let mut sxy = 0.0;
        for i in 0..n {
            let dx = xs[i] - x_mean;
            sxx += ws[i] * dx * dx;
            sxy += ws[i] * dx * (ys[i] - y_mean);
        }
        let slope = sxy / sxx;
        let intercept = y_mean - slope * x_mean;
        let chi2: f64 = (0..n)
            .map(|i| {
                let r = ys[i] - intercept - slope * xs[i];
                ws[i] * r * r
            })
            .sum();
        WeightedLine {
            slope,
            intercept,
            chi2,
            weight_sum: s,
            x_mean,
            sxx,
        }
    }
}
