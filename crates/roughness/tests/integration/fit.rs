//! Log-log fits W ~ L^ζ: exact power laws, textbook errors, error cases.

use roughness::{
    FitKind, PowerLawFit, RoughnessError, SizePoint, fit_power_law, fit_power_law_unweighted,
    fit_power_law_weighted,
};

use crate::common::{assert_close, gaussian, rng};

const SIZES: [f64; 7] = [8.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0];

fn exact_points(c: f64, zeta: f64) -> Vec<SizePoint> {
    SIZES
        .iter()
        .map(|&l| {
            let w = c * l.powf(zeta);
            SizePoint::new(l, w, 0.03 * w)
        })
        .collect()
}

/// Weighted straight-line fit y = a + b x in the textbook (Numerical
/// Recipes §15.2) form with raw sums: S, Sx, Sy, Sxx, Sxy, Δ = S Sxx − Sx².
/// Returns (b, σ_b, a, σ_a, χ²).
fn textbook_weighted(x: &[f64], y: &[f64], sigma: &[f64]) -> (f64, f64, f64, f64, f64) {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..x.len() {
        let w = 1.0 / (sigma[i] * sigma[i]);
        s += w;
        sx += w * x[i];
        sy += w * y[i];
        sxx += w * x[i] * x[i];
        sxy += w * x[i] * y[i];
    }
    let delta = s * sxx - sx * sx;
    let a = (sxx * sy - sx * sxy) / delta;
    let b = (s * sxy - sx * sy) / delta;
    let chi2 = (0..x.len())
        .map(|i| ((y[i] - a - b * x[i]) / sigma[i]).powi(2))
        .sum();
    (b, (s / delta).sqrt(), a, (sxx / delta).sqrt(), chi2)
}

#[test]
fn exact_power_law_is_recovered() {
    let points = exact_points(2.5, 0.6);
    for fit in [
        fit_power_law(&points, ..).unwrap(),
        fit_power_law_weighted(&points, ..).unwrap(),
        fit_power_law_unweighted(&points, ..).unwrap(),
    ] {
        assert!((fit.zeta - 0.6).abs() < 1e-12, "{fit:?}");
        assert!((fit.intercept - 2.5f64.ln()).abs() < 1e-12, "{fit:?}");
        assert_close(fit.prefactor(), 2.5, 1e-12);
        assert_close(fit.predict(1000.0), 2.5 * 1000f64.powf(0.6), 1e-11);
        assert!(fit.chi2 < 1e-20, "{fit:?}");
        assert_eq!(fit.dof, 5);
        assert_eq!(fit.sizes, SIZES.to_vec());
    }
    assert_eq!(fit_power_law(&points, ..).unwrap().kind, FitKind::Weighted);
    assert_eq!(
        fit_power_law_unweighted(&points, ..).unwrap().kind,
        FitKind::Unweighted
    );
}

#[test]
fn window_selects_sizes() {
    let mut points = exact_points(1.0, 0.6);
    // Corrections to scaling outside the window must not matter.
    points[0].w *= 3.0;
    points[6].w *= 0.2;
    let fit = fit_power_law(&points, 16.0..=256.0).unwrap();
    assert!((fit.zeta - 0.6).abs() < 1e-12);
    assert_eq!(fit.sizes, vec![16.0, 32.0, 64.0, 128.0, 256.0]);
    let half_open = fit_power_law(&points, 16.0..512.0).unwrap();
    assert_eq!(half_open.sizes, fit.sizes);
    let from = fit_power_law(&points, 300.0..).unwrap_err();
    assert_eq!(
        from,
        RoughnessError::TooFewSizes {
            found: 1,
            needed: 2
        }
    );
    assert!((fit_power_law(&points, ..=16.0).unwrap().zeta - 0.6).abs() > 0.1);
}

