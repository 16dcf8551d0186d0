//! How the equilibrium is solved in the breaking loop.

use serde::{Deserialize, Serialize};

/// Preconditioner of the conjugate-gradient solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PreconditionerKind {
    /// Inverse diagonal (baseline).
    Jacobi,
    /// Inverse 6×6 node blocks: the cheapest per iteration; the reference of the first
    /// campaigns.
    BlockJacobi,
    /// Smoothed-aggregation multigrid: 3×3×3 node aggregates, rigid-body modes as near-null
    /// space, a degree-3 Chebyshev smoother on the fine level
    /// ([`loop_amg_settings`](crate::loop_amg_settings)), Galerkin coarse operators updated
    /// per break, rebuilt when the iteration count doubles. The default: faster than
    /// block-Jacobi from L = 8 on, by a factor that grows with L, for several times its
    /// memory (`docs/benchmarks.md` §11).
    Amg,
}

/// Solver of the unit-load equilibrium at each break.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SolverSettings {
    /// Preconditioned CG on the matrix-free operator, warm-started from the previous
    /// displacement. A solve first stops when `‖b − K u‖ ≤ rel_tol · ‖b‖`, `b` the unit-load
    /// right-hand side. With `lambda_tol` set, the decision is then checked: the same CG
    /// iteration continues to a 10-fold tighter residual and the weakest beam is picked
    /// again, until the same beam comes out with a λ_c that moved by at most `lambda_tol`
    /// (relative) and by much less than its distance to the runner-up (or the residual
    /// reaches 1e-15). Defaults ([`SolverSettings::for_size`]): AMG,
    /// `rel_tol` [`default_rel_tol`]`(L)` (1e-8 up to L = 16), `lambda_tol` 1e-6.
    Cg {
        /// Preconditioner.
        preconditioner: PreconditionerKind,
        /// Relative residual tolerance of the first pass.
        rel_tol: f64,
        /// Relative stability of the weakest beam's λ_c that ends the decision check; `None`
        /// stops at `rel_tol` without a check.
        lambda_tol: Option<f64>,
        /// Iteration cap per solve.
        max_iter: usize,
    },
    /// Sparse Cholesky of the assembled matrix at every break: exact, for small lattices and
    /// as the reference.
    Direct,
}

/// Largest lattice size at which the first-pass tolerance 1e-8 kept every λ_c within 1e-6
/// of the exact one (see [`default_rel_tol`]; the measured errors are in
/// `docs/benchmarks.md` 5j).
pub const LARGEST_L_AT_BASE_TOL: usize = 16;

/// The default first-pass residual tolerance for an `l`×`l`×`l` lattice: 1e-8 up to
/// [`LARGEST_L_AT_BASE_TOL`] (16), `1e-8 · (16 / l)^2.5` above.
///
/// The λ_c error left by a solve grows with L at a fixed relative residual, roughly in
/// proportion to `rel_tol · L^2.5`; scaling the tolerance so keeps λ_c to about 1e-6, the
/// accuracy the decision check is set to, for a few per cent more CG iterations
/// (`fracture::simulation` module docs, "How accurate each solve is"; the measured errors
/// and iteration counts are in `docs/benchmarks.md` 5j).
///
/// ```
/// use fracture::default_rel_tol;
/// assert_eq!(default_rel_tol(12), 1e-8);
/// assert_eq!(default_rel_tol(16), 1e-8);
/// assert!((default_rel_tol(32) / 1e-8 - 0.5f64.powf(2.5)).abs() < 1e-12);
/// ```
pub fn default_rel_tol(l: usize) -> f64 {
    const BASE: f64 = 1e-8;
    if l <= LARGEST_L_AT_BASE_TOL {
        BASE
    } else {
        BASE * (LARGEST_L_AT_BASE_TOL as f64 / l as f64).powf(2.5)
    }
}

/// The defaults for lattices up to L = 16, i.e. [`SolverSettings::for_size`]`(16)`. For a
/// larger lattice take [`SolverSettings::for_size`]: these settings would leave λ_c errors
/// above 1e-6 there.
impl Default for SolverSettings {
    fn default() -> Self {
        Self::for_size(LARGEST_L_AT_BASE_TOL)
    }
}

