//! Errors of the beam-fem crate.

/// What can go wrong building or using the stiffness operators.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FemError {
    /// A beam constant is not a finite positive number.
    #[error("beam parameter {name} = {value} must be finite and positive")]
    BadParameter {
        /// Which constant.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The beam slot holds no beam, or the beam is already broken.
    #[error(transparent)]
    Lattice(#[from] lattice::LatticeError),
    /// A vector had the wrong length.
    #[error("vector of length {found} where {expected} was expected")]
    DimensionMismatch {
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
}
