//! Finite-size scaling of crack roughness: W(L) with its errors, the roughness exponent ζ of
//! `W ~ L^ζ` over windows of sizes, local slopes, the fit with a correction to scaling
//! `W = A·L^ζ·(1 + B/L)`, all with bootstrap errors over samples; beside them the local
//! exponents ζ_loc, the fracture statistics, and the report that gathers them (serialisable,
//! with its Markdown and CSV text).
//!
//! The crate takes plain data and returns plain data: lattice sizes, each sample's widths
//! (W, W_x, W_y as a [`roughness::Roughness`]), its crack surface where the local measures
//! need it, its fracture statistics as numbers. It reads no file and writes nothing: the
//! `cargo xtask report` command loads a campaign's samples, calls it and writes the files;
//! `render::figures` draws the report's figures.
//!
//! # Which tool for which job
//! | job | function | input |
//! | --- | --- | --- |
//! | W(L), its delta-method error and bootstrap resamples of one size | [`size_stats`] | the samples' W² |
//! | bootstrap resamples of W alone, their spread | [`resample_w`], [`std_dev`] | W², a seed ([`size_seed`]) |
//! | local slopes `ln(W_{i+1}/W_i)/ln(L_{i+1}/L_i)` with bootstrap and delta-method errors | [`local_slopes`] | [`SizeStats`] of every size |
//! | ζ over windows dropping the smallest sizes one at a time | [`window_fits`] | [`SizeStats`], the headline [`SizeWindow`] |
//! | `W = A·L^ζ·(1 + B/L)` with its covariance and bootstrap errors | [`correction_report`] ([`correction_fit`] on bare points) | [`SizeStats`], a window |
//! | ζ_loc from Δh(ℓ) and S(k), kurtosis, p(Δh) of one size | [`SizeLocal::of`], [`difference_distributions`] | height maps |
//! | peak force, burst sizes and τ, damage profiles of one size | [`SizeFracture::of`] | [`SampleFracture`]s |
//! | everything above for one disorder | [`disorder_report`] | [`DisorderSamples`] |
//! | the report of several disorders, its text | [`report`], [`report_markdown`], [`report_csv`], [`results_table`] | [`DisorderReport`]s |
//! | model variants over one common window | [`compare`], [`variants_markdown`] | one [`Report`] per model |
//! | crack morphology per (model, D, L): means, standard errors, separations | [`morphology_group`], [`morphology_markdown`] | [`MorphologySample`]s |
//!
//! # Conventions
//! - `W(L) = √⟨W²⟩` over the samples of a size, `W² = (W_x² + W_y²)/2` (paper Eq. 25); the
//!   error of W is the delta-method standard error, the error of ln W is `se(W)/W`.
//! - A size with one sample has no error: fits leave it out while two sizes of the window
//!   have errors ([`fitted`]), and its bootstrap is `None`.
//! - The bootstrap is reproducible: each size is resampled from a generator seeded by the
//!   root seed, the disorder and L alone ([`size_seed`]), so adding a size or a disorder
//!   leaves the others' resamples as they were. A statistic of several sizes evaluated on
//!   resample `b` of each is one bootstrap replicate of it.
//! - The quoted error of a straight-line fit is the larger of its error from the input errors
//!   and that error scaled by √(χ²/dof) ([`quoted_error`]).
//! - Windows of lattice sizes are [`SizeWindow`]s (inclusive); `roughness::FitWindow` is a
//!   window of lags inside one surface.
//!
//! # Example
//! Five samples at each of six sizes, typed in, whose mean W² follows
//! `W = 0.3·L^0.6·(1 − 2/L)`: the local slopes drift down towards 0.6, the straight-line fits
//! over windows follow them, and the fit with the correction recovers ζ = 0.6 and B = −2.
//! ```
//! use scaling::{Settings, SizeWindow, correction_report, local_slopes, size_stats, window_fits};
//!
//! let widths: [(usize, [f64; 5]); 6] = [
//!     (8, [0.7208, 0.8227, 0.7600, 0.8462, 0.7678]),
//!     (10, [1.0032, 0.9268, 1.0319, 0.9363, 0.8790]),
//!     (12, [1.0770, 1.1991, 1.0881, 1.0215, 1.1658]),
//!     (16, [1.4963, 1.3578, 1.2746, 1.4548, 1.3439]),
//!     (20, [1.5966, 1.4989, 1.7107, 1.5804, 1.7596]),
//!     (24, [1.7031, 1.9438, 1.7957, 1.9993, 1.8142]),
//! ];
//! let settings = Settings::default(); // 1000 resamples from a fixed seed
//! let disorder = 2.0; // names the bootstrap streams, nothing else
//! let sizes = widths
//!     .iter()
//!     .map(|(l, w)| {
//!         let w2: Vec<f64> = w.iter().map(|w| w * w).collect();
//!         size_stats(disorder, *l, &w2, &settings)
//!     })
//!     .collect::<Result<Vec<_>, _>>()
//!     .unwrap();
//!
//! // Local slopes between successive sizes, with bootstrap errors.
//! let slopes = local_slopes(&sizes);
//! assert_eq!(slopes.len(), 5);
//! for s in &slopes {
//!     println!("{} → {}: {:.3} ± {:.3}", s.l_lo, s.l_hi, s.zeta, s.err_bootstrap.unwrap());
//!     assert!(s.zeta > 0.6 && s.zeta < 1.0 && s.err_bootstrap.unwrap() > 0.0);
//! }
//! assert!(slopes[0].zeta > slopes[4].zeta); // the drift of a correction to scaling
//!
//! // ζ over windows ending at L = 24, the headline one 10–24.
//! let windows = window_fits(&sizes, SizeWindow { min_l: 10, max_l: 24 });
//! let headline = windows.iter().find(|w| w.headline).unwrap();
//! assert_eq!(headline.sizes, [10, 12, 16, 20, 24]);
//! assert!(headline.zeta_err_bootstrap.unwrap() > 0.0);
//! assert!(windows[0].zeta > headline.zeta); // 8–24 includes the steepest slope
//!
//! // W = A·L^ζ·(1 + B/L) over 8 ≤ L ≤ 24.
//! let correction = correction_report(&sizes, 8, 24);
//! let fit = correction.fit.unwrap();
//! println!("ζ = {:.3} ± {:.3}, B = {:.2}", fit.zeta, fit.zeta_err_bootstrap.unwrap(), fit.b);
//! assert!((fit.zeta - 0.6).abs() < 0.01 && (fit.b + 2.0).abs() < 0.1);
//! assert!(fit.zeta < headline.zeta);
//! ```
//!
//! # Reference
//! B. Skjetne, T. Helle and A. Hansen, "Discrete element modeling of brittle crack roughness
//! in three dimensions", Frontiers in Physics 2:68 (2014): `W ~ L^ζ` with ζ from straight-line
//! fits of ln W against ln L over windows of sizes (Figs. 3–6; W of Eq. 25). The correction to
//! scaling is ours, the standard leading analytic correction (M. E. J. Newman and
//! G. T. Barkema, *Monte Carlo Methods in Statistical Physics*, 1999, §8.3), to see whether
//! the drift of the local slopes extrapolates to the paper's exponents.
#![warn(missing_docs)]