impl SolverSettings {
    /// The default settings for an `l`×`l`×`l` lattice: AMG-CG, first-pass tolerance
    /// [`default_rel_tol`]`(l)`, decision check to `lambda_tol` 1e-6, at most 50 000
    /// iterations per solve.
    pub fn for_size(l: usize) -> Self {
        SolverSettings::Cg {
            preconditioner: PreconditionerKind::Amg,
            rel_tol: default_rel_tol(l),
            lambda_tol: Some(1e-6),
            max_iter: 50_000,
        }
    }

    /// Tolerance of the first pass of each solve (unused by the direct solver).
    pub fn initial_tolerance(&self) -> f64 {
        match *self {
            SolverSettings::Cg { rel_tol, .. } => rel_tol,
            SolverSettings::Direct => 0.0,
        }
    }

    /// λ-stability tolerance of the decision check, if any.
    pub fn refinement(&self) -> Option<f64> {
        match *self {
            SolverSettings::Cg { lambda_tol, .. } => lambda_tol,
            SolverSettings::Direct => None,
        }
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), crate::FractureError> {
        if let SolverSettings::Cg {
            rel_tol,
            max_iter,
            lambda_tol,
            ..
        } = *self
        {
            if lambda_tol.is_some_and(|t| !(t.is_finite() && t > 0.0 && t < 1.0)) {
                return Err(crate::FractureError::BadSettings(format!(
                    "λ tolerance {lambda_tol:?} must be in (0, 1)"
                )));
            }
            if !(rel_tol.is_finite() && rel_tol > 0.0 && rel_tol < 1.0) {
                return Err(crate::FractureError::BadSettings(format!(
                    "CG tolerance {rel_tol} must be in (0, 1)"
                )));
            }
            if max_iter == 0 {
                return Err(crate::FractureError::BadSettings(
                    "CG iteration cap must be ≥ 1".into(),
                ));
            }
        }
        Ok(())
    }
}

/// The beams of an edge notch of depth `notch` (docs/model.md "Model variants"): the Z beams
/// `(x, y, c, axis 2)` with `x < notch` for every `y`, `c = ⌊L/2⌋ − 1`, in ascending index
/// order (`notch · L` beams). The loop removes them before loading; they are not breaks.
/// No beam for `notch = 0`.
///
/// ```
/// use fracture::notch_beams;
/// use lattice::Lattice;
///
/// let lat = Lattice::new(4).unwrap();
/// let beams = notch_beams(&lat, 2).unwrap();
/// assert_eq!(beams.len(), 2 * 4);
/// assert_eq!(lat.beam_coords(beams[0]).0, 0); // x = 0, y = 0, z = c = 1, axis 2
/// assert!(notch_beams(&lat, 4).is_err()); // a notch of L or more would split the cube
/// ```
///
/// # Errors
/// [`FractureError::BadNotch`](crate::FractureError::BadNotch) for `notch ≥ L`, or a notch on
/// a lattice with `L < 2` (no plane `c`).
pub fn notch_beams(
    lattice: &lattice::Lattice,
    notch: usize,
) -> Result<Vec<lattice::BeamId>, crate::FractureError> {
    let l = lattice.size();
    if notch == 0 {
        return Ok(Vec::new());
    }
    if l < 2 {
        return Err(crate::FractureError::BadNotch(format!(
            "a notch needs L ≥ 2, the lattice has L = {l}"
        )));
    }
    if notch >= l {
        return Err(crate::FractureError::BadNotch(format!(
            "notch {notch} must be less than L = {l}: a notch across the whole cube splits it"
        )));
    }
    let c = l / 2 - 1;
    let mut beams: Vec<lattice::BeamId> = (0..l)
        .flat_map(|y| (0..notch).map(move |x| (x, y)))
        .map(|(x, y)| 3 * lattice.node(x, y, c) + 2)
        .collect();
    beams.sort_unstable();
    Ok(beams)
}
