//! The finite-size analysis of one disorder: per-size bootstrap, local slopes, window fits and
//! the correction-to-scaling fit, from the samples' squared widths.
//!
//! Contract: [`size_stats`] turns one size's `W²` values into `W`, its delta-method error and
//! its bootstrap resamples; [`correction_report`] runs [`crate::correction_fit`] over
//! `min_l ≤ L ≤ max_l` (sizes with one sample, which have no error, are left out and listed)
//! and bootstraps it. The local slopes and windows are [`crate::local_slopes`] and
//! [`crate::window_fits`].

use roughness::Ensemble;

use crate::bootstrap::{DEFAULT_RESAMPLES, DEFAULT_SEED, resample_w, size_seed, std_dev};
use crate::correction::{CorrectionDatum, correction_fit};
use crate::model::{CorrectionFit, CorrectionReport, SizeStats};

/// The analysis settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Bootstrap resamples per size.
    pub resamples: usize,
    /// Root seed of the bootstrap.
    pub seed: u64,
    /// Smallest size of the correction-to-scaling fit.
    pub correction_min_l: usize,
}

/// Default smallest size of the correction-to-scaling fit: the rule the campaign files state
/// (the sizes below it are left to the correction's higher orders).
pub const DEFAULT_CORRECTION_MIN_L: usize = 8;

impl Default for Settings {
    /// [`DEFAULT_RESAMPLES`] resamples from [`DEFAULT_SEED`], the correction fit from
    /// [`DEFAULT_CORRECTION_MIN_L`].
    fn default() -> Self {
        Self {
            resamples: DEFAULT_RESAMPLES,
            seed: DEFAULT_SEED,
            correction_min_l: DEFAULT_CORRECTION_MIN_L,
        }
    }
}

/// `W`, se(W) and the bootstrap resamples of size `l` at disorder `d`.
pub fn size_stats(
    d: f64,
    l: usize,
    w2: &[f64],
    settings: &Settings,
) -> Result<SizeStats, roughness::RoughnessError> {
    let e = Ensemble::from_w2(w2.iter().copied())?;
    let point = e.size_point(l as f64)?;
    Ok(SizeStats {
        l,
        w: point.w,
        w_err: point.w_err,
        boot: resample_w(w2, settings.resamples, size_seed(settings.seed, d, l)),
    })
}

/// Data of a fit: `σ = se(W)/W`.
fn data(sizes: &[&SizeStats], w: impl Fn(&SizeStats) -> f64) -> Vec<CorrectionDatum> {
    sizes
        .iter()
        .map(|s| CorrectionDatum {
            l: s.l as f64,
            w: w(s),
            sigma: s.w_err.unwrap_or(f64::NAN) / s.w,
        })
        .collect()
}

/// The correction-to-scaling fit over `min_l ≤ L ≤ max_l` of `sizes` (sorted by L).
pub fn correction_report(sizes: &[SizeStats], min_l: usize, max_l: usize) -> CorrectionReport {
    let window: Vec<&SizeStats> = sizes
        .iter()
        .filter(|s| min_l <= s.l && s.l <= max_l)
        .collect();
    let left_out = window
        .iter()
        .filter(|s| s.w_err.is_none())
        .map(|s| s.l)
        .collect();
    let fitted: Vec<&SizeStats> = window.into_iter().filter(|s| s.w_err.is_some()).collect();
    let mut report = CorrectionReport {
        min_l,
        max_l,
        left_out,
        fit: None,
        refused: None,
    };
    let solution = match correction_fit(&data(&fitted, |s| s.w)) {
        Ok(s) => s,
        Err(e) => {
            report.refused = Some(e.to_string());
            return report;
        }
    };
    // Bootstrap: the same fit on each resample (same σ), when every size has resamples.
    let (mut zetas, mut bs, mut failed) = (Vec::new(), Vec::new(), 0);
    let boots: Option<Vec<&Vec<f64>>> = fitted.iter().map(|s| s.boot.as_ref()).collect();
    if let Some(boots) = &boots {
        let resamples = boots.iter().map(|b| b.len()).min().unwrap_or(0);
        for b in 0..resamples {
            let mut d = data(&fitted, |s| s.w);
            for (datum, boot) in d.iter_mut().zip(boots) {
                datum.w = boot[b];
            }
            match correction_fit(&d) {
                Ok(s) => {
                    zetas.push(s.zeta);
                    bs.push(s.b);
                }
                Err(_) => failed += 1,
            }
        }
    }
    let scale = (solution.chi2 / solution.dof as f64).sqrt();
    let (zeta_err, b_err) = (
        solution.covariance[1][1].sqrt(),
        solution.covariance[2][2].sqrt(),
    );
    report.fit = Some(CorrectionFit {
        sizes: fitted.iter().map(|s| s.l).collect(),
        zeta: solution.zeta,
        zeta_err,
        zeta_err_scaled: zeta_err * scale,
        zeta_err_bootstrap: std_dev(&zetas),
        b: solution.b,
        b_err,
        b_err_scaled: b_err * scale,
        b_err_bootstrap: std_dev(&bs),
        a: solution.ln_a.exp(),
        chi2: solution.chi2,
        dof: solution.dof,
        chi2_per_dof: solution.chi2 / solution.dof as f64,
        iterations: solution.iterations,
        bootstrap_failed: failed,
    });
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    const SETTINGS: Settings = Settings {
        resamples: 200,
        seed: 5,
        correction_min_l: 8,
    };

    /// Samples whose mean W² is exactly `W(L)²` of the corrected power law, with a spread.
    fn sizes(ls: &[usize], n: usize) -> Vec<SizeStats> {
        ls.iter()
            .map(|&l| {
                let w = 0.3 * (l as f64).powf(0.6) * (1.0 - 2.0 / l as f64);
                let w2: Vec<f64> = (0..n)
                    .map(|i| w * w * (0.6 + 0.8 * (i as f64 + 0.5) / n as f64))
                    .collect();
                size_stats(4.0, l, &w2, &SETTINGS).unwrap()
            })
            .collect()
    }

    #[test]
    fn recovers_the_model_through_the_sample_means() {
        let r = correction_report(&sizes(&[4, 8, 10, 12, 16, 20, 24], 40), 8, 24);
        let f = r.fit.unwrap();
        assert_eq!(f.sizes, [8, 10, 12, 16, 20, 24]);
        assert!(
            (f.zeta - 0.6).abs() < 1e-8 && (f.b + 2.0).abs() < 1e-6,
            "{f:?}"
        );
        assert!(f.zeta_err > 0.0 && f.zeta_err_bootstrap.unwrap() > 0.0);
        assert_eq!(f.bootstrap_failed, 0);
        assert!(r.refused.is_none() && r.left_out.is_empty());
    }

    #[test]
    fn one_sample_sizes_are_left_out_and_too_few_sizes_refused() {
        let mut s = sizes(&[8, 10, 12, 16], 30);
        s.extend(sizes(&[20], 1));
        assert!(s[4].w_err.is_none() && s[4].boot.is_none());
        let r = correction_report(&s, 8, 24);
        assert_eq!(r.left_out, [20]);
        assert_eq!(r.fit.unwrap().sizes, [8, 10, 12, 16]);
        let r = correction_report(&s, 10, 24);
        assert!(r.fit.is_none());
        assert!(r.refused.unwrap().starts_with("not enough sizes"));
    }
}
