//! Failure criteria: from a beam's unit-load end forces and thresholds, its critical load.
//!
//! Everything is linear, so a beam whose end forces at λ = 1 are `f` carries `λ f` at load
//! factor λ. A [`FailureCriterion`] returns the λ at which the beam fails, `λ_c` (∞ when it
//! never does). The loop breaks the beam with the smallest λ_c, whatever the criterion, so
//! criteria plug in without touching it.
//!
//! - [`AxialBending`] (`hhr`, the default): the paper's Eqs. 23–24.
//! - Variants beyond the paper (docs/model.md "Model variants"): [`AxialBendingVector`]
//!   (`hhr-vector`), [`LinearTension`] (`linear-tension`), [`Principal`] (`principal`) and
//!   [`Mises`] (`mises`); the last two use the shear and torsion thresholds t_V, t_T.
//! - [`CriterionKind`] names them (`--criterion NAME`); [`CriterionKind::simulation`] runs a
//!   sample with one of them (in `any_simulation`, beside the loop it needs), so that the
//!   breaking loop is compiled once per criterion (no dynamic dispatch per beam).
//!
//! ```
//! use beam_fem::EndForces;
//! use fracture::{CriterionKind, FailureCriterion, Mises, Threshold};
//!
//! // pure torsion T = 0.5 on a beam with t_T = 1: τ = 0.5, g = √3 · 0.5, λ_c = 2/√3
//! let mut f = [0.0; 12];
//! f[3] = -0.5;
//! f[9] = 0.5;
//! let t = Threshold { axial: 1.0, bending: 1.0, shear: 1.0, torsion: 1.0 };
//! let lc = Mises.critical_load(&EndForces(f), &t);
//! assert!((lc - 2.0 / 3f64.sqrt()).abs() < 1e-15);
//! assert_eq!("mises".parse::<CriterionKind>().unwrap(), CriterionKind::Mises);
//! ```
//!
//! # Reference
//! Skjetne, Helle & Hansen (2014), Eqs. 23–24; docs/model.md "Breaking" and "Model variants".

mod kind;
mod variants;

use beam_fem::EndForces;

use crate::Threshold;

pub use kind::CriterionKind;
pub use variants::{AxialBendingVector, LinearTension, Mises, Principal};

/// A rule that says at what load factor a beam fails.
pub trait FailureCriterion: Sync {
    /// Critical load factor λ_c > 0 of a beam with unit-load end forces `forces` and
    /// thresholds `threshold`; `f64::INFINITY` when the beam carries nothing that counts.
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64;

    /// A short name for summaries.
    fn name(&self) -> &'static str;

    /// The bending measure the criterion uses, at λ = 1 (the `m` of a break event). The
    /// default is the paper's `|M| = max(|My1|, |Mz1|, |My2|, |Mz2|)`.
    #[inline]
    fn bending_measure(&self, forces: &EndForces) -> f64 {
        forces.max_bending()
    }

    /// Whether the criterion reads the shear and torsion thresholds `t_V`, `t_T` (a set
    /// without them, from an old `thresholds.json`, cannot run it).
    fn uses_shear_torsion(&self) -> bool {
        false
    }
}

/// The paper's criterion (Eqs. 23–24): `(λA/t_A)² + λ|M|/t_M ≥ 1`, compression counting like
/// tension, torsion ignored. λ_c is the positive root of `aλ² + bλ = 1`, `a = (A/t_A)²`,
/// `b = |M|/t_M`, computed stably as `2/(b + √(b² + 4a))`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxialBending;

impl FailureCriterion for AxialBending {
    #[inline]
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64 {
        critical_load(forces.axial(), forces.max_bending(), threshold)
    }

    fn name(&self) -> &'static str {
        "axial-bending (Skjetne et al. 2014, Eq. 23)"
    }
}

/// The paper's λ_c from the unit-load axial force `a_force` and largest moment `m`.
#[inline]
pub fn critical_load(a_force: f64, m: f64, threshold: &Threshold) -> f64 {
    let a = (a_force / threshold.axial).powi(2);
    let b = m.abs() / threshold.bending;
    if a == 0.0 && b == 0.0 {
        return f64::INFINITY;
    }
    2.0 / (b + (b * b + 4.0 * a).sqrt())
}
