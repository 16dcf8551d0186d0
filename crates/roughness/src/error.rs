//! The crate's error type.
//!
//! Every fallible operation returns [`RoughnessError`]; nothing in this crate
//! panics on bad user input (malformed files, ragged or non-finite data,
//! empty ensembles, degenerate fit windows). The only panics are documented
//! index-out-of-bounds accesses such as [`HeightMap::get`](crate::HeightMap::get).

use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong when building height maps, reading them,
/// accumulating ensembles or fitting scaling exponents.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RoughnessError {
    /// A height map needs at least one site along each direction.
    #[error("height map has no sites (lx = {lx}, ly = {ly}); both dimensions must be at least 1")]
    EmptyMap {
        /// Requested extent along x.
        lx: usize,
        /// Requested extent along y.
        ly: usize,
    },

    /// `lx * ly` does not fit in `usize`.
    #[error("height map dimensions {lx} x {ly} are too large")]
    TooLarge {
        /// Requested extent along x.
        lx: usize,
        /// Requested extent along y.
        ly: usize,
    },

    /// The flat value vector does not have `lx * ly` entries.
    #[error("height map of {lx} x {ly} sites needs {expected} values, got {got}")]
    LengthMismatch {
        /// Extent along x.
        lx: usize,
        /// Extent along y.
        ly: usize,
        /// `lx * ly`.
        expected: usize,
        /// Number of values supplied.
        got: usize,
    },

    /// Nested `heights[x][y]` data whose inner vectors differ in length.
    #[error("ragged height map: heights[{x}] has {got} values but heights[0] has {expected}")]
    Ragged {
        /// Outer (x) index of the offending row.
        x: usize,
        /// Length of `heights[0]`.
        expected: usize,
        /// Length of `heights[x]`.
        got: usize,
    },

    /// A height is NaN or infinite.
    #[error("height at (x = {x}, y = {y}) is not finite ({value})")]
    NonFiniteHeight {
        /// x index.
        x: usize,
        /// y index.
        y: usize,
        /// The offending value.
        value: f64,
    },

    /// An occupancy grid with no sites at all (some dimension is zero).
    #[error("occupancy grid {lx} x {ly} x {lz} has no sites; all dimensions must be at least 1")]
    EmptyGrid {
        /// Extent along x.
        lx: usize,
        /// Extent along y.
        ly: usize,
        /// Extent along z.
        lz: usize,
    },

    /// A column of an occupancy grid has no occupied site, so it has no height.
    #[error("column (x = {x}, y = {y}) has no occupied site, so it has no height")]
    EmptyColumn {
        /// x index of the column.
        x: usize,
        /// y index of the column.
        y: usize,
    },

    /// Malformed CSV height-map text.
    #[error("CSV line {line}: {message}")]
    Csv {
        /// 1-based line number in the input text.
        line: usize,
        /// What is wrong.
        message: String,
    },

    /// Malformed JSON height-map text.
    #[error("JSON height map: {message}")]
    Json {
        /// What is wrong.
        message: String,
    },

    /// The input contains no height data (empty, blank or comments only).
    #[error("no height data found in the input")]
    NoData,

    /// A height-map file could not be read.
    #[error("cannot read height map file {}: {message}", .path.display())]
    Io {
        /// The file that was being read.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },

    /// A squared width pushed into an ensemble is negative, NaN or infinite.
    #[error("squared width W² must be finite and non-negative, got {value}")]
    InvalidSample {
        /// The offending value.
        value: f64,
    },

    /// An ensemble with no samples was asked for a mean.
    #[error("ensemble has no samples")]
    EmptyEnsemble,

    /// A system size `L` that is NaN, infinite or not positive.
    #[error("size point {index} has L = {l}; L must be finite and positive")]
    InvalidSize {
        /// Index of the point in the input slice.
        index: usize,
        /// The offending size.
        l: f64,
    },

    /// A width that cannot be log-transformed.
    #[error("W = {w} at L = {l}; a log-log fit needs finite W > 0")]
    NonPositiveWidth {
        /// System size of the point.
        l: f64,
        /// The offending width.
        w: f64,
    },

    /// A width error that cannot be turned into a weight.
    #[error("error of W at L = {l} is {err}; a weighted fit needs finite errors > 0")]
    InvalidWidthError {
        /// System size of the point.
        l: f64,
        /// The offending error.
        err: f64,
    },

    /// A weighted fit was requested but a point in the window has no error.
    #[error(
        "no error of W at L = {l}; a weighted fit needs an error for every size in the window \
         (use fit_power_law_unweighted instead)"
    )]
    MissingWidthError {
        /// System size of the point without error.
        l: f64,
    },

    /// The fit window is empty or has a NaN bound.
    #[error("invalid fit window: {message}")]
    InvalidWindow {
        /// What is wrong.
        message: String,
    },

    /// Too few points inside the fit window.
    #[error("only {found} size(s) in the fit window; need at least {needed}")]
    TooFewSizes {
        /// Points found in the window.
        found: usize,
        /// Points needed.
        needed: usize,
    },

    /// All points in the fit window have the same `L`, so the slope is undefined.
    #[error("all sizes in the fit window are equal (L = {l}); the slope is undefined")]
    DegenerateSizes {
        /// The common size.
        l: f64,
    },

    /// Traces too short to have a width: W of them is zero by construction.
    #[error(
        "the traces along {along} have {len} point(s): {boundary} traces of fewer than {needed} \
         points have zero width whatever their heights, so W is not defined"
    )]
    DegenerateTraces {
        /// The direction (`x` or `y`).
        along: &'static str,
        /// Points per trace.
        len: usize,
        /// `open` or `periodic`.
        boundary: &'static str,
        /// The fewest points with a width ([`Boundary::min_width_points`](crate::Boundary::min_width_points)).
        needed: usize,
    },

    /// A trace of a local measure is too short.
    #[error(
        "traces along {along} have {len} points; local roughness needs at least {needed} \
         along every direction used"
    )]
    TraceTooShort {
        /// The direction (`x` or `y`).
        along: &'static str,
        /// Points per trace.
        len: usize,
        /// The minimum.
        needed: usize,
    },

    /// A lag outside `1 … ⌊n/2⌋`.
    #[error("lag {l} is outside 1 … n/2 for the {len}-point traces along {along}")]
    InvalidLag {
        /// The lag asked for.
        l: usize,
        /// The direction (`x` or `y`).
        along: &'static str,
        /// Points per trace.
        len: usize,
    },

    /// Too few lags inside a local fit window.
    #[error(
        "only {found} lag(s) of {measure} between {l_min} and {l_max}; a ζ fit needs at least \
         {needed} (the traces are too short for this window)"
    )]
    TooFewLags {
        /// The measure (`dh`, `w_local`, `spectrum`).
        measure: &'static str,
        /// Window start.
        l_min: f64,
        /// Window end.
        l_max: f64,
        /// Lags found in the window.
        found: usize,
        /// Lags needed.
        needed: usize,
    },

    /// A local measure that cannot be log-transformed (flat traces).
    #[error("{measure} is {value} at lag {l}; a log-log fit needs values > 0 (flat traces?)")]
    NonPositiveLocal {
        /// The measure (`dh`, `w_local`, `spectrum`).
        measure: &'static str,
        /// The lag (2π/k for the spectrum).
        l: f64,
        /// The offending value.
        value: f64,
    },
}
