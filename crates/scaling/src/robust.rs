//! A robust estimator of W(L) beside `⟨W²⟩^½`: the median of the samples' W, its bootstrap
//! error, its own ζ fit, and the paired test of whether the two ζ agree.
//!
//! Contract: [`robust_report`] takes, per size, the samples' W (in the order the analysis
//! reads them) and the sizes of the headline fit. For each size it draws the bootstrap
//! resamples exactly as [`crate::resample_w`] does (the same generator, seed and draws), so
//! resample `b` of the median and resample `b` of `⟨W²⟩^½` come from the same samples. ζ of
//! either estimator is the ordinary least-squares slope of ln W against ln L over the headline
//! fit's sizes that have at least [`MEDIAN_MIN_SAMPLES`] samples (unweighted: the two
//! estimators get the same fit, so their difference is the estimators' alone); its error, and
//! the error of the difference ζ_rms − ζ_median, are the standard deviations over the paired
//! bootstrap replicates. The two agree when the difference lies within twice its error.
//!
//! # Why a floor of samples per size
//! The difference of the two slopes is the slope of ln(⟨W²⟩^½/median) against ln L, and
//! that ratio depends on the number of samples n as well as on the distribution of W: with
//! two samples the median is their mean, so the ratio is close to 1 and its bootstrap error
//! close to 0, whatever the distribution. For a lognormal W with a relative spread of
//! 0.15–0.20 (the campaigns' at L ≥ 10) the expected ratio is 1.005–1.009 at n = 2,
//! 1.016–1.028 at n = 3 and 4, 1.018–1.033 at n = 6 and 1.020–1.036 at n = 10 (10⁵ simulated
//! sets per n). A size with few samples beside sizes with ten or more would bend the slope
//! of the ratio by its n alone; from six samples on that bias is at most 0.003 in the ratio
//! against ten. So the comparison leaves out the sizes with fewer than six samples and says
//! which ([`RobustReport::left_out`]); the median of every size is still listed.
//!
//! Why: where a few samples have a much larger W than the rest (a crack that steps between
//! planes, D = 1), those samples carry most of `⟨W²⟩`, and `⟨W²⟩^½` with its bootstrap error
//! can mislead; the median is not moved by them. The geometric mean exp⟨ln W⟩ was not chosen
//! because a flat crack has W = 0 (small sizes have them).
//!
//! ```
//! use scaling::{Settings, robust_report};
//!
//! // Six samples per size, each a power law of exponent 0.5 times a factor 0.8–1.2; L = 32
//! // has two samples only, too few for the comparison.
//! let factors = [0.8, 0.9, 0.95, 1.05, 1.1, 1.2];
//! let mut sizes: Vec<(usize, Vec<f64>)> = [8usize, 12, 16, 24]
//!     .iter()
//!     .map(|&l| (l, factors.iter().map(|f| f * (l as f64).sqrt()).collect()))
//!     .collect();
//! sizes.push((32, vec![0.9 * 32f64.sqrt(), 1.5 * 32f64.sqrt()]));
//! let r = robust_report(2.0, &sizes, &[8, 12, 16, 24, 32], &Settings::default());
//! assert!((r.zeta.unwrap() - 0.5).abs() < 1e-12);
//! assert!(r.difference.unwrap().abs() < 1e-12);
//! assert_eq!(r.window, [8, 12, 16, 24]);
//! assert_eq!(r.left_out, [(32, 2)]);
//! ```

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

use crate::analysis::Settings;
use crate::bootstrap::{size_seed, std_dev};

/// Fewest samples of a size in the median's fit and the comparison (module docs, "Why a floor
/// of samples per size").
pub const MEDIAN_MIN_SAMPLES: usize = 6;

/// Name of the robust estimator, as the report prints it.
pub const ROBUST_ESTIMATOR: &str = "median of W";

/// The median of one size's W.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustSize {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Median of the samples' W (the mean of the two middle values for an even count).
    pub w_median: f64,
    /// Its bootstrap standard error (`null` with one sample).
    pub w_median_err: Option<f64>,
}

