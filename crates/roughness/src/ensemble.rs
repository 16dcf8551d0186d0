//! Averages over samples at one system size: `W(L) = sqrt(⟨W²⟩)` with its
//! standard error.
//!
//! The squared widths of the samples are averaged (not the widths):
//! `W(L) = sqrt(mean over samples of W²)` (paper Eq. 25). Its standard error
//! follows from the delta method, `se(W) = se(⟨W²⟩) / (2 W)`, where
//! `se(⟨W²⟩) = s / sqrt(n)` with `s` the sample standard deviation (divisor
//! `n − 1`). With fewer than two samples the error is undefined and reported
//! as `None`.
//!
//! Accumulation uses Welford's update, so very many samples with a large
//! common value lose no precision; ensembles can be merged.

use serde::{Deserialize, Serialize};

use crate::error::RoughnessError;
use crate::fit::SizePoint;
use crate::width::Roughness;

/// Running statistics of squared widths `W²` over samples.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ensemble {
    count: usize,
    mean: f64,
    /// Sum of squared deviations from the running mean.
    m2: f64,
}

/// Serialisable snapshot of an [`Ensemble`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    /// Number of samples.
    pub count: usize,
    /// Mean of `W²` over samples.
    pub mean_w2: f64,
    /// Standard error of `mean_w2` (`None` with one sample).
    pub mean_w2_err: Option<f64>,
    /// `W = sqrt(mean_w2)`.
    pub w: f64,
    /// Standard error of `w` (`None` with one sample).
    pub w_err: Option<f64>,
}

impl Ensemble {
    /// An empty ensemble.
    pub fn new() -> Self {
        Self::default()
    }

    /// An ensemble of the given `W²` samples.
    ///
    /// # Errors
    /// [`RoughnessError::InvalidSample`] for a negative or non-finite value.
    pub fn from_w2<I: IntoIterator<Item = f64>>(samples: I) -> Result<Self, RoughnessError> {
        let mut e = Self::new();
        for w2 in samples {
            e.push_w2(w2)?;
        }
        Ok(e)
    }

    /// Adds one sample's squared width `W²`.
    ///
    /// # Errors
    /// [`RoughnessError::InvalidSample`] for a negative or non-finite value
    /// (the ensemble is left unchanged).
    pub fn push_w2(&mut self, w2: f64) -> Result<(), RoughnessError> {
        if !w2.is_finite() || w2 < 0.0 {
            return Err(RoughnessError::InvalidSample { value: w2 });
        }
        self.count += 1;
        let delta = w2 - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (w2 - self.mean);
        Ok(())
    }

    /// Adds one sample's combined width: pushes `r.w_squared()`.
    ///
    /// Use [`RoughnessEnsemble`] to track `W_x`, `W_y` and `W` together.
    ///
    /// # Errors
    /// As [`Ensemble::push_w2`].
    pub fn push(&mut self, r: &Roughness) -> Result<(), RoughnessError> {
        self.push_w2(r.w_squared())
    }

