//! `W_x/W_y` over an ensemble and its paired delta-method error.

use roughness::{Roughness, anisotropy};

use crate::common::{assert_close, gaussian, rng};

#[test]
fn ratio_and_error_by_hand() {
    // a = W_x² = 1, 2, 6; b = W_y² = 1, 2, 3: R = 3/2, residuals a − R b = −1/2, −1, 3/2,
    // Σ² = 7/2, se(R)² = (7/2) / (2 · 3 · 2²) = 7/48, se(ρ) = se(R) / (2√R).
    let s: Vec<Roughness> = [(1.0, 1.0), (2.0, 2.0), (6.0, 3.0)]
        .iter()
        .map(|&(a, b)| Roughness::from_squares(a, b))
        .collect();
    let a = anisotropy(&s).unwrap();
    assert_eq!(a.count, 3);
    assert_close(a.ratio, 1.5f64.sqrt(), 1e-15);
    assert_close(
        a.ratio_err.unwrap(),
        (7.0f64 / 48.0).sqrt() / (2.0 * 1.5f64.sqrt()),
        1e-14,
    );
    // Swapping the directions inverts the ratio; the relative error stays.
    let swapped: Vec<Roughness> = s
        .iter()
        .map(|r| Roughness::from_squares(r.w_y_squared(), r.w_x_squared()))
        .collect();
    let b = anisotropy(&swapped).unwrap();
    assert_close(b.ratio, 1.0 / a.ratio, 1e-15);
    // (the residuals of the swapped pairs are −1/R times the others, over b̄ = ā)
    assert_close(
        b.ratio_err.unwrap() / b.ratio,
        a.ratio_err.unwrap() / a.ratio,
        1e-14,
    );
}

#[test]
fn equal_widths_have_no_spread_and_edge_cases_are_none() {
    let s: Vec<Roughness> = (1..6)
        .map(|i| Roughness::from_squares(i as f64, i as f64))
        .collect();
    let a = anisotropy(&s).unwrap();
    assert_eq!((a.ratio, a.ratio_err), (1.0, Some(0.0)));
    let one = anisotropy(&s[..1]).unwrap();
    assert_eq!((one.ratio, one.ratio_err), (1.0, None));
    assert!(anisotropy(&[]).is_none());
    assert!(anisotropy(&[Roughness::from_squares(1.0, 0.0)]).is_none());
    assert!(anisotropy(&[Roughness::from_squares(f64::NAN, 1.0)]).is_none());
}

/// The error is calibrated for paired, correlated widths: over many ensembles of isotropic
/// samples the z-scores (ρ − 1)/se(ρ) have a standard deviation near 1. (Errors that ignored
/// the pairing would be too large here, the z-scores' spread well below 1.)
#[test]
fn error_is_calibrated_on_correlated_isotropic_samples() {
    let mut g = rng(7);
    let (ensembles, n) = (2000, 30);
    let mut z = Vec::with_capacity(ensembles);
    for _ in 0..ensembles {
        let s: Vec<Roughness> = (0..n)
            .map(|_| {
                // a common roughness (log-normal, spread like real samples) times
                // independent direction factors: W_x² and W_y² strongly correlated
                let common = (0.5 * gaussian(&mut g)).exp();
                let fx = (0.2 * gaussian(&mut g)).exp();
                let fy = (0.2 * gaussian(&mut g)).exp();
                Roughness::from_squares(common * fx, common * fy)
            })
            .collect();
        let a = anisotropy(&s).unwrap();
        z.push((a.ratio - 1.0) / a.ratio_err.unwrap());
    }
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let sd = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (z.len() - 1) as f64).sqrt();
    assert!(mean.abs() < 0.1, "mean z {mean}");
    assert!((sd - 1.0).abs() < 0.1, "sd of z {sd}");
}
