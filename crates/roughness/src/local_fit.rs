//! Local roughness exponents: ζ from Δh(ℓ), w(ℓ) or S(k) over a window of ℓ,
//! with a jackknife error.
//!
//! How the fit is weighted and where its error comes from: stated on [`ZetaFit`].

use serde::{Deserialize, Serialize};

use crate::curves::LocalCurves;
use crate::error::RoughnessError;
use crate::fit::WeightedLine;

/// A local measure ζ can be fitted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The height-difference correlation Δh(ℓ).
    Dh,
    /// The local width w(ℓ).
    WLocal,
    /// The power spectrum S(k), with ℓ = 2π/k.
    Spectrum,
}

impl Measure {
    /// The three measures.
    pub const ALL: [Measure; 3] = [Measure::Dh, Measure::WLocal, Measure::Spectrum];

    /// The name used in messages and JSON: `dh`, `w_local`, `spectrum`.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Dh => "dh",
            Measure::WLocal => "w_local",
            Measure::Spectrum => "spectrum",
        }
    }
}

/// A closed window `l_min ≤ ℓ ≤ l_max` of lags (for the spectrum, of 2π/k).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitWindow {
    /// Smallest lag.
    pub l_min: f64,
    /// Largest lag.
    pub l_max: f64,
}

impl FitWindow {
    /// The window `l_min ≤ ℓ ≤ l_max`.
    pub fn new(l_min: f64, l_max: f64) -> FitWindow {
        FitWindow { l_min, l_max }
    }

    /// The default window for traces of `n` points (the shortest trace of
    /// the ensemble), chosen from the biases in the crate docs ("Biases"):
    ///
    /// | measure | window (n ≥ 64) | shorter traces | why |
    /// |---|---|---|---|
    /// | Δh | 1 ≤ ℓ ≤ ⌊n/4⌋ | ℓ ≤ max(⌊n/4⌋, 3) | no bias at any ℓ for stationary increments; periodic traces flatten towards n/2 (Δh(ℓ) = Δh(n−ℓ)) and pairs thin out |
    /// | w | 8 ≤ ℓ ≤ ⌊n/4⌋ | from ℓ = clamp(⌊n/8⌋, 4, 8) to max(⌊n/4⌋, that + 2) | small windows overstate ζ (a detrended window of ℓ points keeps ℓ − 2 degrees of freedom); windows near n are few and pinned by the trace's own detrending |
    /// | S | min(8, n/6) ≤ 2π/k ≤ ⌊n/4⌋ | as written | m = n/ℓ from 4 to n/8: the lowest modes feel the line removal, modes above n/8 the lattice (aliasing of the sampled profile) |
    ///
    /// Every default holds at least [`MIN_FIT_POINTS`] lags from n = 12 (Δh
    /// and w from n = 6) on; shorter traces are too small for a default fit.
    pub fn default_for(measure: Measure, n: usize) -> FitWindow {
        let quarter = (n / 4) as f64;
        match measure {
            Measure::Dh => FitWindow::new(1.0, quarter.max(3.0)),
            Measure::WLocal => {
                let start = (n / 8).clamp(4, 8) as f64;
                FitWindow::new(start, quarter.max(start + 2.0))
            }
            Measure::Spectrum => FitWindow::new((n as f64 / 6.0).min(8.0), quarter),
        }
    }
}

/// A fitted local exponent.
///
/// * The fit: weighted least squares of `ln value` against `ln ℓ` over the
///   lags inside the window (for the spectrum `ℓ = 2π/k = n/m`). Lags are
///   evenly spaced in ℓ, so each point is weighted by the stretch of `ln ℓ`
///   it stands for (trapezoid weights: half the log-distance to each
///   neighbour in the window): the fit minimises `∫ residual² d ln ℓ` and
///   every decade counts the same, not the many large lags.
///   Δh and w give ζ = slope; S ∝ k^−(1+2ζ) = ℓ^(1+2ζ) gives ζ = (slope − 1)/2.
/// * The error: delete-one jackknife over units of the ensemble (whole samples
///   from [`MIN_SAMPLES_TO_JACKKNIFE_SAMPLES`](crate::MIN_SAMPLES_TO_JACKKNIFE_SAMPLES) samples
///   on, else [`STRIPS_PER_SAMPLE`](crate::STRIPS_PER_SAMPLE) strips of traces per sample):
///   `σ² = (G − 1)/G Σ_u (ζ_(−u) − ζ̄)²`, each ζ_(−u) refitted on the measures
///   pooled without unit `u`. Points of one curve are strongly correlated (the
///   same traces make every lag), so a least-squares error from the scatter
///   about the line would mean nothing; the jackknife sees the
///   sample-to-sample fluctuation of the whole curve. It is the statistical
///   error only: the bias of a window (crate docs, "Biases") comes on top.
///   `None` with a single unit (one trace).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ZetaFit {
    /// ζ.
    pub value: f64,
    /// Jackknife standard error of ζ (`None` with a single unit).
    pub error: Option<f64>,
    /// Smallest lag that entered the fit (ℓ = 2π/k for the spectrum).
    pub l_min: f64,
    /// Largest lag that entered the fit.
    pub l_max: f64,
    /// Number of lags in the fit.
    #[serde(skip)]
    pub points: usize,
}

