//! ζ over several windows of sizes: is the exponent stable when the smallest sizes go?
//!
//! Every window ends at the headline window's `max_l` (the campaign file's rule) and starts at
//! one of the sizes with data, from the smallest up to the last start that leaves at least
//! [`MIN_SIZES`] sizes; the window with the headline's sizes is marked `headline` (and listed
//! even when it has fewer sizes). Each is a [`roughness::fit_power_law`] of ln W against ln L
//! (weighted by `1/σ²`, `σ = se(W)/W`, when every size has an error, unweighted otherwise),
//! with its error from the input errors, that error × √(χ²/dof), and a bootstrap error: the
//! standard deviation of the slope refitted to each resample `W*[b]` with the same weights.

use roughness::{FitKind, PowerLawFit, SizePoint, fit_power_law, fit_power_law_weighted};

use super::bootstrap::std_dev;
use super::model::{SizeStats, WindowFit};
use crate::campaign::spec::FitWindow;

/// Fewest sizes in a window that is not the headline one (a slope and one check).
pub const MIN_SIZES: usize = 3;

/// `(L, W, se(W))` of a size.
pub fn point(s: &SizeStats) -> SizePoint {
    SizePoint {
        l: s.l as f64,
        w: s.w,
        w_err: s.w_err,
    }
}

/// Name of a fit's weighting.
pub fn kind_name(kind: FitKind) -> String {
    match kind {
        FitKind::Weighted => "weighted",
        FitKind::Unweighted => "unweighted",
    }
    .into()
}

/// Bootstrap error of a weighted straight-line fit over `sizes`: the fit repeated on each
/// resample with the original relative errors as weights. `None` if a size has no resamples
/// or no error.
pub fn bootstrap_slope_err(sizes: &[&SizeStats]) -> Option<f64> {
    let boots: Vec<&Vec<f64>> = sizes
        .iter()
        .map(|s| s.boot.as_ref())
        .collect::<Option<_>>()?;
    let sigmas: Vec<f64> = sizes
        .iter()
        .map(|s| s.w_err.map(|e| e / s.w))
        .collect::<Option<_>>()?;
    let resamples = boots.iter().map(|b| b.len()).min()?;
    let mut slopes = Vec::with_capacity(resamples);
    for b in 0..resamples {
        let points: Vec<SizePoint> = sizes
            .iter()
            .zip(&boots)
            .zip(&sigmas)
            .map(|((s, boot), sigma)| SizePoint::new(s.l as f64, boot[b], sigma * boot[b]))
            .collect();
        slopes.push(fit_power_law_weighted(&points, ..).ok()?.zeta);
    }
    std_dev(&slopes)
}

fn window_fit(sizes: &[&SizeStats], fit: &PowerLawFit, max_l: usize, headline: bool) -> WindowFit {
    WindowFit {
        min_l: sizes[0].l,
        max_l,
        sizes: sizes.iter().map(|s| s.l).collect(),
        headline,
        zeta: fit.zeta,
        zeta_err: fit.zeta_err,
        zeta_err_scaled: fit.zeta_err_scaled(),
        zeta_err_bootstrap: match fit.kind {
            FitKind::Weighted => bootstrap_slope_err(sizes),
            FitKind::Unweighted => None,
        },
        chi2: fit.chi2,
        dof: fit.dof,
        chi2_per_dof: fit.chi2_per_dof,
        fit_kind: kind_name(fit.kind),
    }
}

/// The window fits of one disorder (`sizes` sorted by L); the headline window is
/// `headline`'s sizes.
pub fn window_fits(sizes: &[SizeStats], headline: FitWindow) -> Vec<WindowFit> {
    let usable: Vec<&SizeStats> = sizes.iter().filter(|s| s.l <= headline.max_l).collect();
    let headline_sizes: Vec<usize> = usable
        .iter()
        .filter(|s| headline.contains(s.l))
        .map(|s| s.l)
        .collect();
    let mut out = Vec::new();
    for start in 0..usable.len() {
        let window = &usable[start..];
        let is_headline = window
            .iter()
            .map(|s| s.l)
            .eq(headline_sizes.iter().copied());
        if window.len() < MIN_SIZES && !is_headline {
            continue;
        }
        let points: Vec<SizePoint> = window.iter().map(|s| point(s)).collect();
        if let Ok(fit) = fit_power_law(&points, ..) {
            out.push(window_fit(window, &fit, headline.max_l, is_headline));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(l: usize, zeta: f64, rel_err: f64) -> SizeStats {
        let w = 0.4 * (l as f64).powf(zeta);
        SizeStats {
            l,
            w,
            w_err: Some(rel_err * w),
            boot: None,
        }
    }

    #[test]
    fn windows_drop_the_smallest_sizes_one_at_a_time() {
        let sizes: Vec<SizeStats> = [4, 5, 6, 8, 10, 12, 14, 16, 20]
            .iter()
            .map(|&l| exact(l, 0.59, 0.02))
            .collect();
        let fits = window_fits(
            &sizes,
            FitWindow {
                min_l: 9,
                max_l: 16,
            },
        );
        let starts: Vec<usize> = fits.iter().map(|f| f.min_l).collect();
        assert_eq!(starts, [4, 5, 6, 8, 10, 12]);
        assert!(
            fits.iter()
                .all(|f| f.max_l == 16 && *f.sizes.last().unwrap() == 16)
        );
        let heads: Vec<&WindowFit> = fits.iter().filter(|f| f.headline).collect();
        assert_eq!(heads.len(), 1);
        assert_eq!(heads[0].sizes, [10, 12, 14, 16]);
        for f in &fits {
            assert!((f.zeta - 0.59).abs() < 1e-10, "{f:?}");
            assert!(f.chi2 < 1e-18);
            assert_eq!(f.dof, f.sizes.len() - 2);
            assert_eq!(f.fit_kind, "weighted");
            assert!(f.zeta_err_bootstrap.is_none());
        }
    }

    #[test]
    fn a_headline_window_of_two_sizes_is_still_listed() {
        let sizes: Vec<SizeStats> = [8, 10, 12, 14, 16]
            .iter()
            .map(|&l| exact(l, 0.7, 0.02))
            .collect();
        let fits = window_fits(
            &sizes,
            FitWindow {
                min_l: 14,
                max_l: 16,
            },
        );
        assert_eq!(fits.last().unwrap().sizes, [14, 16]);
        assert!(fits.last().unwrap().headline);
        assert_eq!(fits.len(), 4);
    }

    #[test]
    fn a_size_without_error_makes_the_fit_unweighted_without_bootstrap() {
        let mut sizes: Vec<SizeStats> = [8, 10, 12].iter().map(|&l| exact(l, 0.7, 0.02)).collect();
        sizes[2].w_err = None;
        let fits = window_fits(
            &sizes,
            FitWindow {
                min_l: 8,
                max_l: 12,
            },
        );
        assert_eq!(fits.len(), 1);
        assert_eq!(fits[0].fit_kind, "unweighted");
        assert!(fits[0].zeta_err_bootstrap.is_none());
    }

    #[test]
    fn bootstrap_of_identical_resamples_has_no_spread() {
        let sizes: Vec<SizeStats> = [8, 10, 12]
            .iter()
            .map(|&l| {
                let mut s = exact(l, 0.7, 0.02);
                s.boot = Some(vec![s.w; 20]);
                s
            })
            .collect();
        let refs: Vec<&SizeStats> = sizes.iter().collect();
        assert!(bootstrap_slope_err(&refs).unwrap() < 1e-12);
    }
}
