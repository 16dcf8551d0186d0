//! Preconditioned conjugate gradients, allocation-free per solve.

use crate::error::SolverError;
use crate::operator::LinearOperator;
use crate::preconditioner::Preconditioner;
use crate::vector;

/// Stopping rule and iteration cap of [`ConjugateGradient`].
///
/// The solve stops successfully when the **true** residual satisfies
///
/// ```text
/// ‖b − A x‖₂ ≤ rel_tol · ‖b‖₂
/// ```
///
/// with `b` the right-hand side passed in. The recursively updated residual is used to
/// detect convergence cheaply; the true residual is then recomputed (one extra operator
/// application) and, should it fail the test (drift of the recursive residual), CG restarts
/// from the true residual and keeps iterating. The iteration cap counts all iterations,
/// restarts included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgSettings {
    /// Relative tolerance on the residual 2-norm (default `1e-10`). Must be finite and
    /// `≥ 0`; `0` iterates until the residual vanishes or the cap is reached.
    pub rel_tol: f64,
    /// Maximum number of iterations (default `20_000`).
    pub max_iter: usize,
}

impl Default for CgSettings {
    fn default() -> Self {
        Self {
            rel_tol: 1e-10,
            max_iter: 20_000,
        }
    }
}

/// Outcome of a converged conjugate-gradient solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgReport {
    /// Iterations performed (0 when the initial guess already met the tolerance).
    pub iterations: usize,
    /// True residual norm `‖b − A x‖₂` of the returned `x` (recomputed, not recursive).
    pub residual_norm: f64,
    /// `‖b‖₂`.
    pub rhs_norm: f64,
    /// `residual_norm / rhs_norm` (0 for a zero right-hand side).
    pub relative_residual: f64,
    /// How many times the recursive residual had drifted from the true one and CG was
    /// restarted from the true residual (usually 0).
    pub restarts: usize,
}

/// What the check of [`ConjugateGradient::solve_checked`] decides at an iterate that met the
/// current tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Checkpoint {
    /// Accept this iterate.
    Stop,
    /// Continue the same iteration (no restart: the Krylov history is kept) down to this
    /// new relative tolerance.
    Tighten(f64),
}

/// The four work vectors of conjugate gradients (`r`, `z`, `p`, `q`), allocated once for a
/// dimension and reused by every solve.
#[derive(Debug, Clone, PartialEq)]
pub struct CgWorkspace {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CgWorkspace {
    /// Allocates the work vectors for systems of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            r: vec![0.0; dim],
            z: vec![0.0; dim],
            p: vec![0.0; dim],
            q: vec![0.0; dim],
        }
    }

    /// The dimension this workspace serves.
    pub fn dim(&self) -> usize {
        self.r.len()
    }

    /// The residual `b − A x` left by the last solve. After a successful solve it is the
    /// true residual of the returned `x`.
    pub fn residual(&self) -> &[f64] {
        &self.r
    }
}

/// Preconditioned conjugate gradients for symmetric positive definite operators.
///
/// The fracture loop uses it with [`Amg`](crate::Amg) (through
/// [`Amg::with_fine`](crate::Amg::with_fine)) and a warm start from the previous
/// displacement field; [`BlockJacobi`](crate::BlockJacobi) (block size 6) is the cheap
/// alternative. Each iteration costs one operator
/// application, one preconditioner application, two dot products and three vector
/// updates; nothing is allocated.
///
/// ```
/// use nalgebra_sparse::{CooMatrix, CsrMatrix};
/// use solver::{CgSettings, CgWorkspace, ConjugateGradient, Jacobi};
///
/// let mut coo = CooMatrix::new(3, 3);
/// for (i, j, v) in [(0, 0, 4.0), (1, 1, 3.0), (2, 2, 2.0), (0, 1, 1.0), (1, 0, 1.0)] {
///     coo.push(i, j, v);
/// }
/// let a = CsrMatrix::from(&coo);
/// let b = [1.0, 2.0, 3.0];
/// let mut x = [0.0; 3];
/// let mut ws = CgWorkspace::new(3);
/// let jacobi = Jacobi::new(&a)?;
/// let report = ConjugateGradient::new(CgSettings::default()).solve(&a, &jacobi, &b, &mut x, &mut ws)?;
/// assert!(report.relative_residual <= 1e-10);
/// # Ok::<(), solver::SolverError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConjugateGradient {
    /// Tolerance and iteration cap.
    pub settings: CgSettings,
}

impl ConjugateGradient {
    /// A solver with the given settings.
    pub fn new(settings: CgSettings) -> Self {
        Self { settings }
    }

