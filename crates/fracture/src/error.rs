//! Errors of the fracture crate.

/// What can stop a fracture run or its set-up.
#[derive(Debug, thiserror::Error)]
pub enum FractureError {
    /// The disorder exponent is NaN or infinite.
    #[error("disorder D = {0} must be a finite number")]
    BadDisorder(f64),
    /// `r^D` of some beam is zero or infinite in double precision: `|D|` is too large
    /// (every draw is finite and positive for `|D| ≤ 19`).
    #[error(
        "disorder D = {disorder} is too strong for double precision: {name} of beam {beam} is \
         r^D = {value} with r = {r:e}; thresholds must be finite and positive, which every draw \
         is for |D| ≤ 19"
    )]
    DisorderTooStrong {
        /// The disorder exponent.
        disorder: f64,
        /// The first beam slot whose threshold left the range.
        beam: usize,
        /// `t_A`, `t_M`, `t_V` or `t_T`.
        name: &'static str,
        /// The uniform draw.
        r: f64,
        /// `r^D`.
        value: f64,
    },
    /// A thresholds file or set does not fit the lattice.
    #[error("invalid thresholds: {0}")]
    BadThresholds(String),
    /// A lattice index or size problem.
    #[error(transparent)]
    Lattice(#[from] lattice::LatticeError),
    /// An operator could not be built or updated.
    #[error(transparent)]
    Fem(#[from] beam_fem::FemError),
    /// The linear solve failed (no convergence, NaN, breakdown, not positive definite). The
    /// message names the break; the solver's error is its [`source`](std::error::Error::source)
    /// (printed after it by error reports that follow the chain, such as `anyhow`'s `{:#}`).
    #[error("equilibrium solve failed at break {step}")]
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
    /// A criterion name that is not one of [`CriterionKind`](crate::CriterionKind)'s.
    #[error("unknown failure criterion `{name}`: valid names are {valid}")]
    UnknownCriterion {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A criterion that reads t_V and t_T, on thresholds without them (an old file).
    #[error(
        "criterion {0} needs the shear and torsion thresholds t_V and t_T, which these thresholds do not have (a file written before they existed)"
    )]
    MissingShearTorsion(String),
    /// Run settings whose sides differ from those of the thresholds' lattice (e.g. a
    /// `thresholds.json` of an open sample replayed with `--sides periodic`).
    #[error(
        "the thresholds belong to a lattice with {thresholds} sides, the run asks for {settings} sides"
    )]
    SidesMismatch {
        /// Sides of the thresholds' lattice.
        thresholds: lattice::Sides,
        /// Sides of the run settings.
        settings: lattice::Sides,
    },
    /// A notch that does not fit the lattice.
    #[error("invalid notch: {0}")]
    BadNotch(String),
    /// A state handed to [`Simulation::resume`](crate::Simulation::resume) that is not one of
    /// an unfinished run of this sample.
    #[error("cannot resume: {0}")]
    BadResume(String),
    /// A saved state file whose header, length or checksum do not hold
    /// ([`unseal_state`](crate::unseal_state)); the text says which.
    #[error("{0}")]
    DamagedState(String),
}

#[cfg(test)]
mod tests {
    use std::error::Error;

    use super::FractureError;

    /// A report that follows the error chain (as `anyhow`'s `{:#}` does) names the solver's
    /// error once, after the break.
    #[test]
    fn a_failed_solve_names_its_cause_once_along_the_chain() {
        let cause = solver::SolverError::NoHierarchy;
        let e = FractureError::Solver {
            step: 7,
            source: cause.clone(),
        };
        let mut report = e.to_string();
        let mut next = e.source();
        while let Some(s) = next {
            report = format!("{report}: {s}");
            next = s.source();
        }
        assert_eq!(
            report,
            format!("equilibrium solve failed at break 7: {cause}")
        );
    }
}
