//! Bootstrap over samples: resampled `W(L)` at one size, reproducible from a fixed seed.
//!
//! Contract: [`resample_w`] draws `resamples` bootstrap ensembles from the samples' squared
//! widths `W²` (each ensemble: `n` draws with replacement out of the `n` samples) and returns
//! `W* = √(mean of the drawn W²)` for each, in draw order. The generator
//! (`Xoshiro256PlusPlus`) is seeded by [`size_seed`] from the report's seed, the disorder and
//! the size only, so each size is resampled independently of the others and adding a size or
//! a disorder leaves the resamples of the existing ones unchanged. A statistic of several sizes
//! (a local slope, a fit) evaluated on resample `b` of every size is one bootstrap replicate of
//! it; its bootstrap error is the standard deviation of the replicates ([`std_dev`], divisor
//! `B − 1`).
//!
//! Why: the delta-method error of `W` (`roughness::Ensemble::w_err`) assumes the sample mean
//! of `W²` is normal; the bootstrap does not, and it propagates through the non-linear local
//! slopes and fits without linearising them. With one sample the bootstrap is impossible
//! (every resample is the sample itself) and [`resample_w`] returns `None`.
//!
//! Reference: B. Efron and R. Tibshirani, *An Introduction to the Bootstrap* (1993), ch. 6.
//!
//! ```
//! use scaling::{DEFAULT_SEED, resample_w, size_seed};
//! let w = resample_w(&[0.8, 1.0, 1.3], 1000, size_seed(DEFAULT_SEED, 4.0, 12)).unwrap();
//! assert_eq!(w.len(), 1000);
//! ```

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::rng::splitmix64;

/// Default number of bootstrap resamples.
pub const DEFAULT_RESAMPLES: usize = 1000;

/// Default root of the bootstrap seeds (any fixed value; fixed so the report is reproducible).
pub const DEFAULT_SEED: u64 = 20_141_068;

/// The seed of size `l` at disorder `d` (`-0.0` counts as `0.0`).
pub fn size_seed(seed: u64, d: f64, l: usize) -> u64 {
    let d = if d == 0.0 { 0.0 } else { d };
    splitmix64(splitmix64(splitmix64(seed) ^ d.to_bits()) ^ l as u64)
}

/// `resamples` bootstrap values of `W = √⟨W²⟩` from the samples' `w2`; `None` with fewer
/// than two samples or no resamples.
pub fn resample_w(w2: &[f64], resamples: usize, seed: u64) -> Option<Vec<f64>> {
    let n = w2.len();
    if n < 2 || resamples == 0 {
        return None;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    Some(
        (0..resamples)
            .map(|_| {
                let sum: f64 = (0..n).map(|_| w2[rng.random_range(0..n)]).sum();
                (sum / n as f64).sqrt()
            })
            .collect(),
    )
}

/// Sample standard deviation (divisor `n − 1`); `None` with fewer than two values or any
/// non-finite one.
pub fn std_dev(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    Some((ss / (n - 1) as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` squared widths with mean ≈ 1 and a spread, from a fixed generator.
    fn synthetic_w2(n: usize, seed: u64) -> Vec<f64> {
        let mut g = Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n).map(|_| g.random_range(0.2..1.8)).collect()
    }

    #[test]
    fn same_seed_same_numbers_other_seed_others() {
        let w2 = synthetic_w2(50, 1);
        let a = resample_w(&w2, 200, size_seed(7, 4.0, 12)).unwrap();
        let b = resample_w(&w2, 200, size_seed(7, 4.0, 12)).unwrap();
        assert_eq!(a, b);
        let c = resample_w(&w2, 200, size_seed(7, 4.0, 14)).unwrap();
        assert_ne!(a, c);
        assert_ne!(size_seed(7, 2.0, 12), size_seed(7, 4.0, 12));
        assert_eq!(size_seed(7, 0.0, 12), size_seed(7, -0.0, 12));
    }

    #[test]
    fn one_sample_cannot_be_bootstrapped() {
        assert!(resample_w(&[1.0], 100, 3).is_none());
        assert!(resample_w(&[], 100, 3).is_none());
        assert!(resample_w(&[1.0, 2.0], 0, 3).is_none());
        assert!(std_dev(&[1.0]).is_none());
    }

    #[test]
    fn identical_samples_have_no_spread() {
        let w = resample_w(&[0.49; 10], 50, 5).unwrap();
        assert!(w.iter().all(|&x| (x - 0.7).abs() < 1e-15));
        assert!(std_dev(&w).unwrap() < 1e-15);
    }

    #[test]
    fn std_dev_known_value() {
        // 2, 4, 4, 4, 5, 5, 7, 9: sum of squared deviations 32, divisor 7.
        let s = std_dev(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert!((s - (32.0f64 / 7.0).sqrt()).abs() < 1e-14);
    }

    /// The bootstrap error of W matches the delta-method error (both estimate the same
    /// standard error for a large sample) and shrinks as 1/√N.
    #[test]
    fn error_matches_delta_method_and_shrinks_as_inverse_sqrt_n() {
        let mut errs = Vec::new();
        for n in [100, 400, 1600] {
            let w2 = synthetic_w2(n, 42 + n as u64);
            let boot = std_dev(&resample_w(&w2, 4000, size_seed(1, 2.0, n)).unwrap()).unwrap();
            let delta = roughness::Ensemble::from_w2(w2.iter().copied())
                .unwrap()
                .w_err()
                .unwrap();
            assert!(
                (boot / delta - 1.0).abs() < 0.08,
                "n = {n}: {boot} vs {delta}"
            );
            errs.push(boot);
        }
        for pair in errs.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!((ratio - 2.0).abs() < 0.25, "ratio {ratio}");
        }
    }
}