    /// Solves `A x = b` with preconditioner `precond`, starting from the `x` passed in
    /// (warm start) and overwriting it with the solution.
    ///
    /// A zero right-hand side gives `x = 0` after 0 iterations. An initial guess that
    /// already meets the tolerance is returned unchanged after 0 iterations.
    ///
    /// # Errors
    /// - [`SolverError::DimensionMismatch`] if `b`, `x`, the workspace or the preconditioner
    ///   do not match `a.dim()`;
    /// - [`SolverError::InvalidSettings`] for a negative or non-finite `rel_tol`;
    /// - [`SolverError::NotConverged`] at the iteration cap (`x` holds the last iterate);
    /// - [`SolverError::NonFinite`] if a NaN or infinity appears;
    /// - [`SolverError::Breakdown`] if `pᵀAp ≤ 0` or `rᵀz ≤ 0` (indefinite operator or
    ///   preconditioner).
    pub fn solve<A, P>(
        &self,
        a: &A,
        precond: &P,
        b: &[f64],
        x: &mut [f64],
        ws: &mut CgWorkspace,
    ) -> Result<CgReport, SolverError>
    where
        A: LinearOperator + ?Sized,
        P: Preconditioner + ?Sized,
    {
        self.solve_checked(a, precond, b, x, ws, |_, _| Checkpoint::Stop)
    }

