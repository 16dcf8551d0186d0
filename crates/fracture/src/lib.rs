//! Quasi-static brittle fracture of the disordered beam lattice.
//!
//! - [`ThresholdSet`] draws (or imports) the thresholds `t = r^D` of every beam: `t_A`, `t_M`
//!   of the paper, and `t_V`, `t_T` (shear, torsion) for the criteria that use them.
//! - A [`FailureCriterion`] turns a beam's unit-load end forces into its critical load λ_c;
//!   [`AxialBending`] is the paper's (Eqs. 23–24), the default; [`CriterionKind`] names it
//!   and the variants of docs/model.md "Model variants".
//! - [`RunSettings::notch`] removes an edge notch before loading ([`notch_beams`]);
//!   [`RunSettings::sides`] says whether the side faces are open or periodic (the lattice of
//!   the thresholds must agree); periodic crack traces lose only their mean ([`trace_boundary`]).
//! - A lattice cut to a cylinder ([`lattice::Geometry`], docs/model.md "Torsion of a
//!   cylinder") is twisted instead of pulled; its widths are taken over the chords of the disk
//!   ([`crack_roughness`], [`mean_crack_height`]), and its summary records the crack's
//!   [`CrackMorphology`]: inclination, helix angle, roughness about the mean surface and the
//!   channels that broke the beams ([`crack_morphology`], for either body).
//! - [`Simulation::run`] breaks beams one at a time until the cube splits, reporting each
//!   break as a [`BreakEvent`] to an [`Observer`], and returns a [`RunResult`] with the crack
//!   surface and its [`Roughness`](roughness::Roughness). A stopped run continues exactly
//!   from its [`RunState`] with [`Simulation::resume`]; [`seal_state`] and [`unseal_state`]
//!   frame a saved state with its checksum.
//! - [`SampleSummary`] is the `summary.json` record of a finished sample, with its
//!   [`FractureStatistics`] (bursts, damage profiles, the break of peak force).
//!
//! # Example
//! ```
//! use fracture::{RunSettings, Silent, Simulation, ThresholdSet, Ending};
//! use lattice::Lattice;
//!
//! let lat = Lattice::new(4).unwrap();
//! let thresholds = ThresholdSet::generate(&lat, 2.0, 7).unwrap();
//! // The default settings for this size (the CG tolerance tightens above L = 16).
//! let settings = RunSettings::for_size(lat.size());
//! let result = Simulation::new(&thresholds, settings).unwrap().run(&mut Silent).unwrap();
//! assert_eq!(result.ending, Ending::Split);
//! let first = &result.events[0];
//! assert_eq!(first.axis, 2); // the first break is always a vertical beam
//! println!("{} beams broke, W = {}", result.events.len(), result.roughness.unwrap().w);
//! ```
//!
//! # Reference
//! Skjetne, Helle & Hansen (2014): disorder Eqs. 21–22, criterion Eqs. 23–24, the breaking
//! process of Section 2, roughness Eq. 25.
#![warn(missing_docs)]

mod any_simulation;
mod criterion;
mod disorder;
mod engine;
mod error;
mod event;
mod morphology;
mod resume;
mod settings;
mod simulation;
mod state_file;
mod statistics;
mod summary;

pub use any_simulation::AnySimulation;
pub use criterion::{
    AxialBending, AxialBendingVector, CriterionKind, FailureCriterion, LinearTension, Mises,
    Principal, critical_load,
};
pub use disorder::{Threshold, ThresholdSet, ThresholdsFile, splitmix64, threshold_from_uniform};
pub use engine::{lattice_multigrid, lattice_multigrid_with, loop_amg_settings};
pub use error::FractureError;
pub use event::{BreakEvent, Control, Observer, Progress, Recovery, Silent};
pub use morphology::{
    Channel, ChannelShares, CrackMorphology, SurfaceMorphology, channel_shares, crack_morphology,
    surface_morphology,
};
pub use resume::RunState;
pub use settings::{
    LARGEST_L_AT_BASE_TOL, PreconditionerKind, SolverSettings, default_rel_tol, notch_beams,
};
pub use simulation::{
    Ending, HANGING_SEARCH_INTERVAL, RunResult, RunSettings, Simulation, TIE_TOLERANCE,
    crack_roughness, crack_surface, mean_crack_height, pick_weakest, trace_boundary,
};
pub use state_file::{seal_state, sha256_hex, unseal_state};
pub use statistics::{DamageProfile, FractureStatistics, burst_sizes};
pub use summary::SampleSummary;
