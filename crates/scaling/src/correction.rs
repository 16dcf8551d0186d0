//! Fit with a correction to scaling, `W = A·L^ζ·(1 + B/L)`, by weighted least squares in ln W.
//!
//! Model: `ln W = a + ζ ln L + ln(1 + B/L)`, `a = ln A`, parameters `p = (a, ζ, B)` with
//! `B > −L_min` (so `1 + B/L > 0` at every fitted size). Weights `1/σ²`, `σ = se(W)/W` (the
//! delta-method error of ln W). Minimised by Levenberg–Marquardt (Marquardt's scaling
//! `λ·diag(JᵀWJ)`), started from each of a grid of `B` values (where the model is linear in
//! `(a, ζ)`: a straight-line fit of `ln W − ln(1 + B/L)`), keeping the lowest χ²: χ² is flat
//! along B and can have a second, local minimum at large B.
//!
//! Errors: the covariance `C = (JᵀWJ)⁻¹` at the minimum, *unscaled* (it trusts the input
//! errors: `zeta_err = √C_ζζ`); the `_scaled` errors multiply by √(χ²/dof); `dof = n − 3`.
//! With fewer than 4 sizes there is no degree of freedom left and the fit is refused.
//!
//! Why: the local slopes of small lattices drift (edge effects); the leading analytic
//! correction `1 + B/L` is the standard way to see whether the drift extrapolates to the
//! paper's exponent. Reference: e.g. M. E. J. Newman and G. T. Barkema, *Monte Carlo Methods
//! in Statistical Physics* (1999), §8.3 (corrections to scaling); K. Levenberg (1944),
//! D. W. Marquardt (1963).
//!
//! ```
//! use scaling::{CorrectionDatum, correction_fit};
//! let data: Vec<CorrectionDatum> = [8.0, 12.0, 16.0, 24.0].iter()
//!     .map(|&l| CorrectionDatum { l, w: 0.3 * l.powf(0.6) * (1.0 - 2.0 / l), sigma: 0.01 }).collect();
//! let s = correction_fit(&data).unwrap();
//! assert!((s.zeta - 0.6).abs() < 1e-8 && (s.b + 2.0).abs() < 1e-6);
//! ```

use roughness::{SizePoint, fit_power_law_weighted};

/// One fitted size: `L`, `W` and the error `σ` of ln W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectionDatum {
    /// Size.
    pub l: f64,
    /// Width.
    pub w: f64,
    /// Error of ln W.
    pub sigma: f64,
}

/// The minimum found by [`correction_fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectionSolution {
    /// `ln A`.
    pub ln_a: f64,
    /// Exponent.
    pub zeta: f64,
    /// Correction amplitude.
    pub b: f64,
    /// Unscaled covariance `(JᵀWJ)⁻¹` of `(a, ζ, B)`.
    pub covariance: [[f64; 3]; 3],
    /// Weighted sum of squared residuals of ln W.
    pub chi2: f64,
    /// `n − 3`.
    pub dof: usize,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
}

/// Why there is no correction-to-scaling fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CorrectionRefusal {
    /// Fewer than 4 sizes.
    #[error("not enough sizes ({0} with errors; 3 parameters need at least 4)")]
    TooFewSizes(usize),
    /// A size, width or error that is not positive and finite.
    #[error("a size has a non-positive W or error")]
    BadInput,
    /// `JᵀWJ` is singular (sizes too close to tell the three parameters apart).
    #[error("the normal matrix is singular")]
    Singular,
    /// No convergence within [`CORRECTION_MAX_ITERATIONS`].
    #[error("no convergence in {} iterations", CORRECTION_MAX_ITERATIONS)]
    NoConvergence,
}

/// Iteration limit of Levenberg–Marquardt.
pub const CORRECTION_MAX_ITERATIONS: usize = 500;

/// Starting values of `B / L_min` tried (the model is linear in `(a, ζ)` at fixed B).
const START_B: [f64; 16] = [
    -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0,
];

/// Residuals `(y − f)/σ`, Jacobian rows `∂f/∂p / σ` and χ² at `p`; `None` if `1 + B/L ≤ 0`.
fn evaluate(data: &[CorrectionDatum], p: [f64; 3]) -> Option<(Vec<f64>, Vec<[f64; 3]>, f64)> {
    let mut r = Vec::with_capacity(data.len());
    let mut j = Vec::with_capacity(data.len());
    for d in data {
        let c = 1.0 + p[2] / d.l;
        if !c.is_finite() || c <= 0.0 {
            return None;
        }
        let f = p[0] + p[1] * d.l.ln() + c.ln();
        r.push((d.w.ln() - f) / d.sigma);
        j.push([
            1.0 / d.sigma,
            d.l.ln() / d.sigma,
            1.0 / ((d.l + p[2]) * d.sigma),
        ]);
    }
    let chi2 = r.iter().map(|x| x * x).sum();
    Some((r, j, chi2))
}

