//! Crack-surface roughness for beamfrac: height maps, trace widths `W`, the
//! roughness exponent ζ of `W ~ L^ζ`, and the local measures of one surface
//! (Δh(ℓ), w(ℓ), p(Δh), S(k)) with their local exponents.
//!
//! # Which tool for which job
//!
//! | You have | Use |
//! |---|---|
//! | a CSV/JSON file or text (e.g. a beamfrac `summary.json`) | [`read_height_map`], [`parse_height_map`] ([`parse_csv`], [`parse_json`] to force a format) |
//! | heights in memory, `heights[x][y]` or x-major flat | [`HeightMap::from_nested`], [`HeightMap::new`], [`HeightMap::from_fn`] |
//! | a column-wise occupancy that may have overhangs | [`HeightMap::from_occupancy`] (top-most occupied site per column) |
//! | one surface, want `W_x`, `W_y`, `W` | [`Roughness::of`]; periodic traces (mean removed): [`Roughness::of_traces`] |
//! | one 1-D profile | [`detrended_variance`], [`trace_width`], [`detrend`]; periodic: [`periodic_variance`] |
//! | many samples at one size `L` | [`RoughnessEnsemble`] (all three widths) or [`Ensemble`] (one), then [`Ensemble::size_point`] |
//! | many samples, want to know whether they are as rough along x as along y | [`anisotropy()`] (`W_x/W_y` with its error) |
//! | `W(L)` at several sizes, want ζ | [`fit_power_law`] (weighted when errors are known), [`fit_power_law_weighted`], [`fit_power_law_unweighted`] |
//! | one surface or a set of 1-D profiles, want Δh(ℓ), w(ℓ), kurtosis of p(Δh), S(k) | [`LocalEnsemble::of`] (choose traces with [`Along`], [`Boundary`]), [`LocalEnsemble::of_profiles`], then [`LocalEnsemble::curves`] |
//! | many samples, want the pooled local measures | [`LocalEnsemble::new`] + [`LocalEnsemble::push_map`] per sample |
//! | the local exponent ζ_loc with its error | [`LocalEnsemble::zeta_default`] (documented window, [`FitWindow::default_for`]) or [`LocalEnsemble::zeta`] with your [`FitWindow`]; all three at once, each fitted or with the reason it cannot be: [`LocalEnsemble::zetas`] |
//! | the height differences behind p(Δh(ℓ)) | [`height_differences()`] |
//! | the exact DFT of a real trace | [`dft_power`] |
//!
//! # Definitions
//!
//! A height map `h(x, y)` on an `lx × ly` grid holds one height per column
//! (overhangs removed). For each `y` the *X trace* is `h(·, y)`, for each `x`
//! the *Y trace* is `h(x, ·)`. Each trace has its least-squares straight line
//! subtracted (site index `0..n` as abscissa) and its population variance
//! (divisor `n`) taken. `W_x²` is the mean of that variance over the X
//! traces, `W_y²` over the Y traces, and `W² = (W_x² + W_y²)/2`.
//!
//! Over samples at one size, `W(L) = sqrt(⟨W²⟩)` with standard error
//! `se(⟨W²⟩)/(2W)` (delta method; `None` with a single sample). The exponent ζ
//! is the slope of `ln W` against `ln L`, by weighted least squares with
//! weights `1/σ²`, `σ = se(W)/W`, or unweighted when errors are unknown.
//!
//! # Local roughness (docs/model.md "Local roughness and fracture statistics")
//!
//! Over every trace along X, along Y, or both ([`Along`]; the X trace
//! `h(·, y)` is a CSV column, the Y trace `h(x, ·)` a CSV line, so profiles
//! stored one per line are [`Along::Y`]), open (least-squares line removed;
//! for S(k) the line through the two end points, [`SpectrumDetrend`]) or
//! periodic (mean removed, lags and windows wrap) ([`Boundary`]):
//!
//! * `Δh(ℓ) = √⟨(h(i+ℓ) − h(i))²⟩`, ℓ = 1 … ⌊n/2⌋, and the excess kurtosis
//!   `⟨δ⁴⟩/⟨δ²⟩² − 3` of the same differences (p(Δh) in units of Δh(ℓ));
//! * `w(ℓ) = √⟨variance of a detrended window of ℓ points⟩`, ℓ = 3 … n
//!   (w(n) of open traces is the trace width W);
//! * `S(k_m) = ⟨|Σ_j h̃(j) e^(−2πi jm/n)|²⟩/n`, m = 1 … ⌊n/2⌋, by an exact DFT.
//!
//! Means are over all pairs, windows or traces with that ℓ (k) in all samples,
//! square roots at the end; [`LocalCurves`] states the details (rectangular maps,
//! periodic windows). A self-affine surface has `Δh ∝ ℓ^ζ`, `w ∝ ℓ^ζ`,
//! `S ∝ k^−(1+2ζ)`; [`LocalEnsemble::zeta`] fits ζ over a window of ℓ (for S, ℓ = 2π/k)
//! with weights even in ln ℓ, and gives a delete-one jackknife error over
//! samples (from 8 samples) or over 8 strips of traces per sample (fewer).
//! The strip error sees the scatter between bands of traces of one map, not
//! the randomness they share (for X traces of a map made of Y profiles, every
//! band holds the same profiles): for a verdict use ensembles of samples.
//!
//! # Biases: which estimator to trust where
//!
//! Measured on exact fractional Brownian profiles (Davies–Harte, 100 open
//! profiles of n points per cell; jackknife errors ±0.003–0.013 for Δh and w,
//! ±0.01–0.1 for S) and on periodic Fourier-filtered n × n surfaces (8
//! samples, periodic traces), all with the default windows of
//! [`FitWindow::default_for`] (Δh 1 … n/4, w 8 … n/4, S 2π/k = 8 … n/4).
//! Reproduce with `cargo test -p roughness -- --ignored bias_table --nocapture`.
//!
//! | estimator | H = 0.3, n = 64 / 128 / 256 / 1024 | H = 0.8, same n | verdict |
//! |---|---|---|---|
//! | Δh | 0.289 / 0.308 / 0.302 / 0.297 | 0.802 / 0.809 / 0.808 / 0.791 | no bias beyond the error at any n or H (stationary increments): the estimator to trust; ℓ ≤ n/2 instead of n/4 changes < 0.01 |
//! | w | 0.360 / 0.340 / 0.312 / 0.312 | 0.835 / 0.829 / 0.818 / 0.798 | too high by up to 0.06 at n = 64, 0.01 at 1024 (a window keeps ℓ − 2 of ℓ degrees of freedom); from ℓ = 3 instead of 8 adds 0.02–0.13 |
//! | S, least-squares line removed ([`SpectrumDetrend::LeastSquares`], for comparison) | 0.226 / 0.212 / 0.252 / 0.292 | 0.663 / 0.717 / 0.670 / 0.630 | noisy below n = 256; above ζ = 1/2 it stalls near 0.63 (H = 0.7 gives 0.63 too): the jump of the detrended trace's periodic continuation adds a k⁻² spectrum. Do not use it above 1/2 on open traces |
//! | S, end points removed ([`SpectrumDetrend::EndPoints`], the default) | 0.238 / 0.224 / 0.242 / 0.289 | 0.824 / 0.851 / 0.789 / 0.798 | right at n = 1024 (within 0.011), off by up to 0.1 below n = 256 |
//! | S with modes up to n/2 (window 2 … n/4) | 0.107 / 0.141 / 0.172 / 0.237 | 0.499 / 0.551 / 0.570 / 0.565 | the highest modes feel the lattice (aliasing): keep m ≤ n/8 |
//!
//! Periodic Fourier surfaces (ζ = 0.5 / 0.8, n = 64 / 128 / 256): Δh gives
//! 0.503 / 0.514 / 0.511 and 0.675 / 0.718 / 0.721, w 0.478 / 0.499 / 0.499
//! and 0.640 / 0.698 / 0.706, S 0.630 / 0.525 / 0.514 and 0.763 / 0.819 /
//! 0.802: at ζ = 0.8 the sharp cutoff of the synthesis and the periodicity
//! bend Δh and w down by 0.08–0.12, while S (m ≤ n/8, no leakage on periodic
//! traces) holds; on these periodic traces Δh up to n/2 instead of n/4 loses
//! another 0.02–0.06 (Δh(ℓ) = Δh(n − ℓ) flattens the curve). With L ≤ 32 crack surfaces every estimator is in its
//! small-n regime: compare sizes, not single values.
//!
//! # Example
//!
//! ```
//! use roughness::{fit_power_law, parse_height_map, Ensemble, HeightMap, Roughness};
//!
//! // One surface, read from CSV text: line x holds h(x, 0..ly).
//! let map = parse_height_map("0, 0, 0\n1, 1, 1\n0, 0, 0\n")?;
//! let r = Roughness::of(&map);
//! assert!((r.w_x - (2.0f64 / 9.0).sqrt()).abs() < 1e-12); // X traces are 0,1,0
//! assert_eq!(r.w_y, 0.0); // Y traces are flat
//!
//! // Several sizes, a few samples each: h(x, y) = a L^0.6 (-1)^x.
//! let mut points = Vec::new();
//! for l in [16usize, 32, 64, 128] {
//!     let mut ensemble = Ensemble::new();
//!     for a in [0.9, 1.0, 1.1] {
//!         let amp = a * (l as f64).powf(0.6);
//!         let map = HeightMap::from_fn(l, l, |x, _y| if x % 2 == 0 { amp } else { -amp })?;
//!         ensemble.push(&Roughness::of(&map))?;
//!     }
//!     points.push(ensemble.size_point(l as f64)?);
//! }
//! let fit = fit_power_law(&points, 16.0..=128.0)?;
//! assert!((fit.zeta - 0.6).abs() < 0.01); // zigzag detrending shifts W by O(1/L²)
//! assert!(fit.zeta_err.is_some());
//!
//! // Local roughness of a set of profiles, one per row: a ramp has Δh(ℓ) = ℓ.
//! use roughness::{Boundary, LocalEnsemble, Measure};
//! let ramps: Vec<Vec<f64>> = (0..4).map(|p| (0..64).map(|i| (i + p) as f64).collect()).collect();
//! let local = LocalEnsemble::of_profiles(&ramps, Boundary::Open)?;
//! let curves = local.curves()?;
//! assert_eq!(curves.dh.value[9], 10.0); // Δh(10)
//! let zeta = local.zeta_default(Measure::Dh)?; // ℓ = 1 … 16
//! assert!((zeta.value - 1.0).abs() < 1e-12);
//! assert_eq!((zeta.l_min, zeta.l_max), (1.0, 16.0));
//! # Ok::<(), roughness::RoughnessError>(())
//! ```
//!
//! # Reference
//!
//! B. Skjetne, T. Helle and A. Hansen, "Discrete element modeling of brittle
//! crack roughness in three dimensions", Frontiers in Physics **2**:68 (2014),
//! doi:10.3389/fphy.2014.00068. Eq. 25 defines the roughness `W_x` from the
//! detrended variance of the X traces averaged over traces and samples; the
//! crack surface is self-affine with `W ~ L^ζ` (the paper finds ζ ≃ 0.6).
//! Local measures: docs/model.md "Local roughness and fracture statistics"; the
//! estimators and their biases as in J. Schmittbuhl, J.-P. Vilotte and S. Roux,
//! "Reliability of self-affine measurements", Phys. Rev. E **51**, 131 (1995).
//! The test profiles: R. B. Davies and D. S. Harte, "Tests for Hurst effect",
//! Biometrika **74**, 95 (1987) (circulant embedding of fractional Gaussian noise).