    /// Adds all samples of another ensemble (Chan et al.'s pairwise update).
    pub fn merge(&mut self, other: &Ensemble) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let (na, nb) = (self.count as f64, other.count as f64);
        let n = na + nb;
        let delta = other.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += other.m2 + delta * delta * na * nb / n;
        self.count += other.count;
    }

    /// Number of samples.
    pub fn count(&self) -> usize {
        self.count
    }

    /// `true` if no sample has been pushed.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Mean of `W²`, or `None` if empty.
    pub fn mean_w2(&self) -> Option<f64> {
        (self.count > 0).then_some(self.mean)
    }

    /// Sample standard deviation of `W²` (divisor `n − 1`), or `None` with
    /// fewer than two samples.
    pub fn w2_std(&self) -> Option<f64> {
        (self.count > 1).then(|| (self.m2.max(0.0) / (self.count - 1) as f64).sqrt())
    }

    /// Standard error of the mean of `W²`, `s / sqrt(n)`, or `None` with
    /// fewer than two samples.
    pub fn mean_w2_err(&self) -> Option<f64> {
        self.w2_std().map(|s| s / (self.count as f64).sqrt())
    }

    /// `W(L) = sqrt(⟨W²⟩)`, or `None` if empty.
    pub fn w(&self) -> Option<f64> {
        self.mean_w2().map(f64::sqrt)
    }

    /// Standard error of [`Ensemble::w`] by the delta method,
    /// `se(⟨W²⟩) / (2 W)`; `None` with fewer than two samples.
    ///
    /// If every sample is identical the error is `Some(0.0)` (also when all
    /// are zero, where the formula would read 0/0).
    pub fn w_err(&self) -> Option<f64> {
        let se = self.mean_w2_err()?;
        if se == 0.0 {
            return Some(0.0);
        }
        // se > 0 implies some sample > 0, hence mean > 0.
        Some(se / (2.0 * self.mean.sqrt()))
    }

    /// Snapshot of the statistics, or `None` if empty.
    pub fn summary(&self) -> Option<EnsembleSummary> {
        Some(EnsembleSummary {
            count: self.count,
            mean_w2: self.mean_w2()?,
            mean_w2_err: self.mean_w2_err(),
            w: self.w()?,
            w_err: self.w_err(),
        })
    }

    /// The point `(L, W(L), se(W))` for a scaling fit.
    ///
    /// # Errors
    /// [`RoughnessError::EmptyEnsemble`] if there are no samples.
    pub fn size_point(&self, l: f64) -> Result<SizePoint, RoughnessError> {
        Ok(SizePoint {
            l,
            w: self.w().ok_or(RoughnessError::EmptyEnsemble)?,
            w_err: self.w_err(),
        })
    }
}

/// Ensembles of `W_x²`, `W_y²` and `W²` accumulated together.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoughnessEnsemble {
    x: Ensemble,
    y: Ensemble,
    combined: Ensemble,
}

/// Serialisable snapshot of a [`RoughnessEnsemble`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoughnessSummary {
    /// Number of samples.
    pub count: usize,
    /// Statistics of `W_x²` / `W_x`.
    pub w_x: EnsembleSummary,
    /// Statistics of `W_y²` / `W_y`.
    pub w_y: EnsembleSummary,
    /// Statistics of `W²` / `W`.
    pub w: EnsembleSummary,
}

impl RoughnessEnsemble {
    /// An empty ensemble.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one sample.
    ///
    /// # Errors
    /// [`RoughnessError::InvalidSample`] if any of the squared widths is
    /// negative or non-finite; then nothing is added.
    pub fn push(&mut self, r: &Roughness) -> Result<(), RoughnessError> {
        let (x2, y2, w2) = (r.w_x_squared(), r.w_y_squared(), r.w_squared());
        for v in [x2, y2, w2] {
            if !v.is_finite() || v < 0.0 {
                return Err(RoughnessError::InvalidSample { value: v });
            }
        }
        self.x.push_w2(x2)?;
        self.y.push_w2(y2)?;
        self.combined.push_w2(w2)?;
        Ok(())
    }

    /// Adds all samples of another ensemble.
    pub fn merge(&mut self, other: &RoughnessEnsemble) {
        self.x.merge(&other.x);
        self.y.merge(&other.y);
        self.combined.merge(&other.combined);
    }

    /// Number of samples.
    pub fn count(&self) -> usize {
        self.combined.count()
    }

    /// `true` if no sample has been pushed.
    pub fn is_empty(&self) -> bool {
        self.combined.is_empty()
    }

    /// The ensemble of `W_x²` (paper Eq. 25).
    pub fn x(&self) -> &Ensemble {
        &self.x
    }

    /// The ensemble of `W_y²`.
    pub fn y(&self) -> &Ensemble {
        &self.y
    }

    /// The ensemble of `W² = (W_x² + W_y²) / 2`.
    pub fn combined(&self) -> &Ensemble {
        &self.combined
    }

    /// Snapshot of all three, or `None` if empty.
    pub fn summary(&self) -> Option<RoughnessSummary> {
        Some(RoughnessSummary {
            count: self.count(),
            w_x: self.x.summary()?,
            w_y: self.y.summary()?,
            w: self.combined.summary()?,
        })
    }
}
