//! A sample run with the criterion named at run time: [`CriterionKind::simulation`] picks the
//! instance of the breaking loop once per run, so no criterion costs a dynamic call per beam.
//!
//! Its own module because it needs both the criteria (`criterion`) and the loop
//! (`simulation`), while the loop needs of the criteria only the
//! [`FailureCriterion`](crate::FailureCriterion) trait and its default,
//! [`AxialBending`](crate::AxialBending): with it here the imports run one way,
//! `any_simulation` → `simulation` → `criterion`.

use crate::{
    AxialBending, AxialBendingVector, CriterionKind, FractureError, LinearTension, Mises, Observer,
    Principal, RunResult, RunSettings, RunState, Simulation, ThresholdSet,
};

impl CriterionKind {
    /// A sample with this criterion (checked as [`Simulation::with_criterion`] checks it).
    pub fn simulation<'a>(
        self,
        thresholds: &'a ThresholdSet,
        settings: RunSettings,
    ) -> Result<AnySimulation<'a>, FractureError> {
        Ok(match self {
            CriterionKind::Hhr => AnySimulation::Hhr(Simulation::with_criterion(
                thresholds,
                settings,
                AxialBending,
            )?),
            CriterionKind::HhrVector => AnySimulation::HhrVector(Simulation::with_criterion(
                thresholds,
                settings,
                AxialBendingVector,
            )?),
            CriterionKind::LinearTension => AnySimulation::LinearTension(
                Simulation::with_criterion(thresholds, settings, LinearTension)?,
            ),
            CriterionKind::Principal => AnySimulation::Principal(Simulation::with_criterion(
                thresholds, settings, Principal,
            )?),
            CriterionKind::Mises => {
                AnySimulation::Mises(Simulation::with_criterion(thresholds, settings, Mises)?)
            }
        })
    }
}

/// A [`Simulation`] with one of the criteria of [`CriterionKind`]: each variant is its own
/// instance of the breaking loop.
pub enum AnySimulation<'a> {
    /// `hhr`.
    Hhr(Simulation<'a, AxialBending>),
    /// `hhr-vector`.
    HhrVector(Simulation<'a, AxialBendingVector>),
    /// `linear-tension`.
    LinearTension(Simulation<'a, LinearTension>),
    /// `principal`.
    Principal(Simulation<'a, Principal>),
    /// `mises`.
    Mises(Simulation<'a, Mises>),
}

impl AnySimulation<'_> {
    /// [`Simulation::run`].
    pub fn run(&self, observer: &mut dyn Observer) -> Result<RunResult, FractureError> {
        match self {
            AnySimulation::Hhr(s) => s.run(observer),
            AnySimulation::HhrVector(s) => s.run(observer),
            AnySimulation::LinearTension(s) => s.run(observer),
            AnySimulation::Principal(s) => s.run(observer),
            AnySimulation::Mises(s) => s.run(observer),
        }
    }

    /// [`Simulation::resume`].
    pub fn resume(
        &self,
        state: &RunState,
        observer: &mut dyn Observer,
    ) -> Result<RunResult, FractureError> {
        match self {
            AnySimulation::Hhr(s) => s.resume(state, observer),
            AnySimulation::HhrVector(s) => s.resume(state, observer),
            AnySimulation::LinearTension(s) => s.resume(state, observer),
            AnySimulation::Principal(s) => s.resume(state, observer),
            AnySimulation::Mises(s) => s.resume(state, observer),
        }
    }
}
