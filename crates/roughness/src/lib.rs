//! Crack-surface roughness for beamfrac: height maps, trace widths `W`, and
//! the roughness exponent ζ of `W ~ L^ζ`.
//!
//! # Which tool for which job
//!
//! | You have | Use |
//! |---|---|
//! | a CSV/JSON file or text (e.g. a beamfrac `summary.json`) | [`read_height_map`], [`parse_height_map`] ([`parse_csv`], [`parse_json`] to force a format) |
//! | heights in memory, `heights[x][y]` or x-major flat | [`HeightMap::from_nested`], [`HeightMap::new`], [`HeightMap::from_fn`] |
//! | a column-wise occupancy that may have overhangs | [`HeightMap::from_occupancy`] (top-most occupied site per column) |
//! | one surface, want `W_x`, `W_y`, `W` | [`Roughness::of`] |
//! | one 1-D profile | [`detrended_variance`], [`trace_width`], [`detrend`] |
//! | many samples at one size `L` | [`RoughnessEnsemble`] (all three widths) or [`Ensemble`] (one), then [`Ensemble::size_point`] |
//! | `W(L)` at several sizes, want ζ | [`fit_power_law`] (weighted when errors are known), [`fit_power_law_weighted`], [`fit_power_law_unweighted`] |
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

#![warn(missing_docs)]

pub mod along;
pub mod dft;
pub mod ensemble;
pub mod error;
pub mod fit;
pub mod height_differences;
pub mod height_map;
pub mod io;
pub mod local;
pub mod local_fit;
pub mod local_sums;
pub mod trace;
pub mod width;

pub use along::{Along, Boundary, MIN_TRACE_POINTS, check_traces};
pub use dft::dft_power;
pub use height_differences::height_differences;
pub use local::{
    Curve, LocalCurves, LocalEnsemble, LocalOptions, MIN_SAMPLES_TO_JACKKNIFE_SAMPLES,
    STRIPS_PER_SAMPLE, SpectrumCurve,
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
pub use trace::{Line, detrend, detrended_variance, least_squares_line, trace_width};
pub use width::{Roughness, w_x_squared, w_y_squared};
