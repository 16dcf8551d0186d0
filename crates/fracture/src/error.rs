//! Errors of the fracture crate.

/// What can stop a fracture run or its set-up.
#[derive(Debug, thiserror::Error)]
pub enum FractureError {
    /// The disorder exponent is NaN or infinite.
    #[error("disorder D = {0} must be a finite number")]
    BadDisorder(f64),
    /// A thresholds file or set does not fit the lattice.
    #[error("invalid thresholds: {0}")]
    BadThresholds(String),
    /// A lattice index or size problem.
    #[error(transparent)]
    Lattice(#[from] lattice::LatticeError),
    /// An operator could not be built or updated.
    #[error(transparent)]
    Fem(#[from] beam_fem::FemError),
    /// The linear solve failed (no convergence, NaN, breakdown, not positive definite).
    #[error("equilibrium solve failed at break {step}: {source}")]
    Solver {
        /// Break number about to be decided (from 1).
        step: usize,
        /// The solver's error.
        source: solver::SolverError,
    },
    /// Non-finite beam loads or force.
    #[error("non-finite load or force at break {0}")]
    NonFinite(usize),
    /// The planes are still joined but no beam carries load.
    #[error("no loaded beam is left at break {0}, yet the planes are still joined")]
    NoLoadedBeam(usize),
    /// The crack surface could not be measured.
    #[error(transparent)]
    Roughness(#[from] roughness::RoughnessError),
    /// Invalid run settings.
    #[error("invalid settings: {0}")]
    BadSettings(String),
}