    /// As [`solve`](Self::solve), but each time the true residual meets the current relative
    /// tolerance (first [`CgSettings::rel_tol`]) `check(x, report)` decides whether to stop
    /// there or to carry on to a tighter tolerance. Carrying on continues the same CG
    /// iteration from the true residual, so a sequence of tolerances costs about what one
    /// solve to the last of them costs; restarting CG for each would rebuild the Krylov
    /// space every time.
    ///
    /// Use it when the accuracy a caller needs shows only in the solution, e.g. the
    /// fracture loop tightening until its decision no longer changes. `check` is called at
    /// least once on success (for a zero right-hand side once, at `x = 0`); the returned
    /// report is the one of the last call.
    ///
    /// ```
    /// use nalgebra_sparse::{CooMatrix, CsrMatrix};
    /// use solver::{CgSettings, CgWorkspace, Checkpoint, ConjugateGradient, Jacobi};
    ///
    /// let n = 50;
    /// let mut coo = CooMatrix::new(n, n);
    /// for i in 0..n {
    ///     coo.push(i, i, 2.5);
    ///     if i + 1 < n {
    ///         coo.push(i, i + 1, -1.0);
    ///         coo.push(i + 1, i, -1.0);
    ///     }
    /// }
    /// let a = CsrMatrix::from(&coo);
    /// let (b, mut x, mut ws) = (vec![1.0; n], vec![0.0; n], CgWorkspace::new(n));
    /// let cg = ConjugateGradient::new(CgSettings { rel_tol: 1e-4, ..CgSettings::default() });
    /// let mut seen = Vec::new();
    /// let report = cg.solve_checked(&a, &Jacobi::new(&a)?, &b, &mut x, &mut ws, |_, r| {
    ///     seen.push(r.relative_residual);
    ///     if seen.len() < 3 { Checkpoint::Tighten(r.relative_residual * 1e-3) } else { Checkpoint::Stop }
    /// })?;
    /// assert_eq!(seen.len(), 3);
    /// assert!(report.relative_residual <= 1e-10);
    /// # Ok::<(), solver::SolverError>(())
    /// ```
    ///
    /// # Errors
    /// As [`solve`](Self::solve); also [`SolverError::InvalidSettings`] for a tightened
    /// tolerance that is negative or not finite.
    pub fn solve_checked<A, P, F>(
        &self,
        a: &A,
        precond: &P,
        b: &[f64],
        x: &mut [f64],
        ws: &mut CgWorkspace,
        mut check: F,
    ) -> Result<CgReport, SolverError>
    where
        A: LinearOperator + ?Sized,
        P: Preconditioner + ?Sized,
        F: FnMut(&[f64], &CgReport) -> Checkpoint,
    {
        let n = a.dim();
        check_len(n, b.len())?;
        check_len(n, x.len())?;
        check_len(n, ws.dim())?;
        if let Some(m) = precond.dim() {
            check_len(n, m)?;
        }
        let CgSettings { rel_tol, max_iter } = self.settings;
        if !(rel_tol >= 0.0 && rel_tol.is_finite()) {
            return Err(SolverError::InvalidSettings {
                reason: "rel_tol must be finite and non-negative",
            });
        }

        let rhs_norm = vector::norm(b);
        if !rhs_norm.is_finite() {
            return Err(SolverError::NonFinite { iterations: 0 });
        }
        let CgWorkspace { r, z, p, q } = ws;
        if rhs_norm == 0.0 {
            x.fill(0.0);
            r.fill(0.0);
            let rep = CgReport {
                iterations: 0,
                residual_norm: 0.0,
                rhs_norm,
                relative_residual: 0.0,
                restarts: 0,
            };
            let _exact = check(x, &rep); // no tighter tolerance can improve x = 0
            return Ok(rep);
        }
        let mut tol = rel_tol * rhs_norm;
        let report = |iterations, residual_norm, restarts| CgReport {
            iterations,
            residual_norm,
            rhs_norm,
            relative_residual: residual_norm / rhs_norm,
            restarts,
        };
        // At an iterate meeting `tol`: `Ok(true)` to stop, `Ok(false)` to go on to the
        // tightened `tol` (asked again at once while the iterate already meets it).
        let mut accept = |x: &[f64], rep: CgReport, tol: &mut f64| -> Result<bool, SolverError> {
            loop {
                match check(x, &rep) {
                    Checkpoint::Stop => return Ok(true),
                    Checkpoint::Tighten(t) => {
                        if !(t >= 0.0 && t.is_finite()) {
                            return Err(SolverError::InvalidSettings {
                                reason: "a tightened tolerance must be finite and non-negative",
                            });
                        }
                        *tol = t * rhs_norm;
                        if rep.residual_norm == 0.0 {
                            return Ok(true); // exact: nothing left to gain
                        }
                        if rep.residual_norm > *tol {
                            return Ok(false);
                        }
                    }
                }
            }
        };

        // r = b − A x (true residual of the initial guess).
        let mut residual_norm = true_residual(a, b, x, r);
        if !residual_norm.is_finite() {
            return Err(SolverError::NonFinite { iterations: 0 });
        }
        if residual_norm <= tol && accept(x, report(0, residual_norm, 0), &mut tol)? {
            return Ok(report(0, residual_norm, 0));
        }

        let mut iterations = 0;
        let mut restarts = 0;
        loop {
            // (Re)start from the residual currently in r.
            precond.apply(r, z);
            let mut rz = vector::dot(r, z);
            check_positive(rz, "rᵀz", iterations)?;
            vector::copy(z, p);

            loop {
                if iterations >= max_iter {
                    let residual_norm = true_residual(a, b, x, r);
                    if !residual_norm.is_finite() {
                        return Err(SolverError::NonFinite { iterations });
                    }
                    let rep = report(iterations, residual_norm, restarts);
                    if residual_norm <= tol && accept(x, rep, &mut tol)? {
                        return Ok(rep);
                    }
                    return Err(SolverError::NotConverged {
                        iterations,
                        relative_residual: residual_norm / rhs_norm,
                    });
                }
                iterations += 1;

                a.apply(p, q);
                let pq = vector::dot(p, q);
                check_positive(pq, "pᵀAp", iterations)?;
                let alpha = rz / pq;
                let rr = vector::cg_update(alpha, p, q, x, r);
                if !rr.is_finite() {
                    return Err(SolverError::NonFinite { iterations });
                }

                if rr.sqrt() <= tol {
                    // Recursive residual says converged: check the true one.
                    residual_norm = true_residual(a, b, x, r);
                    if !residual_norm.is_finite() {
                        return Err(SolverError::NonFinite { iterations });
                    }
                    if residual_norm > tol {
                        restarts += 1;
                        break; // restart from the true residual now in r
                    }
                    let rep = report(iterations, residual_norm, restarts);
                    if accept(x, rep, &mut tol)? {
                        return Ok(rep);
                    }
                    // Tightened: carry on from the true residual now in r.
                }

                precond.apply(r, z);
                let rz_new = vector::dot(r, z);
                check_positive(rz_new, "rᵀz", iterations)?;
                let beta = rz_new / rz;
                rz = rz_new;
                vector::xpby(z, beta, p);
            }
        }
    }
}

/// `r ← b − A x`, returning `‖r‖₂`.
fn true_residual<A: LinearOperator + ?Sized>(a: &A, b: &[f64], x: &[f64], r: &mut [f64]) -> f64 {
    a.apply(x, r);
    vector::sub_from(b, r);
    vector::norm(r)
}

fn check_len(expected: usize, found: usize) -> Result<(), SolverError> {
    if expected == found {
        Ok(())
    } else {
        Err(SolverError::DimensionMismatch { expected, found })
    }
}

fn check_positive(
    value: f64,
    quantity: &'static str,
    iterations: usize,
) -> Result<(), SolverError> {
    if value.is_nan() || value.is_infinite() {
        Err(SolverError::NonFinite { iterations })
    } else if value <= 0.0 {
        Err(SolverError::Breakdown {
            iterations,
            quantity,
            value,
        })
    } else {
        Ok(())
    }
}
