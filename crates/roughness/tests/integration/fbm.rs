//! Exact fractional Brownian motion by Davies–Harte circulant embedding.
//!
//! Fractional Gaussian noise of Hurst exponent H has covariance
//! γ(k) = ½(|k+1|^2H − 2|k|^2H + |k−1|^2H). Embedded in a circulant of size
//! 2N (first row γ(0) … γ(N), γ(N−1) … γ(1)), its eigenvalues λ are the DFT of
//! that row and are non-negative for fGn (Craigmile 2003). With complex
//! Gaussian Z, Y = Σ_k √(λ_k/2N) Z_k e^(2πi jk/2N) has E[Y_j Ȳ_l] = 2γ(j − l)
//! and E[Y_j Y_l] = 0, so Re Y and Im Y (j < N) are two independent exact fGn
//! samples. Their cumulative sums, starting at 0, are exact fBm: every
//! increment h(i+ℓ) − h(i) has variance ℓ^2H.

use rand::RngExt;

use crate::common::{gaussian, inverse_fft};

/// `count` independent fBm profiles of `points` points (power-of-two
/// `points`), h(0) = 0, unit variance of single steps.
pub fn fbm_profiles(
    rng: &mut impl RngExt,
    hurst: f64,
    points: usize,
    count: usize,
) -> Vec<Vec<f64>> {
    // fGn of N = points increments (the first points − 1 are used).
    let n = points;
    let m = 2 * n;
    let gamma = |k: f64| {
        let t = 2.0 * hurst;
        0.5 * ((k + 1.0).abs().powf(t) - 2.0 * k.abs().powf(t) + (k - 1.0).abs().powf(t))
    };
    let mut re: Vec<f64> = (0..m)
        .map(|j| gamma(if j <= n { j } else { m - j } as f64))
        .collect();
    let mut im = vec![0.0; m];
    inverse_fft(&mut re, &mut im); // symmetric real row: λ is real
    let sqrt_lambda: Vec<f64> = re
        .iter()
        .map(|&l| {
            assert!(l > -1e-9 * m as f64, "circulant eigenvalue {l} < 0");
            (l.max(0.0) / m as f64).sqrt()
        })
        .collect();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let mut yr = vec![0.0; m];
        let mut yi = vec![0.0; m];
        for k in 0..m {
            yr[k] = sqrt_lambda[k] * gaussian(rng);
            yi[k] = sqrt_lambda[k] * gaussian(rng);
        }
        inverse_fft(&mut yr, &mut yi);
        for noise in [&yr, &yi] {
            if out.len() < count {
                let mut h = Vec::with_capacity(points);
                let mut s = 0.0;
                h.push(0.0);
                for &v in &noise[..points - 1] {
                    s += v;
                    h.push(s);
                }
                out.push(h);
            }
        }
    }
    out
}

#[test]
fn fbm_increments_have_the_exact_variance() {
    // Sample variance of h(i+ℓ) − h(i) over 1000 profiles against ℓ^2H: the
    // generator, not the crate, is checked here (plain loops).
    let mut r = crate::common::rng(5);
    for hurst in [0.3, 0.8] {
        let profiles = fbm_profiles(&mut r, hurst, 256, 1000);
        for l in [1usize, 7, 64] {
            let mut s2 = 0.0;
            let mut count = 0.0;
            for p in &profiles {
                for i in 0..256 - l {
                    let d = p[i + l] - p[i];
                    s2 += d * d;
                    count += 1.0;
                }
            }
            let ratio = s2 / count / (l as f64).powf(2.0 * hurst);
            assert!((ratio - 1.0).abs() < 0.05, "H {hurst} ℓ {l}: ratio {ratio}");
        }
    }
}
