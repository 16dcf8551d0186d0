//! The report's records: what `report.json` holds (serialised as is) and the tables and figures
//! are drawn from.
//!
//! Optional numbers are `null` in the JSON where they cannot be computed (one sample: no
//! error; fewer sizes than parameters: no fit); the reason is in a neighbouring `*_error` or
//! `refused` field.

use roughness::HeightMap;
use serde::{Deserialize, Serialize};

/// Whether a count is zero (left out of the JSON: files written before it existed match).
fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The paper's values (`data/reference/skjetne-2014.json` of the repository).
#[derive(Debug, Clone, Deserialize)]
pub struct Reference {
    /// Citation.
    pub reference: String,
    /// Values per disorder.
    pub disorders: Vec<PaperValue>,
}

/// The paper's ζ at one disorder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PaperValue {
    /// Disorder exponent.
    pub disorder: f64,
    /// Roughness exponent.
    pub zeta: f64,
    /// Its error.
    pub zeta_err: f64,
    /// Sizes fitted.
    pub window: Vec<usize>,
    /// Figure of the paper.
    #[serde(default)]
    pub figure: Option<u32>,
    /// Where in the paper the value is stated.
    #[serde(default)]
    pub source: String,
    /// Remarks.
    #[serde(default)]
    pub note: String,
}

/// One results directory read.
#[derive(Debug, Clone, Serialize)]
pub struct SourceRow {
    /// Directory.
    pub dir: String,
    /// Campaign name.
    pub campaign: String,
    /// Campaign hash.
    pub hash: String,
    /// Valid sample files found.
    pub files: usize,
    /// Files skipped as invalid.
    pub invalid: usize,
    /// Valid files whose run recovered at least one solve after a breakdown of conjugate
    /// gradients (left out of the JSON when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub recovered: usize,
}

/// One size of one disorder.
#[derive(Debug, Clone, Serialize)]
pub struct SizeRow {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Samples found.
    pub samples: usize,
    /// Samples planned by the campaign files.
    pub planned: usize,
    /// `W(L) = √⟨W²⟩`.
    pub w: f64,
    /// Standard error of `w` by the delta method (`null` with one sample).
    pub w_err: Option<f64>,
    /// Bootstrap standard error of `w` (`null` with one sample).
    pub w_err_bootstrap: Option<f64>,
    /// `√⟨W_x²⟩`.
    pub w_x: f64,
    /// `√⟨W_y²⟩`.
    pub w_y: f64,
    /// `W_x/W_y = √(⟨W_x²⟩/⟨W_y²⟩)` (`roughness::anisotropy`; `null` if every `W_y` is 0).
    pub w_x_over_w_y: Option<f64>,
    /// Its standard error (delta method, paired samples; `null` with one sample).
    pub w_x_over_w_y_err: Option<f64>,
    /// Mean number of broken beams.
    pub breaks_mean: f64,
    /// Mean wall time per sample, seconds.
    pub wall_mean_s: f64,
    /// Sum of the samples' CPU times (their wall times where no CPU time is recorded), seconds.
    pub cpu_time_s: f64,
    /// Whether this size entered the ζ fit.
    pub in_fit: bool,
}

impl SizeRow {
    /// This size as a point of the power-law fit (`L`, `W`, delta-method error).
    pub fn point(&self) -> roughness::SizePoint {
        roughness::SizePoint {
            l: self.l as f64,
            w: self.w,
            w_err: self.w_err,
        }
    }
}

/// Local slope between two successive sizes, `ζ_i = ln(W_{i+1}/W_i) / ln(L_{i+1}/L_i)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalSlope {
    /// Smaller size.
    pub l_lo: usize,
    /// Larger size.
    pub l_hi: usize,
    /// The slope.
    pub zeta: f64,
    /// Bootstrap standard deviation (`null` if either size has one sample).
    pub err_bootstrap: Option<f64>,
    /// Delta-method error from se(W) at both sizes (`null` if either has one sample).
    pub err_delta: Option<f64>,
}