/// Inverse of a 3×3 matrix by Gauss–Jordan elimination with partial pivoting; `None` if a
/// pivot is below 1e-14 of the largest entry.
fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let scale = m.iter().flatten().fold(0.0f64, |a, &x| a.max(x.abs()));
    if !scale.is_finite() || scale <= 0.0 {
        return None;
    }
    let mut a = m;
    let mut inv = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for col in 0..3 {
        let pivot = (col..3).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for k in 0..3 {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for row in 0..3 {
            if row != col {
                let f = a[row][col];
                for k in 0..3 {
                    a[row][k] -= f * a[col][k];
                    inv[row][k] -= f * inv[col][k];
                }
            }
        }
    }
    Some(inv)
}

/// `JᵀJ` and `Jᵀr` (the rows are already divided by σ).
fn normal_equations(r: &[f64], j: &[[f64; 3]]) -> ([[f64; 3]; 3], [f64; 3]) {
    let mut n = [[0.0; 3]; 3];
    let mut g = [0.0; 3];
    for (ri, ji) in r.iter().zip(j) {
        for a in 0..3 {
            g[a] += ji[a] * ri;
            for b in 0..3 {
                n[a][b] += ji[a] * ji[b];
            }
        }
    }
    (n, g)
}

/// The starts: for each grid value of B, the straight-line fit of `ln W − ln(1 + B/L)`
/// against ln L (the exact minimum at that B).
fn starts(data: &[CorrectionDatum]) -> Vec<[f64; 3]> {
    let l_min = data.iter().map(|d| d.l).fold(f64::INFINITY, f64::min);
    START_B
        .iter()
        .filter_map(|t| {
            let b = t * l_min;
            let points: Vec<SizePoint> = data
                .iter()
                .map(|d| {
                    let w = d.w / (1.0 + b / d.l);
                    SizePoint::new(d.l, w, d.sigma * w)
                })
                .collect();
            let f = fit_power_law_weighted(&points, ..).ok()?;
            Some([f.intercept, f.zeta, b])
        })
        .collect()
}

/// Fits `W = A·L^ζ·(1 + B/L)` to `data` (distinct sizes): Levenberg–Marquardt from every
/// start of the B grid, the lowest χ² kept (χ² along B is flat and can have a second, local
/// minimum at large B).
pub fn correction_fit(data: &[CorrectionDatum]) -> Result<CorrectionSolution, CorrectionRefusal> {
    if data.len() < 4 {
        return Err(CorrectionRefusal::TooFewSizes(data.len()));
    }
    if data
        .iter()
        .any(|d| !(d.l > 0.0 && d.w > 0.0 && d.sigma > 0.0 && (d.l * d.w * d.sigma).is_finite()))
    {
        return Err(CorrectionRefusal::BadInput);
    }
    let mut best: Option<CorrectionSolution> = None;
    let mut refusal = CorrectionRefusal::Singular;
    for p in starts(data) {
        match minimise(data, p) {
            Ok(s) => {
                if best.is_none_or(|b| s.chi2 < b.chi2) {
                    best = Some(s);
                }
            }
            Err(e) => refusal = e,
        }
    }
    best.ok_or(refusal)
}