mod aggregate;
mod analysis;
mod bootstrap;
mod correction;
mod csv;
mod error;
mod error_notes;
pub mod format;
mod fracture_stats;
mod input;
mod local;
mod markdown;
mod model;
mod morphology;
mod results_table;
mod rng;
mod robust;
mod slopes;
mod variants;
mod windows;

pub use aggregate::{
    PICTURES_PER_DISORDER, REPORT_FORMAT, disorder_report, fit_rows, quoted_error, report,
};
pub use analysis::{DEFAULT_CORRECTION_MIN_L, Settings, correction_report, size_stats};
pub use bootstrap::{DEFAULT_RESAMPLES, DEFAULT_SEED, resample_w, size_seed, std_dev};
pub use correction::{
    CORRECTION_MAX_ITERATIONS, CorrectionDatum, CorrectionRefusal, CorrectionSolution,
    correction_fit,
};
pub use csv::report_csv;
pub use error::ScalingError;
pub use error_notes::error_notes;
pub use fracture_stats::{
    BurstBin, BurstDistribution, DamagePoint, Exponent, MIN_BIN_COUNT, SizeFracture,
    damage_profile, mean_spread,
};
pub use input::{BreakStatistics, DisorderSamples, Sample, SampleFracture, SizeSamples};
pub use local::{
    DifferenceDistribution, LocalHeadline, MIN_SAMPLES_FOR_ZETA, SizeLocal,
    difference_distributions, local_headline,
};
pub use markdown::report_markdown;
pub use model::{
    BootstrapInfo, CorrectionFit, CorrectionReport, DisorderReport, LocalSlope, PaperValue,
    Reference, Report, SizeRow, SizeStats, SourceRow, SurfacePicture, WindowFit,
};
pub use morphology::{
    MeanError, MorphologyGroup, MorphologySample, morphology_group, morphology_markdown,
};
pub use results_table::{RESULTS_TABLE_HEADER, results_table};
pub use robust::{
    MEDIAN_MIN_SAMPLES, ROBUST_ESTIMATOR, RobustReport, RobustSize, median, robust_report,
};
pub use slopes::{local_slope, local_slopes};
pub use variants::{
    Comparison, ModelReport, VARIANTS_FORMAT, VariantRow, VariantSeries, compare,
    variants_markdown, variants_table,
};
pub use windows::{
    MIN_WINDOW_SIZES, SizeWindow, bootstrap_slope_err, fitted, kind_name, window_fits,
};