/// A straight-line fit of ln W against ln L over one window of sizes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowFit {
    /// Smallest size of the window.
    pub min_l: usize,
    /// Largest size of the window.
    pub max_l: usize,
    /// Sizes fitted.
    pub sizes: Vec<usize>,
    /// Whether this is the headline window (the campaign file's rule).
    pub headline: bool,
    /// Slope.
    pub zeta: f64,
    /// Standard error from the W errors (unscaled covariance).
    pub zeta_err: Option<f64>,
    /// `zeta_err` × √(χ²/dof).
    pub zeta_err_scaled: Option<f64>,
    /// Bootstrap standard deviation of the refitted slope (`null` if a size has one sample).
    pub zeta_err_bootstrap: Option<f64>,
    /// χ².
    pub chi2: f64,
    /// Degrees of freedom (sizes − 2).
    pub dof: usize,
    /// χ²/dof (`null` when dof = 0).
    pub chi2_per_dof: Option<f64>,
    /// `weighted` or `unweighted`.
    pub fit_kind: String,
}

/// The fit with a correction to scaling, `W = A·L^ζ·(1 + B/L)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrectionFit {
    /// Sizes fitted.
    pub sizes: Vec<usize>,
    /// Roughness exponent.
    pub zeta: f64,
    /// Its error from the unscaled covariance `(JᵀWJ)⁻¹`.
    pub zeta_err: f64,
    /// `zeta_err` × √(χ²/dof).
    pub zeta_err_scaled: f64,
    /// Bootstrap standard deviation of ζ (`null` if a resample failed to fit).
    pub zeta_err_bootstrap: Option<f64>,
    /// Correction amplitude B (a length, lattice units).
    pub b: f64,
    /// Its error from the unscaled covariance.
    pub b_err: f64,
    /// `b_err` × √(χ²/dof).
    pub b_err_scaled: f64,
    /// Bootstrap standard deviation of B (`null` as for ζ).
    pub b_err_bootstrap: Option<f64>,
    /// Prefactor A.
    pub a: f64,
    /// χ².
    pub chi2: f64,
    /// Degrees of freedom (sizes − 3).
    pub dof: usize,
    /// χ²/dof.
    pub chi2_per_dof: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Bootstrap resamples whose fit failed (none counted in the bootstrap errors).
    pub bootstrap_failed: usize,
}

impl CorrectionFit {
    /// `W = A·L^ζ·(1 + B/L)` at `l`.
    pub fn predict(&self, l: f64) -> f64 {
        self.a * l.powf(self.zeta) * (1.0 + self.b / l)
    }
}

/// The correction-to-scaling fit of one disorder, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrectionReport {
    /// Smallest size of its window (`--correction-min-l`).
    pub min_l: usize,
    /// Largest size (the headline window's).
    pub max_l: usize,
    /// Sizes in the window left out because they have no error (one sample).
    pub left_out: Vec<usize>,
    /// The fit (`null` if refused).
    pub fit: Option<CorrectionFit>,
    /// Why there is no fit.
    pub refused: Option<String>,
}

