//! What can go wrong in the analysis.

use thiserror::Error;

/// Why an analysis could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScalingError {
    /// A width, an ensemble or a height map the roughness crate refused (a negative or
    /// non-finite W², an empty ensemble).
    #[error(transparent)]
    Roughness(#[from] roughness::RoughnessError),
    /// A size without samples: every size handed to the analysis has at least one.
    #[error("L = {l} has no samples")]
    NoSamples {
        /// The size.
        l: usize,
    },
    /// Two entries of a disorder's samples for the same size (merge them into one).
    #[error("D = {disorder} has two entries for L = {l}")]
    DuplicateSize {
        /// Disorder exponent.
        disorder: f64,
        /// The size given twice.
        l: usize,
    },
}