/// The robust estimator of a disorder and its ζ beside the headline estimator's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustReport {
    /// [`ROBUST_ESTIMATOR`].
    pub estimator: String,
    /// Per size, ascending L.
    pub sizes: Vec<RobustSize>,
    /// The sizes fitted: the headline fit's with at least [`MEDIAN_MIN_SAMPLES`] samples.
    pub window: Vec<usize>,
    /// The headline fit's sizes left out for having fewer samples: (L, samples).
    pub left_out: Vec<(usize, usize)>,
    /// ζ of the median (least-squares slope of ln median W against ln L).
    pub zeta: Option<f64>,
    /// Its bootstrap error.
    pub zeta_err: Option<f64>,
    /// ζ of `⟨W²⟩^½` by the same unweighted fit (differs from the weighted headline ζ).
    pub zeta_rms: Option<f64>,
    /// `zeta_rms − zeta`.
    pub difference: Option<f64>,
    /// Bootstrap error of the difference (paired replicates).
    pub difference_err: Option<f64>,
    /// Whether |difference| ≤ 2 · difference_err.
    pub agree: Option<bool>,
}

/// The median of `values` (`NaN` when empty).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Paired bootstrap replicates of (`⟨W²⟩^½`, median W) of one size: the draws of
/// [`crate::resample_w`]; `None` with fewer than two samples or no resamples.
fn paired_replicates(w: &[f64], resamples: usize, seed: u64) -> Option<Vec<(f64, f64)>> {
    let n = w.len();
    if n < 2 || resamples == 0 {
        return None;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut drawn = vec![0.0; n];
    Some(
        (0..resamples)
            .map(|_| {
                let mut sum = 0.0;
                for x in drawn.iter_mut() {
                    *x = w[rng.random_range(0..n)];
                    sum += *x * *x;
                }
                ((sum / n as f64).sqrt(), median(&drawn))
            })
            .collect(),
    )
}

/// Least-squares slope of ln y against ln x; `None` with fewer than two points or a
/// non-positive y.
fn log_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() < 2 || y.iter().any(|&v| v.is_nan() || v <= 0.0) {
        return None;
    }
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The robust estimator of disorder `d` (module docs): `sizes` holds each size's samples' W,
/// `fitted` the sizes of the headline fit (of which those with fewer than
/// [`MEDIAN_MIN_SAMPLES`] samples are left out).
pub fn robust_report(
    d: f64,
    sizes: &[(usize, Vec<f64>)],
    fitted: &[usize],
    settings: &Settings,
) -> RobustReport {
    let mut sorted: Vec<&(usize, Vec<f64>)> = sizes.iter().collect();
    sorted.sort_by_key(|(l, _)| *l);
    let replicates: Vec<Option<Vec<(f64, f64)>>> = sorted
        .iter()
        .map(|(l, w)| paired_replicates(w, settings.resamples, size_seed(settings.seed, d, *l)))
        .collect();
    let rows: Vec<RobustSize> = sorted
        .iter()
        .zip(&replicates)
        .map(|((l, w), boot)| RobustSize {
            l: *l,
            w_median: median(w),
            w_median_err: boot
                .as_ref()
                .and_then(|b| std_dev(&b.iter().map(|p| p.1).collect::<Vec<_>>())),
        })
        .collect();
    let (in_fit, left_out): (Vec<usize>, Vec<usize>) = (0..sorted.len())
        .filter(|&i| fitted.contains(&sorted[i].0))
        .partition(|&i| sorted[i].1.len() >= MEDIAN_MIN_SAMPLES);
    let x: Vec<f64> = in_fit.iter().map(|&i| sorted[i].0 as f64).collect();
    let rms = |w: &[f64]| (w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt();
    // (⟨W²⟩^½, median) of each fitted size: of its samples, or of its resample `b`.
    let measured: Vec<(f64, f64)> = in_fit
        .iter()
        .map(|&i| (rms(&sorted[i].1), rows[i].w_median))
        .collect();
    let slopes = |pairs: &[(f64, f64)]| {
        let rms: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let med: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        (log_slope(&x, &rms), log_slope(&x, &med))
    };
    let (zeta_rms, zeta) = slopes(&measured);
    // Paired replicates of both slopes; a size without resamples (one sample) stays fixed.
    let mut boot_med = Vec::new();
    let mut boot_diff = Vec::new();
    if in_fit.iter().any(|&i| replicates[i].is_some()) {
        for b in 0..settings.resamples {
            let pairs: Vec<(f64, f64)> = in_fit
                .iter()
                .zip(&measured)
                .map(|(&i, m)| replicates[i].as_ref().map_or(*m, |r| r[b]))
                .collect();
            if let (Some(r), Some(m)) = slopes(&pairs) {
                boot_med.push(m);
                boot_diff.push(r - m);
            }
        }
    }
    // Replicates whose median is 0 somewhere have no slope; the errors need (nearly) all.
    let complete = boot_med.len() == settings.resamples;
    let zeta_err = complete.then(|| std_dev(&boot_med)).flatten();
    let difference_err = complete.then(|| std_dev(&boot_diff)).flatten();
    let difference = zeta_rms.zip(zeta).map(|(r, m)| r - m);
    RobustReport {
        estimator: ROBUST_ESTIMATOR.into(),
        sizes: rows,
        window: in_fit.iter().map(|&i| sorted[i].0).collect(),
        left_out: left_out
            .iter()
            .map(|&i| (sorted[i].0, sorted[i].1.len()))
            .collect(),
        zeta,
        zeta_err,
        zeta_rms,
        difference,
        difference_err,
        agree: difference
            .zip(difference_err)
            .map(|(d, e)| d.abs() <= 2.0 * e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bootstrap::resample_w;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    /// The rms replicates are resample_w's, bit for bit: the pairing is real.
    #[test]
    fn replicates_are_those_of_resample_w() {
        let w = [0.3, 0.5, 0.45, 1.2, 0.7];
        let w2: Vec<f64> = w.iter().map(|v| v * v).collect();
        let a = resample_w(&w2, 200, 17).unwrap();
        let b = paired_replicates(&w, 200, 17).unwrap();
        for (x, (y, m)) in a.iter().zip(&b) {
            assert_eq!(x.to_bits(), y.to_bits());
            assert!(*m > 0.0);
        }
    }

    /// One outlier per size moves ⟨W²⟩^½ (and its slope, when the outlier grows faster) but
    /// not the median.
    #[test]
    fn an_outlier_moves_the_rms_not_the_median() {
        let sizes: Vec<(usize, Vec<f64>)> = [8usize, 16, 32]
            .iter()
            .map(|&l| {
                let base = (l as f64).powf(0.5);
                let mut w = vec![0.9 * base, base, 1.1 * base, 0.95 * base, 1.05 * base];
                w.push(base * (l as f64) / 4.0); // grows like L^1.5
                (l, w)
            })
            .collect();
        let r = robust_report(1.0, &sizes, &[8, 16, 32], &Settings::default());
        assert!((r.zeta.unwrap() - 0.5).abs() < 1e-12, "{:?}", r.zeta);
        assert!(r.zeta_rms.unwrap() > 0.9, "{:?}", r.zeta_rms);
        assert!(r.difference_err.unwrap() > 0.0);
    }

    /// A size with one sample has no error; sizes below the floor are left out of the fit
    /// (here all of them: no slope), their medians still listed.
    #[test]
    fn sizes_below_the_floor_are_listed_not_fitted() {
        let sizes = vec![(8, vec![1.0]), (16, vec![1.5, 1.7])];
        let r = robust_report(1.0, &sizes, &[8, 16], &Settings::default());
        assert_eq!(r.sizes[0].w_median_err, None);
        assert_eq!(r.sizes[1].w_median, 1.6);
        assert!(r.window.is_empty());
        assert_eq!(r.left_out, [(8, 1), (16, 2)]);
        assert_eq!((r.zeta, r.zeta_err, r.agree), (None, None, None));
    }

    /// A size with two samples beside full sizes changes the comparison only by being left
    /// out: the report equals the one without it, but for `left_out`.
    #[test]
    fn a_size_below_the_floor_does_not_move_the_comparison() {
        let full: Vec<(usize, Vec<f64>)> = [8usize, 16, 24]
            .iter()
            .map(|&l| {
                let base = (l as f64).powf(0.6);
                (
                    l,
                    (0..MEDIAN_MIN_SAMPLES)
                        .map(|k| base * (0.8 + 0.07 * k as f64 + 0.01 * l as f64))
                        .collect(),
                )
            })
            .collect();
        let without = robust_report(4.0, &full, &[8, 16, 24, 32], &Settings::default());
        let mut with = full.clone();
        with.push((32, vec![3.0, 9.0]));
        let with = robust_report(4.0, &with, &[8, 16, 24, 32], &Settings::default());
        assert_eq!(with.left_out, [(32, 2)]);
        assert_eq!(with.sizes.len(), 4);
        assert_eq!(with.sizes[..3], without.sizes[..]);
        assert_eq!(
            (
                with.zeta,
                with.zeta_err,
                with.difference,
                with.difference_err
            ),
            (
                without.zeta,
                without.zeta_err,
                without.difference,
                without.difference_err
            )
        );
        assert!(with.zeta_err.is_some());
    }
}
