//! ζ over several windows of sizes: is the exponent stable when the smallest sizes go?
//!
//! Every window ends at the headline window's `max_l` (a rule fixed before the data, e.g. a
//! campaign file's) and starts at
//! one of the sizes with data, from the smallest up to the last start that leaves at least
//! [`MIN_WINDOW_SIZES`] sizes; the window with the headline's sizes is marked `headline` (and listed
//! even when it has fewer sizes). Each is a [`roughness::fit_power_law`] of ln W against ln L
//! over the window's [`fitted`] sizes (weighted by `1/σ²`, `σ = se(W)/W`; a size with one
//! sample has no error and is left out, unless fewer than two sizes have one: then all are
//! fitted, unweighted), with its error from the input errors, that error × √(χ²/dof), and a
//! bootstrap error: the standard deviation of the slope refitted to each resample `W*[b]` with
//! the same weights.

use roughness::{FitKind, PowerLawFit, SizePoint, fit_power_law, fit_power_law_weighted};

use crate::bootstrap::std_dev;
use crate::model::{SizeStats, WindowFit};

/// A window of lattice sizes, `min_l ≤ L ≤ max_l`: the sizes a fit of ζ may use.
///
/// Named for what it holds (sizes), unlike `roughness::FitWindow`, a window of lags ℓ inside
/// one surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeWindow {
    /// Smallest size fitted.
    pub min_l: usize,
    /// Largest size fitted.
    pub max_l: usize,
}

impl SizeWindow {
    /// Whether `l` is in the window.
    pub fn contains(&self, l: usize) -> bool {
        self.min_l <= l && l <= self.max_l
    }
}

/// Fewest sizes in a window that is not the headline one (a slope and one check).
pub const MIN_WINDOW_SIZES: usize = 3;

/// `(L, W, se(W))` of a size.
pub fn point(s: &SizeStats) -> SizePoint {
    SizePoint {
        l: s.l as f64,
        w: s.w,
        w_err: s.w_err,
    }
}

/// The sizes of `window` that its fit uses. A size with one sample has no error and cannot be
/// weighted, so it is left out while at least two sizes of the window have errors (one new
/// sample at a new size does not turn the whole fit unweighted); with fewer, every size is
/// fitted, unweighted (a campaign of one sample per size still gets a slope).
pub fn fitted<T>(window: &[T], has_error: impl Fn(&T) -> bool) -> Vec<&T> {
    let with_error: Vec<&T> = window.iter().filter(|t| has_error(t)).collect();
    if with_error.len() >= 2 {
        with_error
    } else {
        window.iter().collect()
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
pub fn window_fits(sizes: &[SizeStats], headline: SizeWindow) -> Vec<WindowFit> {
    let has_error = |s: &&SizeStats| s.w_err.is_some();
    let usable: Vec<&SizeStats> = sizes.iter().filter(|s| s.l <= headline.max_l).collect();
    let in_headline: Vec<&SizeStats> = usable
        .iter()
        .copied()
        .filter(|s| headline.contains(s.l))
        .collect();
    let headline_sizes: Vec<usize> = fitted(&in_headline, has_error)
        .iter()
        .map(|s| s.l)
        .collect();
    let mut out = Vec::new();
    for start in 0..usable.len() {
        let window: Vec<&SizeStats> = fitted(&usable[start..], has_error)
            .into_iter()
            .copied()
            .collect();
        if window[0].l != usable[start].l {
            continue; // starts at a size left out: the next start's window
        }
        let is_headline = window
            .iter()
            .map(|s| s.l)
            .eq(headline_sizes.iter().copied());
        if window.len() < MIN_WINDOW_SIZES && !is_headline {
            continue;
        }
        let points: Vec<SizePoint> = window.iter().map(|s| point(s)).collect();
        if let Ok(fit) = fit_power_law(&points, ..) {
            out.push(window_fit(&window, &fit, headline.max_l, is_headline));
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
            SizeWindow {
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
            SizeWindow {
                min_l: 14,
                max_l: 16,
            },
        );
        assert_eq!(fits.last().unwrap().sizes, [14, 16]);
        assert!(fits.last().unwrap().headline);
        assert_eq!(fits.len(), 4);
    }

    #[test]
    fn a_size_without_error_is_left_out_while_two_have_errors() {
        let mut sizes: Vec<SizeStats> = [8, 10, 12, 14]
            .iter()
            .map(|&l| exact(l, 0.7, 0.02))
            .collect();
        sizes[3].w_err = None;
        sizes[3].w *= 2.0; // would pull any fit that used it
        let fits = window_fits(
            &sizes,
            SizeWindow {
                min_l: 8,
                max_l: 14,
            },
        );
        assert_eq!(fits.len(), 1);
        assert_eq!(fits[0].sizes, [8, 10, 12]);
        assert!(fits[0].headline);
        assert_eq!(fits[0].fit_kind, "weighted");
        assert!((fits[0].zeta - 0.7).abs() < 1e-10);
    }

    #[test]
    fn with_fewer_than_two_errors_every_size_is_fitted_unweighted() {
        let mut sizes: Vec<SizeStats> = [8, 10, 12].iter().map(|&l| exact(l, 0.7, 0.02)).collect();
        sizes[1].w_err = None;
        sizes[2].w_err = None;
        let fits = window_fits(
            &sizes,
            SizeWindow {
                min_l: 8,
                max_l: 12,
            },
        );
        assert_eq!(fits.len(), 1);
        assert_eq!(fits[0].sizes, [8, 10, 12]);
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