#[test]
fn weighted_fit_matches_textbook_formulas_on_noisy_data() {
    let mut g = rng(99);
    let mut points = Vec::new();
    let (mut x, mut y, mut sigma) = (vec![], vec![], vec![]);
    for (i, &l) in SIZES.iter().enumerate() {
        let s = 0.02 + 0.015 * i as f64; // error of ln W, growing with L
        let w = 1.7 * l.powf(0.6) * (s * gaussian(&mut g)).exp();
        points.push(SizePoint::new(l, w, s * w));
        x.push(l.ln());
        y.push(w.ln());
        sigma.push(s);
    }
    let fit = fit_power_law_weighted(&points, ..).unwrap();
    let (b, sb, a, sa, chi2) = textbook_weighted(&x, &y, &sigma);
    assert_close(fit.zeta, b, 1e-12);
    assert_close(fit.zeta_err.unwrap(), sb, 1e-12);
    assert_close(fit.intercept, a, 1e-12);
    assert_close(fit.intercept_err.unwrap(), sa, 1e-12);
    assert_close(fit.chi2, chi2, 1e-10);
    assert_close(fit.chi2_per_dof.unwrap(), chi2 / 5.0, 1e-10);
    assert_close(
        fit.zeta_err_scaled().unwrap(),
        sb * (chi2 / 5.0).sqrt(),
        1e-12,
    );
    assert!((fit.zeta - 0.6).abs() < 4.0 * sb, "{fit:?}");
    assert_eq!(fit_power_law(&points, ..).unwrap(), fit);
}

#[test]
fn unweighted_fit_matches_textbook_formulas_on_noisy_data() {
    let mut g = rng(100);
    let mut points = Vec::new();
    let (mut x, mut y) = (vec![], vec![]);
    for &l in &SIZES {
        let w = 0.8 * l.powf(0.6) * (0.05 * gaussian(&mut g)).exp();
        points.push(SizePoint::without_error(l, w));
        x.push(l.ln());
        y.push(w.ln());
    }
    let n = x.len() as f64;
    let sx: f64 = x.iter().sum();
    let sy: f64 = y.iter().sum();
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let a = (sy - b * sx) / n;
    let rss: f64 = x.iter().zip(&y).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    let s2 = rss / (n - 2.0);
    let ssx = sxx - sx * sx / n;
    let se_b = (s2 / ssx).sqrt();
    let se_a = (s2 * (1.0 / n + (sx / n).powi(2) / ssx)).sqrt();

    let fit = fit_power_law(&points, ..).unwrap(); // no errors → unweighted
    assert_eq!(fit.kind, FitKind::Unweighted);
    assert_close(fit.zeta, b, 1e-12);
    assert_close(fit.intercept, a, 1e-12);
    assert_close(fit.zeta_err.unwrap(), se_b, 1e-10);
    assert_close(fit.intercept_err.unwrap(), se_a, 1e-10);
    assert_close(fit.chi2, rss, 1e-10);
    assert_close(fit.chi2_per_dof.unwrap(), s2, 1e-10);
    assert_eq!(fit.zeta_err_scaled(), fit.zeta_err);
    assert!(fit.covariance.unwrap() < 0.0); // ln L > 0 → anti-correlated
}

#[test]
fn auto_fit_falls_back_to_unweighted_if_any_error_is_missing() {
    let mut points = exact_points(1.0, 0.5);
    points[3].w_err = None;
    assert_eq!(
        fit_power_law(&points, ..).unwrap().kind,
        FitKind::Unweighted
    );
    // ... unless that point is outside the window.
    assert_eq!(
        fit_power_law(&points, 100.0..).unwrap().kind,
        FitKind::Weighted
    );
    assert_eq!(
        fit_power_law_weighted(&points, ..),
        Err(RoughnessError::MissingWidthError { l: 64.0 })
    );
}