#![warn(missing_docs)]

mod along;
mod anisotropy;
mod curves;
mod dft;
mod ensemble;
mod error;
mod fit;
mod height_differences;
mod height_map;
mod io;
mod local;
mod local_fit;
mod local_sums;
mod trace;
mod width;

pub use along::{Along, Boundary, MIN_TRACE_POINTS, check_traces};
pub use anisotropy::{Anisotropy, anisotropy};
pub use curves::{Curve, LocalCurves, SpectrumCurve};
pub use dft::dft_power;
pub use height_differences::height_differences;
pub use local::{
    LocalEnsemble, LocalOptions, LocalZetas, MIN_SAMPLES_TO_JACKKNIFE_SAMPLES, STRIPS_PER_SAMPLE,
};
pub use local_fit::{FitWindow, MIN_FIT_POINTS, Measure, ZetaFit};
pub use local_sums::SpectrumDetrend;

pub use ensemble::{Ensemble, EnsembleSummary, RoughnessEnsemble, RoughnessSummary};
pub use error::RoughnessError;
pub use fit::{
    FitKind, PowerLawFit, SizePoint, fit_power_law, fit_power_law_unweighted,
    fit_power_law_weighted,
};
pub use height_map::HeightMap;
pub use io::{
    Format, detect_format, parse_csv, parse_height_map, parse_json, read_height_map, to_csv,
};
pub use trace::{
    Line, detrend, detrended_variance, least_squares_line, periodic_variance, trace_width,
};
pub use width::{Roughness, w_x_squared, w_y_squared};
