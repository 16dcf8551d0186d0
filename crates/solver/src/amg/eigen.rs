//! Estimate of the largest eigenvalue of `D⁻¹A` by a few Lanczos steps (run as
//! block-Jacobi preconditioned conjugate gradients), from a fixed pseudo-random start.

use nalgebra_sparse::CsrMatrix;

use super::blocks::{BlockInverse, Blocks};
use super::par;
use crate::error::SolverError;
use crate::vector;

/// A deterministic pseudo-random value in `[−1, 1)` for index `i` (SplitMix64).
pub(crate) fn pseudo_random(i: usize) -> f64 {
    let mut z = (i as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// `λ_max(D⁻¹A)` on the free subspace, estimated by `steps` Lanczos steps: the largest Ritz
/// value, a lower bound of the true one (apply a safety factor before use). Costs `steps`
/// applications of `a`.
pub(crate) fn lambda_max(
    a: &CsrMatrix<f64>,
    dinv: &BlockInverse,
    blocks: &Blocks,
    free: Option<&[bool]>,
    steps: usize,
) -> Result<f64, SolverError> {
    let n = a.nrows();
    let mut r: Vec<f64> = (0..n)
        .map(|i| {
            if free.is_none_or(|f| f[i]) {
                pseudo_random(i)
            } else {
                0.0
            }
        })
        .collect();
    let mut z = vec![0.0; n];
    let mut q = vec![0.0; n];
    dinv.apply(blocks, &r, &mut z);
    let mut p = z.clone();
    let mut rz = vector::dot(&r, &z);
    if rz == 0.0 {
        // Nothing free (or an empty level): any positive value will do.
        return Ok(1.0);
    }
    let rz0 = rz;
    let mut alphas = Vec::with_capacity(steps);
    let mut betas = Vec::with_capacity(steps);
    for _ in 0..steps {
        par::matvec(a, &p, &mut q);
        let pq = vector::dot(&p, &q);
        if !pq.is_finite() {
            return Err(SolverError::NonFinite { iterations: 0 });
        }
        if pq <= 0.0 {
            return Err(SolverError::NotPositiveDefinite {
                dof: None,
                pivot_ratio: None,
            });
        }
        let alpha = rz / pq;
        vector::axpy(-alpha, &q, &mut r);
        dinv.apply(blocks, &r, &mut z);
        let rz_new = vector::dot(&r, &z);
        let beta = rz_new / rz;
        alphas.push(alpha);
        betas.push(beta);
        if rz_new.is_nan() || rz_new <= 1e-28 * rz0 {
            break; // Krylov space exhausted (or converged)
        }
        vector::xpby(&z, beta, &mut p);
        rz = rz_new;
    }
    // Lanczos tridiagonal from the CG coefficients.
    let m = alphas.len();
    let diag: Vec<f64> = (0..m)
        .map(|j| {
            1.0 / alphas[j]
                + if j > 0 {
                    betas[j - 1] / alphas[j - 1]
                } else {
                    0.0
                }
        })
        .collect();
    let off: Vec<f64> = (0..m.saturating_sub(1))
        .map(|j| betas[j].max(0.0).sqrt() / alphas[j])
        .collect();
    Ok(largest_eigenvalue(&diag, &off))
}

/// Largest eigenvalue of the symmetric tridiagonal matrix (`diag`, `off`) by bisection on the
/// Sturm sequence.
pub(crate) fn largest_eigenvalue(diag: &[f64], off: &[f64]) -> f64 {
    let m = diag.len();
    if m == 0 {
        return 1.0;
    }
    let mut hi = f64::MIN;
    let mut lo = f64::MAX;
    for j in 0..m {
        let radius =
            if j > 0 { off[j - 1].abs() } else { 0.0 } + if j + 1 < m { off[j].abs() } else { 0.0 };
        hi = hi.max(diag[j] + radius);
        lo = lo.min(diag[j] - radius);
    }
    // Number of eigenvalues below x.
    let below = |x: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for j in 0..m {
            let o2 = if j > 0 { off[j - 1] * off[j - 1] } else { 0.0 };
            d = diag[j] - x - if j > 0 { o2 / d } else { 0.0 };
            if d == 0.0 {
                d = -f64::EPSILON * (x.abs() + 1.0);
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) == m {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-14 * hi.abs() {
            break;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_eigenvalue() {
        // [[2, 1], [1, 2]] has eigenvalues 1 and 3.
        let l = largest_eigenvalue(&[2.0, 2.0], &[1.0]);
        assert!((l - 3.0).abs() < 1e-12, "{l}");
        // 1D Laplacian of size 5: 2 + 2 cos(π/6).
        let l = largest_eigenvalue(&[2.0; 5], &[-1.0; 4]);
        let exact = 2.0 + 2.0 * (std::f64::consts::PI / 6.0).cos();
        assert!((l - exact).abs() < 1e-12, "{l} vs {exact}");
    }

    #[test]
    fn pseudo_random_is_in_range() {
        for i in 0..1000 {
            let v = pseudo_random(i);
            assert!((-1.0..1.0).contains(&v));
        }
    }
}
