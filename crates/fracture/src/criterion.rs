//! Failure criteria: from a beam's unit-load end forces and thresholds, its critical load.
//!
//! Everything is linear, so a beam whose end forces at λ = 1 are `f` carries `λ f` at load
//! factor λ. A [`FailureCriterion`] returns the λ at which the beam fails, `λ_c` (∞ when it
//! never does). The loop breaks the beam with the smallest λ_c, whatever the criterion, so
//! new criteria (tension only, with shear or torsion) plug in without touching it.

use beam_fem::EndForces;

use crate::Threshold;

/// A rule that says at what load factor a beam fails.
pub trait FailureCriterion: Sync {
    /// Critical load factor λ_c > 0 of a beam with unit-load end forces `forces` and
    /// thresholds `threshold`; `f64::INFINITY` when the beam carries nothing that counts.
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64;

    /// A short name for summaries.
    fn name(&self) -> &'static str;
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
