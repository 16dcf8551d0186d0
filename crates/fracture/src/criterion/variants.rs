//! The failure criteria beyond the paper (docs/model.md "Model variants").
//!
//! All read the local end forces at λ = 1, `[N1, Vy1, Vz1, T1, My1, Mz1, N2, Vy2, Vz2, T2,
//! My2, Mz2]`: the axial force `A = N2` (positive in tension), `A₊ = max(A, 0)`, and at each
//! end `e` the moment `|M_e| = √(My_e² + Mz_e²)`, the shear `|V_e| = √(Vy_e² + Vz_e²)` and
//! the torque `|T_e|`. Each gives a failure measure `g` (per unit λ) and `λ_c = 1/g`, with
//! `g = 0` giving λ_c = ∞; `hhr-vector` solves the paper's quadratic instead.
//! Their `m` in break events is `max_e |M_e|`.

use beam_fem::EndForces;

use super::{FailureCriterion, critical_load};
use crate::Threshold;

/// `|M_e|` of both ends.
#[inline]
fn moments(f: &EndForces) -> [f64; 2] {
    let f = &f.0;
    [
        (f[4] * f[4] + f[5] * f[5]).sqrt(),
        (f[10] * f[10] + f[11] * f[11]).sqrt(),
    ]
}

/// `|V_e|` of both ends.
#[inline]
fn shears(f: &EndForces) -> [f64; 2] {
    let f = &f.0;
    [
        (f[1] * f[1] + f[2] * f[2]).sqrt(),
        (f[7] * f[7] + f[8] * f[8]).sqrt(),
    ]
}

/// `|T_e|` of both ends.
#[inline]
fn torques(f: &EndForces) -> [f64; 2] {
    [f.0[3].abs(), f.0[9].abs()]
}

/// `max_e |M_e|`.
#[inline]
fn max_moment(f: &EndForces) -> f64 {
    let [m1, m2] = moments(f);
    m1.max(m2)
}

/// The larger of the two end measures; a NaN of the first end is kept (it comes from both
/// ends alike, e.g. a missing threshold), so that it reaches the loop as a NaN, never as a
/// silent ∞.
#[inline]
fn larger(g1: f64, g2: f64) -> f64 {
    if g2 > g1 { g2 } else { g1 }
}

/// `1/g`, ∞ for `g = 0`.
#[inline]
fn inverse(g: f64) -> f64 {
    if g == 0.0 { f64::INFINITY } else { 1.0 / g }
}

/// Per end, the normal measure `σ_e = A₊/t_A + |M_e|/t_M` and the shear measure
/// `τ_e = |V_e|/t_V + |T_e|/t_T`.
#[inline]
fn stresses(f: &EndForces, t: &Threshold) -> [(f64, f64); 2] {
    let tension = f.axial().max(0.0) / t.axial;
    let (m, v, q) = (moments(f), shears(f), torques(f));
    std::array::from_fn(|e| {
        (
            tension + m[e] / t.bending,
            v[e] / t.shear + q[e] / t.torsion,
        )
    })
}

/// `hhr-vector`: Eq. 23 with `|M| = max_e |M_e|`, the moment vector's magnitude, which does
/// not depend on the choice of the local y′, z′ axes. Compression counts like tension.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxialBendingVector;

impl FailureCriterion for AxialBendingVector {
    #[inline]
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64 {
        critical_load(forces.axial(), max_moment(forces), threshold)
    }

    fn name(&self) -> &'static str {
        "hhr-vector"
    }

    fn bending_measure(&self, forces: &EndForces) -> f64 {
        max_moment(forces)
    }
}

/// `linear-tension`: `g = A₊/t_A + max_e |M_e|/t_M`, the elastic outer fibre; compression
/// never breaks a beam axially.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearTension;

impl FailureCriterion for LinearTension {
    #[inline]
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64 {
        inverse(forces.axial().max(0.0) / threshold.axial + max_moment(forces) / threshold.bending)
    }

    fn name(&self) -> &'static str {
        "linear-tension"
    }

    fn bending_measure(&self, forces: &EndForces) -> f64 {
        max_moment(forces)
    }
}

/// `principal`: the largest principal stress (Rankine) with shear and torsion,
/// `g = max_e (σ_e/2 + √(σ_e²/4 + τ_e²))`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Principal;

impl FailureCriterion for Principal {
    #[inline]
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64 {
        let [g1, g2] =
            stresses(forces, threshold).map(|(s, t)| 0.5 * s + (0.25 * s * s + t * t).sqrt());
        inverse(larger(g1, g2))
    }

    fn name(&self) -> &'static str {
        "principal"
    }

    fn bending_measure(&self, forces: &EndForces) -> f64 {
        max_moment(forces)
    }

    fn uses_shear_torsion(&self) -> bool {
        true
    }
}

/// `mises`: the von Mises equivalent stress, `g = max_e √(σ_e² + 3τ_e²)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mises;

impl FailureCriterion for Mises {
    #[inline]
    fn critical_load(&self, forces: &EndForces, threshold: &Threshold) -> f64 {
        let [g1, g2] = stresses(forces, threshold).map(|(s, t)| (s * s + 3.0 * t * t).sqrt());
        inverse(larger(g1, g2))
    }

    fn name(&self) -> &'static str {
        "mises"
    }

    fn bending_measure(&self, forces: &EndForces) -> f64 {
        max_moment(forces)
    }

    fn uses_shear_torsion(&self) -> bool {
        true
    }
}