/// One disorder.
#[derive(Debug, Clone, Serialize)]
pub struct DisorderReport {
    /// Disorder exponent.
    pub disorder: f64,
    /// Roughness exponent (`null` if the fit was impossible, see `fit_error`).
    pub zeta: Option<f64>,
    /// Its standard error (from the input errors).
    pub zeta_err: Option<f64>,
    /// Error rescaled by √(χ²/dof).
    pub zeta_err_scaled: Option<f64>,
    /// The error quoted in the tables and plots: `zeta_err` scaled up by √(χ²/dof) when
    /// χ²/dof > 1 (the points scatter more than their errors say), never scaled down.
    pub zeta_err_quoted: Option<f64>,
    /// Bootstrap standard deviation of the headline ζ.
    pub zeta_err_bootstrap: Option<f64>,
    /// χ² per degree of freedom.
    pub chi2_per_dof: Option<f64>,
    /// Intercept of ln W = intercept + ζ ln L.
    pub intercept: Option<f64>,
    /// `weighted` or `unweighted`.
    pub fit_kind: Option<String>,
    /// Why there is no ζ.
    pub fit_error: Option<String>,
    /// The fit window rule from the campaign file.
    pub fit_rule: String,
    /// Smallest size of the window rule.
    pub fit_min_l: usize,
    /// Largest size of the window rule.
    pub fit_max_l: usize,
    /// Sizes fitted.
    pub window: Vec<usize>,
    /// The paper's value, if it has this disorder.
    pub paper: Option<PaperValue>,
    /// Samples at this disorder.
    pub samples: usize,
    /// CPU time at this disorder, seconds.
    pub cpu_time_s: f64,
    /// Per size.
    pub sizes: Vec<SizeRow>,
    /// Between successive sizes.
    pub local_slopes: Vec<LocalSlope>,
    /// ζ over windows `[min_l, fit_max_l]`, the smallest sizes dropped one at a time.
    pub windows: Vec<WindowFit>,
    /// `W = A·L^ζ·(1 + B/L)`.
    pub correction: CorrectionReport,
    /// The robust estimator (median of W) and its ζ beside this one's.
    pub robust: crate::robust::RobustReport,
    /// Local roughness per size (Δh, kurtosis, S, ζ_loc; [`crate::SizeLocal`]).
    pub local: Vec<crate::local::SizeLocal>,
    /// ζ_loc of the disorder: the largest size with enough samples ([`crate::local_headline`]).
    pub zeta_local: Option<crate::local::LocalHeadline>,
    /// Fracture statistics per size (peak force, bursts, damage; [`crate::SizeFracture`]).
    pub fracture: Vec<crate::fracture_stats::SizeFracture>,
    /// p(Δh(ℓ)) of the largest size at a few lags ([`crate::difference_distributions`]).
    pub difference_distributions: Vec<crate::local::DifferenceDistribution>,
    /// Crack-surface pictures of a few samples of the largest size.
    pub pictures: Vec<SurfacePicture>,
}

/// One crack-surface picture in the report (`beamfrac render`'s picture of a sample).
#[derive(Debug, Clone, Serialize)]
pub struct SurfacePicture {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Sample index.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// File name in the report directory.
    pub file: String,
    /// The crack surface.
    #[serde(skip)]
    pub heights: HeightMap,
}

/// How the bootstrap was drawn.
#[derive(Debug, Clone, Serialize)]
pub struct BootstrapInfo {
    /// Resamples per size.
    pub resamples: usize,
    /// Root seed.
    pub seed: u64,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Format tag.
    pub format: String,
    /// Program version.
    pub version: String,
    /// Reference compared with.
    pub reference: String,
    /// Directories read.
    pub sources: Vec<SourceRow>,
    /// Distinct samples.
    pub samples: usize,
    /// Duplicate sample files merged.
    pub duplicates: usize,
    /// Total CPU time (sum of the samples' CPU times, or wall times where none is recorded), seconds.
    pub cpu_time_s: f64,
    /// Bootstrap settings.
    pub bootstrap: BootstrapInfo,
    /// How every error is computed (the report's "Errors" section, as text).
    pub errors: Vec<String>,
    /// Per disorder.
    pub disorders: Vec<DisorderReport>,
}

/// The per-size input of the finite-size analysis (not serialised).
#[derive(Debug, Clone, PartialEq)]
pub struct SizeStats {
    /// Lattice size.
    pub l: usize,
    /// `W(L)`.
    pub w: f64,
    /// Delta-method error of `w`.
    pub w_err: Option<f64>,
    /// Bootstrap values of `w` (`None` with one sample).
    pub boot: Option<Vec<f64>>,
}
