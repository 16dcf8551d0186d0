//! Tuning knobs of the smoothed-aggregation hierarchy.

use crate::error::SolverError;

/// Settings of [`Amg`](crate::Amg). The defaults suit 3D frame (6 DOFs per node) and
/// elasticity problems with geometric `3 × 3 × 3` first-level aggregates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmgSettings {
    /// Maximum number of levels, fine level included (default 10). `1` makes the
    /// preconditioner an exact dense solve of the whole system: only for tiny problems.
    pub max_levels: usize,
    /// Coarsening stops as soon as a level has at most this many DOFs; that level is solved
    /// exactly by a dense Cholesky factorization, refactored after every
    /// [`update_rows`](crate::Amg::update_rows) (cost `n³/3` flops; default 600).
    pub max_coarse_dofs: usize,
    /// Degree of the Chebyshev smoother in `D⁻¹A` (`D` = block diagonal), applied once
    /// before and once after the coarse correction (default 2). Degree 1 is damped
    /// block-Jacobi. One V-cycle costs about `2 · degree + 1` fine-operator applications.
    pub smoother_degree: usize,
    /// Degree of the Chebyshev smoother on the levels below the fine one (default 2, as on
    /// the fine level). Degree 1 there halves the cost of the coarse smoothing but did not
    /// make whole fracture runs measurably faster, so the default stays 2
    /// (`docs/benchmarks.md`, "Figures moved from the type docs", "coarse smoother degree").
    pub coarse_smoother_degree: usize,
    /// The Chebyshev smoother targets the interval `[λ_max / ratio, λ_max]` of `D⁻¹A`
    /// (default 20): the upper part of the spectrum, the lower part being left to the
    /// coarse levels.
    pub chebyshev_ratio: f64,
    /// Safety factor applied to the estimated `λ_max(D⁻¹A)` (default 1.1). The estimate is a
    /// lower bound; the smoother (and with it the positivity of the preconditioner) needs an
    /// upper bound.
    pub eigen_safety: f64,
    /// Lanczos steps of the `λ_max(D⁻¹A)` estimate on every level (default 12, each one
    /// operator application of that level).
    pub eigen_iterations: usize,
    /// Prolongator smoothing `P = (I − ω D⁻¹A) P_tent` with `ω = damping / λ_max(D⁻¹A)`
    /// (default `4/3`, the classical choice). `0` gives unsmoothed (plain) aggregation.
    pub prolongator_damping: f64,
    /// Strength-of-connection threshold `θ` of the automatic aggregation of coarse levels:
    /// blocks `I ≠ J` are strongly connected when
    /// `‖A_IJ‖_F > θ · sqrt(‖A_II‖_F ‖A_JJ‖_F)` (default 0: every non-zero coupling).
    pub strength_threshold: f64,
    /// A near-null vector restricted to an aggregate is dropped from that aggregate's
    /// tentative prolongator when it is dependent on the previous ones to this relative
    /// tolerance (default `1e-8`).
    pub drop_tolerance: f64,
    /// Split every first-level aggregate into its connected components in the graph of
    /// non-zero block couplings before building the tentative prolongator (default
    /// `true`): the two sides of a crack through an aggregate then get independent coarse
    /// DOFs. Components of a single block join their most strongly coupled neighbouring
    /// component.
    pub split_disconnected: bool,
    /// Coarsening also stops when a coarse level would keep more than this fraction of the
    /// DOFs of the level above (default 0.8).
    pub max_coarsening_ratio: f64,
    /// Run the V-cycle's fine level in `f32` when the caller's fine operator
    /// offers a product for it
    /// ([`LinearOperator::operator_f32`](crate::LinearOperator::operator_f32);
    /// blocks of 6 DOFs only; default `true`). CG stays `f64`; see the
    /// [`Amg`](crate::Amg) documentation for what it costs in iterations and gains in time.
    pub fine_f32: bool,
}

impl Default for AmgSettings {
    fn default() -> Self {
        Self {
            max_levels: 10,
            max_coarse_dofs: 600,
            smoother_degree: 2,
            coarse_smoother_degree: 2,
            chebyshev_ratio: 20.0,
            eigen_safety: 1.1,
            eigen_iterations: 12,
            prolongator_damping: 4.0 / 3.0,
            strength_threshold: 0.0,
            drop_tolerance: 1e-8,
            split_disconnected: true,
            max_coarsening_ratio: 0.8,
            fine_f32: true,
        }
    }
}

impl AmgSettings {
    /// Checks that every field is in range.
    ///
    /// # Errors
    /// [`SolverError::InvalidSettings`] naming the first offending field.
    pub fn validate(&self) -> Result<(), SolverError> {
        let invalid = |reason| Err(SolverError::InvalidSettings { reason });
        if self.max_levels == 0 {
            return invalid("AMG max_levels must be at least 1");
        }
        if self.smoother_degree == 0 {
            return invalid("AMG smoother_degree must be at least 1");
        }
        if self.coarse_smoother_degree == 0 {
            return invalid("AMG coarse_smoother_degree must be at least 1");
        }
        if !(self.chebyshev_ratio > 1.0 && self.chebyshev_ratio.is_finite()) {
            return invalid("AMG chebyshev_ratio must be finite and > 1");
        }
        if !(self.eigen_safety >= 1.0 && self.eigen_safety.is_finite()) {
            return invalid("AMG eigen_safety must be finite and >= 1");
        }
        if self.eigen_iterations == 0 {
            return invalid("AMG eigen_iterations must be at least 1");
        }
        if !(self.prolongator_damping >= 0.0 && self.prolongator_damping < 2.0) {
            return invalid("AMG prolongator_damping must be in [0, 2)");
        }
        if !(self.strength_threshold >= 0.0 && self.strength_threshold.is_finite()) {
            return invalid("AMG strength_threshold must be finite and >= 0");
        }
        if !(self.drop_tolerance > 0.0 && self.drop_tolerance < 1.0) {
            return invalid("AMG drop_tolerance must be in (0, 1)");
        }
        if !(self.max_coarsening_ratio > 0.0 && self.max_coarsening_ratio < 1.0) {
            return invalid("AMG max_coarsening_ratio must be in (0, 1)");
        }
        Ok(())
    }
}
