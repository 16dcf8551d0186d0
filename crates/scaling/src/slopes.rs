//! Local slopes of ln W against ln L between successive sizes.
//!
//! `ζ_i = ln(W_{i+1}/W_i) / ln(L_{i+1}/L_i)`. A self-affine regime shows as local slopes that
//! stop drifting with L; a finite-size correction as a trend. Errors:
//! - bootstrap: the standard deviation over resamples `b` of the slope of `(W*_i[b], W*_{i+1}[b])`
//!   (each size resampled independently, [`crate::resample_w`]);
//! - delta method: `√((se_i/W_i)² + (se_{i+1}/W_{i+1})²) / ln(L_{i+1}/L_i)`, from the
//!   delta-method se(W) of both sizes (independent samples).
//!
//! Either is `None` when a size has one sample.
//!
//! ```
//! let s = scaling::local_slope(8, 1.0, 16, 2.0); // W ∝ L: slope 1
//! assert!((s - 1.0).abs() < 1e-15);
//! ```

use crate::bootstrap::std_dev;
use crate::model::{LocalSlope, SizeStats};

/// `ln(w_hi/w_lo) / ln(l_hi/l_lo)`.
pub fn local_slope(l_lo: usize, w_lo: f64, l_hi: usize, w_hi: f64) -> f64 {
    (w_hi / w_lo).ln() / (l_hi as f64 / l_lo as f64).ln()
}

/// The local slopes between successive entries of `sizes` (sorted by L, distinct).
pub fn local_slopes(sizes: &[SizeStats]) -> Vec<LocalSlope> {
    sizes
        .windows(2)
        .map(|pair| {
            let (a, b) = (&pair[0], &pair[1]);
            let log_ratio = (b.l as f64 / a.l as f64).ln();
            let err_delta = match (a.w_err, b.w_err) {
                (Some(ea), Some(eb)) => Some((ea / a.w).hypot(eb / b.w) / log_ratio),
                _ => None,
            };
            let err_bootstrap = match (&a.boot, &b.boot) {
                (Some(ba), Some(bb)) => {
                    let slopes: Vec<f64> = ba
                        .iter()
                        .zip(bb)
                        .map(|(&wa, &wb)| local_slope(a.l, wa, b.l, wb))
                        .collect();
                    std_dev(&slopes)
                }
                _ => None,
            };
            LocalSlope {
                l_lo: a.l,
                l_hi: b.l,
                zeta: local_slope(a.l, a.w, b.l, b.w),
                err_bootstrap,
                err_delta,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bootstrap::{resample_w, size_seed};

    fn stats(l: usize, w: f64, w_err: Option<f64>, boot: Option<Vec<f64>>) -> SizeStats {
        SizeStats { l, w, w_err, boot }
    }

    #[test]
    fn exact_power_law_gives_its_exponent_everywhere() {
        let zeta = 0.617_3;
        let sizes: Vec<SizeStats> = [4, 5, 6, 8, 10, 12, 14, 16, 20, 24]
            .iter()
            .map(|&l| stats(l, 0.37 * (l as f64).powf(zeta), None, None))
            .collect();
        let slopes = local_slopes(&sizes);
        assert_eq!(slopes.len(), 9);
        for s in &slopes {
            assert!((s.zeta - zeta).abs() < 1e-10, "{s:?}");
            assert!(s.err_bootstrap.is_none() && s.err_delta.is_none());
        }
        assert_eq!((slopes[0].l_lo, slopes[0].l_hi), (4, 5));
    }

    #[test]
    fn correction_to_scaling_gives_the_analytic_local_slope() {
        // W = L^ζ (1 + B/L): the exact slope between L1 and L2 is
        // ζ + ln((1 + B/L2)/(1 + B/L1)) / ln(L2/L1).
        let (zeta, b) = (0.5, -2.0);
        let w = |l: f64| l.powf(zeta) * (1.0 + b / l);
        let s = local_slope(10, w(10.0), 20, w(20.0));
        let expected = zeta + (0.9f64 / 0.8).ln() / 2f64.ln();
        assert!((s - expected).abs() < 1e-12);
    }

    #[test]
    fn delta_error_adds_the_relative_errors_in_quadrature() {
        let sizes = [
            stats(10, 1.0, Some(0.03), None),
            stats(20, 2.0, Some(0.08), None),
        ];
        let s = local_slopes(&sizes)[0];
        assert!((s.zeta - 1.0).abs() < 1e-14);
        // √(0.03² + 0.04²) = 0.05, over ln 2.
        assert!((s.err_delta.unwrap() - 0.05 / 2f64.ln()).abs() < 1e-14);
        assert!(s.err_bootstrap.is_none());
    }

    /// With many samples the bootstrap error of a slope agrees with the delta method.
    #[test]
    fn bootstrap_error_agrees_with_delta_method() {
        let sample = |l: usize, n: usize| -> SizeStats {
            // W² spread uniformly ±50 % around l^(2·0.6), deterministic.
            let mean = (l as f64).powf(1.2);
            let w2: Vec<f64> = (0..n)
                .map(|i| mean * (0.5 + (i as f64 + 0.5) / n as f64))
                .collect();
            let e = roughness::Ensemble::from_w2(w2.iter().copied()).unwrap();
            let boot = resample_w(&w2, 3000, size_seed(9, 4.0, l));
            stats(l, e.w().unwrap(), e.w_err(), boot)
        };
        let s = local_slopes(&[sample(12, 300), sample(16, 200)])[0];
        assert!((s.zeta - 0.6).abs() < 1e-2, "{s:?}");
        let (b, d) = (s.err_bootstrap.unwrap(), s.err_delta.unwrap());
        assert!((b / d - 1.0).abs() < 0.1, "{b} vs {d}");
    }

    #[test]
    fn one_sample_leaves_the_errors_missing() {
        let sizes = [
            stats(16, 1.2, Some(0.05), Some(vec![1.1, 1.3])),
            stats(20, 1.4, None, None),
        ];
        let s = local_slopes(&sizes)[0];
        assert!(s.zeta.is_finite());
        assert!(s.err_bootstrap.is_none() && s.err_delta.is_none());
        assert!(local_slopes(&sizes[..1]).is_empty());
    }
}
