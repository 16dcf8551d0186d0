//! Shared helpers: independent reference computations and random profiles.

use std::f64::consts::PI;

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Seeded generator used by all randomised tests.
pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// Asserts `|a - b| <= tol * max(1, |b|)`.
#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64) {
    let scale = b.abs().max(1.0);
    assert!(
        (a - b).abs() <= tol * scale,
        "{a} != {b} (difference {}, tolerance {tol})",
        (a - b).abs()
    );
}

/// Detrended population variance by a brute-force solve of the 2×2 normal
/// equations with raw (uncentred) sums and Cramer's rule, written
/// independently of the crate's centred implementation.
pub fn brute_force_detrended_variance(h: &[f64]) -> f64 {
    let n = h.len() as f64;
    let (mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for (i, &v) in h.iter().enumerate() {
        let x = i as f64;
        sx += x;
        sxx += x * x;
        sy += v;
        sxy += x * v;
    }
    // [n  sx ] [c]   [sy ]
    // [sx sxx] [b] = [sxy]
    let det = n * sxx - sx * sx;
    let (c, b) = if det == 0.0 {
        (sy / n, 0.0)
    } else {
        ((sy * sxx - sx * sxy) / det, (n * sxy - sx * sy) / det)
    };
    h.iter()
        .enumerate()
        .map(|(i, &v)| {
            let r = v - c - b * i as f64;
            r * r
        })
        .sum::<f64>()
        / n
}

/// A standard normal deviate (Box–Muller).
pub fn gaussian(rng: &mut impl RngExt) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // in (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Brownian random walk of `n` sites (H = 0.5) with Gaussian steps.
pub fn random_walk(rng: &mut impl RngExt, n: usize) -> Vec<f64> {
    let mut h = 0.0;
    (0..n)
        .map(|_| {
            h += gaussian(rng);
            h
        })
        .collect()
}

/// In-place radix-2 FFT with the `+i` sign (unnormalised inverse transform):
/// `z_j ← Σ_k z_k exp(+2πi jk/n)`. `n` must be a power of two.
pub fn inverse_fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        for k in 0..half {
            let ang = 2.0 * PI * k as f64 / len as f64;
            let (wr, wi) = (ang.cos(), ang.sin());
            for start in (0..n).step_by(len) {
                let (a, b) = (start + k, start + k + half);
                let vr = re[b] * wr - im[b] * wi;
                let vi = re[b] * wi + im[b] * wr;
                re[b] = re[a] - vr;
                im[b] = im[a] - vi;
                re[a] += vr;
                im[a] += vi;
            }
        }
        len <<= 1;
    }
}

/// Periodic self-affine profile of `n` (power of two) sites by Fourier
/// synthesis: `h_j = Σ_{k=1}^{n/2-1} k^{-(H+1/2)} cos(2π kj/n + φ_k)` with
/// uniformly random phases φ_k, so the power spectrum falls as
/// `k^{-(2H+1)}` and windows of length `l ≪ n` have `W ~ l^H`.
pub fn fourier_profile(rng: &mut impl RngExt, n: usize, hurst: f64) -> Vec<f64> {
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    for k in 1..n / 2 {
        let amp = (k as f64).powf(-(hurst + 0.5));
        let phase = 2.0 * PI * rng.random::<f64>();
        re[k] = amp * phase.cos();
        im[k] = amp * phase.sin();
    }
    inverse_fft(&mut re, &mut im);
    re
}

#[test]
fn fft_matches_naive_dft() {
    let mut r = rng(7);
    let n = 64;
    let re0: Vec<f64> = (0..n).map(|_| gaussian(&mut r)).collect();
    let im0: Vec<f64> = (0..n).map(|_| gaussian(&mut r)).collect();
    let (mut re, mut im) = (re0.clone(), im0.clone());
    inverse_fft(&mut re, &mut im);
    for j in 0..n {
        let (mut sr, mut si) = (0.0, 0.0);
        for k in 0..n {
            let ang = 2.0 * PI * (j * k) as f64 / n as f64;
            sr += re0[k] * ang.cos() - im0[k] * ang.sin();
            si += re0[k] * ang.sin() + im0[k] * ang.cos();
        }
        assert_close(re[j], sr, 1e-10);
        assert_close(im[j], si, 1e-10);
    }
}

#[test]
fn brute_force_reference_is_sane() {
    // h = 1, 0, 1: mean 2/3, no slope, residuals 1/3, -2/3, 1/3.
    assert_close(
        brute_force_detrended_variance(&[1.0, 0.0, 1.0]),
        2.0 / 9.0,
        1e-15,
    );
    assert_close(
        brute_force_detrended_variance(&[3.0, 5.0, 7.0, 9.0]),
        0.0,
        1e-12,
    );
}