/// Levenberg–Marquardt from `p`.
fn minimise(
    data: &[CorrectionDatum],
    mut p: [f64; 3],
) -> Result<CorrectionSolution, CorrectionRefusal> {
    let (mut r, mut j, mut chi2) = evaluate(data, p).ok_or(CorrectionRefusal::BadInput)?;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    loop {
        if iterations == CORRECTION_MAX_ITERATIONS {
            return Err(CorrectionRefusal::NoConvergence);
        }
        iterations += 1;
        let (n, g) = normal_equations(&r, &j);
        let converged;
        loop {
            let mut damped = n;
            for k in 0..3 {
                damped[k][k] += lambda * n[k][k];
            }
            let inv = invert3(damped).ok_or(CorrectionRefusal::Singular)?;
            let step: [f64; 3] = std::array::from_fn(|a| (0..3).map(|b| inv[a][b] * g[b]).sum());
            let trial = std::array::from_fn(|k| p[k] + step[k]);
            match evaluate(data, trial) {
                Some((r2, j2, chi2_new)) if chi2_new <= chi2 => {
                    let small = (0..3).all(|k| step[k].abs() <= 1e-10 * (p[k].abs() + 1e-3));
                    (p, r, j, chi2) = (trial, r2, j2, chi2_new);
                    lambda = (lambda / 10.0).max(1e-12);
                    converged = small;
                    break;
                }
                _ => {
                    lambda *= 10.0;
                    if lambda > 1e16 {
                        // No step lowers χ²: at the minimum to rounding.
                        converged = true;
                        break;
                    }
                }
            }
        }
        if converged {
            break;
        }
    }
    let (n, _) = normal_equations(&r, &j);
    let covariance = invert3(n).ok_or(CorrectionRefusal::Singular)?;
    Ok(CorrectionSolution {
        ln_a: p[0],
        zeta: p[1],
        b: p[2],
        covariance,
        chi2,
        dof: data.len() - 3,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    const SIZES: [f64; 6] = [8.0, 10.0, 12.0, 16.0, 20.0, 24.0];

    fn model(a: f64, zeta: f64, b: f64, sigma: f64) -> Vec<CorrectionDatum> {
        SIZES
            .iter()
            .map(|&l| CorrectionDatum {
                l,
                w: a * l.powf(zeta) * (1.0 + b / l),
                sigma,
            })
            .collect()
    }

    #[test]
    fn exact_data_recover_zeta_and_b() {
        for (zeta, b) in [
            (0.59, -2.5),
            (0.62, 3.0),
            (0.8, 0.0),
            (0.5, -6.0),
            (0.7, 12.0),
        ] {
            let s = correction_fit(&model(0.3, zeta, b, 0.01)).unwrap();
            assert!((s.zeta - zeta).abs() < 1e-8, "ζ {} vs {zeta}", s.zeta);
            assert!((s.b - b).abs() < 1e-6, "B {} vs {b}", s.b);
            assert!((s.ln_a.exp() - 0.3).abs() < 1e-8);
            assert!(s.chi2 < 1e-12, "χ² {}", s.chi2);
            assert_eq!(s.dof, 3);
        }
    }

    #[test]
    fn fewer_than_four_sizes_are_refused() {
        let data = model(0.3, 0.6, 1.0, 0.01);
        assert_eq!(
            correction_fit(&data[..3]),
            Err(CorrectionRefusal::TooFewSizes(3))
        );
        assert!(
            CorrectionRefusal::TooFewSizes(3)
                .to_string()
                .starts_with("not enough sizes")
        );
        assert!(correction_fit(&data[..4]).is_ok());
        let mut bad = data.clone();
        bad[1].sigma = 0.0;
        assert_eq!(correction_fit(&bad), Err(CorrectionRefusal::BadInput));
    }

    #[test]
    fn invert3_known_inverse() {
        let m = [[4.0, 7.0, 2.0], [3.0, 6.0, 1.0], [2.0, 5.0, 3.0]];
        let inv = invert3(m).unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let p: f64 = (0..3).map(|k| m[a][k] * inv[k][b]).sum();
                assert!((p - f64::from(a == b)).abs() < 1e-13);
            }
        }
        assert!(invert3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]).is_none());
    }

    /// The covariance errors are the spread of the fitted parameters over many data sets
    /// with Gaussian noise of the stated σ (small, so the fit is in its linear regime), and
    /// χ²/dof averages to 1.
    #[test]
    fn covariance_errors_match_monte_carlo_spread() {
        let (zeta, b, sigma) = (0.6, -2.0, 0.002);
        let truth = model(0.3, zeta, b, sigma);
        let reference = correction_fit(&truth).unwrap();
        let mut g = Xoshiro256PlusPlus::seed_from_u64(2014);
        let mut gauss = || {
            let (u, v): (f64, f64) = (g.random_range(f64::EPSILON..1.0), g.random_range(0.0..1.0));
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        let (mut zetas, mut bs, mut chi2) = (Vec::new(), Vec::new(), 0.0);
        let runs = 2000;
        for _ in 0..runs {
            let noisy: Vec<CorrectionDatum> = truth
                .iter()
                .map(|d| CorrectionDatum {
                    w: d.w * (sigma * gauss()).exp(),
                    ..*d
                })
                .collect();
            let s = correction_fit(&noisy).unwrap();
            zetas.push(s.zeta);
            bs.push(s.b);
            chi2 += s.chi2 / s.dof as f64;
        }
        let sd = |v: &[f64]| crate::bootstrap::std_dev(v).unwrap();
        let (zeta_err, b_err) = (
            reference.covariance[1][1].sqrt(),
            reference.covariance[2][2].sqrt(),
        );
        assert!(
            (sd(&zetas) / zeta_err - 1.0).abs() < 0.1,
            "{} vs {zeta_err}",
            sd(&zetas)
        );
        assert!(
            (sd(&bs) / b_err - 1.0).abs() < 0.1,
            "{} vs {b_err}",
            sd(&bs)
        );
        assert!((chi2 / runs as f64 - 1.0).abs() < 0.1);
    }
}