/// The fewest lags a local fit uses.
pub const MIN_FIT_POINTS: usize = 3;

/// `(ℓ, value)` of one measure, ℓ increasing.
fn points(curves: &LocalCurves, measure: Measure) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = match measure {
        Measure::Dh => curves
            .dh
            .l
            .iter()
            .copied()
            .zip(curves.dh.value.iter().copied())
            .collect(),
        Measure::WLocal => curves
            .w_local
            .l
            .iter()
            .copied()
            .zip(curves.w_local.value.iter().copied())
            .collect(),
        Measure::Spectrum => curves
            .spectrum
            .k
            .iter()
            .map(|k| 2.0 * std::f64::consts::PI / k)
            .zip(curves.spectrum.value.iter().copied())
            .rev()
            .collect(),
    };
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p
}

/// ζ of one set of curves over the window: `(ζ, l_min, l_max, points)`.
fn fit_one(
    curves: &LocalCurves,
    measure: Measure,
    window: FitWindow,
) -> Result<(f64, f64, f64, usize), RoughnessError> {
    let FitWindow { l_min, l_max } = window;
    if !(l_min.is_finite() && l_max.is_finite() && l_min > 0.0 && l_min <= l_max) {
        return Err(RoughnessError::InvalidWindow {
            message: format!(
                "lag window {l_min} to {l_max}: the bounds must be finite, positive and in order"
            ),
        });
    }
    // ℓ = n/m of the spectrum is a quotient: allow its last-bit rounding at the bounds.
    let (lo, hi) = (l_min * (1.0 - 1e-12), l_max * (1.0 + 1e-12));
    let selected: Vec<(f64, f64)> = points(curves, measure)
        .into_iter()
        .filter(|&(l, _)| l >= lo && l <= hi)
        .collect();
    if selected.len() < MIN_FIT_POINTS {
        return Err(RoughnessError::TooFewLags {
            measure: measure.name(),
            l_min,
            l_max,
            found: selected.len(),
            needed: MIN_FIT_POINTS,
        });
    }
    if let Some(&(l, value)) = selected.iter().find(|p| !(p.1 > 0.0 && p.1.is_finite())) {
        return Err(RoughnessError::NonPositiveLocal {
            measure: measure.name(),
            l,
            value,
        });
    }
    let xs: Vec<f64> = selected.iter().map(|p| p.0.ln()).collect();
    let ys: Vec<f64> = selected.iter().map(|p| p.1.ln()).collect();
    let last = xs.len() - 1;
    let ws: Vec<f64> = (0..=last)
        .map(|i| 0.5 * (xs[(i + 1).min(last)] - xs[i.saturating_sub(1)]))
        .collect();
    let slope = WeightedLine::fit(&xs, &ys, &ws).slope;
    let zeta = match measure {
        Measure::Dh | Measure::WLocal => slope,
        Measure::Spectrum => 0.5 * (slope - 1.0),
    };
    Ok((zeta, selected[0].0, selected[last].0, selected.len()))
}

/// ζ of the pooled curves with the jackknife error from the leave-one-out curves.
pub(crate) fn fit_zeta(
    total: &LocalCurves,
    leave_one_out: &[LocalCurves],
    measure: Measure,
    window: FitWindow,
) -> Result<ZetaFit, RoughnessError> {
    let (value, l_min, l_max, points) = fit_one(total, measure, window)?;
    let g = leave_one_out.len();
    let error = if g < 2 {
        None
    } else {
        let estimates: Option<Vec<f64>> = leave_one_out
            .iter()
            .map(|c| fit_one(c, measure, window).ok().map(|f| f.0))
            .collect();
        estimates.map(|e| {
            let mean = e.iter().sum::<f64>() / g as f64;
            let ss: f64 = e.iter().map(|z| (z - mean) * (z - mean)).sum();
            ((g - 1) as f64 / g as f64 * ss).sqrt()
        })
    };
    Ok(ZetaFit {
        value,
        error,
        l_min,
        l_max,
        points,
    })
}
