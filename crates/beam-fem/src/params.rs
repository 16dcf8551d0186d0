//! Beam constants α, β, γ, ε and the element stiffnesses they imply.

/// The four compliance constants of a beam of length ℓ = 1 (paper Eqs. 2–3):
/// `α = ℓ/EA`, `β = ℓ/GA` (both shear directions), `γ = ℓ³/EI` (both bending planes),
/// `ε = ℓ/GJ` (torsion; the paper's ρ in Eqs. 18–20).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BeamParams {
    /// Axial compliance ℓ/EA.
    pub alpha: f64,
    /// Shear compliance ℓ/GA.
    pub beta: f64,
    /// Bending compliance ℓ³/EI.
    pub gamma: f64,
    /// Torsional compliance ℓ/GJ.
    pub epsilon: f64,
}

impl Default for BeamParams {
    /// The paper's values: α = 1, β = 30/7, γ = 60/7, ε = 1.
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 30.0 / 7.0,
            gamma: 60.0 / 7.0,
            epsilon: 1.0,
        }
    }
}

impl BeamParams {
    /// Checks that every constant is finite and positive.
    pub fn validate(&self) -> Result<(), crate::FemError> {
        for (name, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("gamma", self.gamma),
            ("epsilon", self.epsilon),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::FemError::BadParameter { name, value: v });
            }
        }
        Ok(())
    }

    /// The distinct entries of the element stiffness matrix.
    pub fn stiffness(&self) -> ElementStiffness {
        let transverse = 1.0 / (self.beta + self.gamma / 12.0);
        ElementStiffness {
            axial: 1.0 / self.alpha,
            torsion: 1.0 / self.epsilon,
            transverse,
            coupling: transverse / 2.0,
            own_moment: (self.beta / self.gamma + 1.0 / 3.0) * transverse,
            far_moment: (1.0 / 6.0 - self.beta / self.gamma) * transverse,
        }
    }
}

/// Distinct entries of the Timoshenko element matrix (ℓ = 1). With the default constants:
/// axial 1, torsion 1, transverse 1/5, coupling 1/10, own-end moment 1/6, far-end moment −1/15.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementStiffness {
    /// `1/α`: axial force per unit stretch.
    pub axial: f64,
    /// `1/ε`: torque per unit twist.
    pub torsion: f64,
    /// `1/(β + γ/12)`: shear force per unit transverse offset of the ends.
    pub transverse: f64,
    /// `transverse/2`: shear force per unit end rotation (= moment per unit offset).
    pub coupling: f64,
    /// `(β/γ + 1/3)·transverse`: moment at an end per unit rotation of that end.
    pub own_moment: f64,
    /// `(1/6 − β/γ)·transverse`: moment at an end per unit rotation of the other end.
    pub far_moment: f64,
}