#[test]
fn two_sizes() {
    let points = [
        SizePoint::new(10.0, 2.0, 0.1),
        SizePoint::new(40.0, 4.0, 0.2),
    ];
    let un = fit_power_law_unweighted(&points, ..).unwrap();
    assert_close(un.zeta, 0.5, 1e-14);
    assert_eq!(un.dof, 0);
    assert_eq!(un.zeta_err, None);
    assert_eq!(un.intercept_err, None);
    assert_eq!(un.chi2_per_dof, None);
    assert_eq!(un.zeta_err_scaled(), None);
    let w = fit_power_law_weighted(&points, ..).unwrap();
    assert_close(w.zeta, 0.5, 1e-14);
    // σ(ln W) = 0.05 at both points: var(ζ) = 1/Σ w (x − x̄)² = 2 σ² / (ln 4)².
    assert_close(
        w.zeta_err.unwrap(),
        (2.0f64).sqrt() * 0.05 / 4f64.ln(),
        1e-12,
    );
    assert_eq!(w.chi2_per_dof, None);
    assert_eq!(w.zeta_err_scaled(), None);
}

#[test]
fn error_cases() {
    let good = exact_points(1.0, 0.6);
    assert_eq!(
        fit_power_law(&[], ..),
        Err(RoughnessError::TooFewSizes {
            found: 0,
            needed: 2
        })
    );
    assert_eq!(
        fit_power_law(&good[..1], ..),
        Err(RoughnessError::TooFewSizes {
            found: 1,
            needed: 2
        })
    );
    let same = [
        SizePoint::new(16.0, 1.0, 0.1),
        SizePoint::new(16.0, 1.2, 0.1),
    ];
    assert_eq!(
        fit_power_law(&same, ..),
        Err(RoughnessError::DegenerateSizes { l: 16.0 })
    );

    for bad_w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut p = good.clone();
        p[2].w = bad_w;
        assert!(
            matches!(
                fit_power_law_unweighted(&p, ..),
                Err(RoughnessError::NonPositiveWidth { l, .. }) if l == 32.0
            ),
            "W = {bad_w}"
        );
        // Outside the window it is harmless.
        assert!(fit_power_law_unweighted(&p, 64.0..).is_ok());
    }
    for bad_l in [0.0, -8.0, f64::NAN, f64::INFINITY] {
        let mut p = good.clone();
        p[4].l = bad_l;
        assert!(
            matches!(
                fit_power_law(&p, ..),
                Err(RoughnessError::InvalidSize { index: 4, .. })
            ),
            "L = {bad_l}"
        );
    }
    for bad_err in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let mut p = good.clone();
        p[1].w_err = Some(bad_err);
        assert!(
            matches!(
                fit_power_law_weighted(&p, ..),
                Err(RoughnessError::InvalidWidthError { l, .. }) if l == 16.0
            ),
            "err = {bad_err}"
        );
        assert!(fit_power_law_unweighted(&p, ..).is_ok());
    }
    assert!(matches!(
        fit_power_law(&good, f64::NAN..=10.0),
        Err(RoughnessError::InvalidWindow { .. })
    ));
    #[allow(clippy::reversed_empty_ranges)]
    let reversed = fit_power_law(&good, 100.0..=10.0);
    assert!(matches!(
        reversed,
        Err(RoughnessError::InvalidWindow { .. })
    ));
    assert!(matches!(
        fit_power_law(&good, 16.0..16.0),
        Err(RoughnessError::InvalidWindow { .. })
    ));
    // A single-size inclusive window is valid but has too few sizes.
    assert_eq!(
        fit_power_law(&good, 16.0..=16.0),
        Err(RoughnessError::TooFewSizes {
            found: 1,
            needed: 2
        })
    );
    let msg = fit_power_law_weighted(
        &[
            SizePoint::without_error(8.0, 1.0),
            SizePoint::without_error(16.0, 2.0),
        ],
        ..,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("fit_power_law_unweighted"), "{msg}");
}

#[test]
fn fit_results_serialise() {
    let fit = fit_power_law(&exact_points(1.0, 0.6), 8.0..=64.0).unwrap();
    let json = serde_json::to_string(&fit).unwrap();
    assert!(json.contains("\"kind\":\"weighted\""), "{json}");
    let back: PowerLawFit = serde_json::from_str(&json).unwrap();
    assert_eq!(back.sizes, fit.sizes);
    assert_eq!(back.kind, fit.kind);
    assert_close(back.zeta, fit.zeta, 1e-15);
}
