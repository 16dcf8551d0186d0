//! Calibration of the local exponents on surfaces of known ζ: exact
//! fractional Brownian profiles (Davies–Harte, `fbm.rs`) and 2D self-affine
//! surfaces, with the default windows of `FitWindow::default_for`.
//!
//! `bias_table` (ignored; run with `--ignored --nocapture`) prints the
//! figures of the crate docs' bias table.

use std::f64::consts::PI;

use rand::RngExt;
use roughness::{
    Along, FitWindow, HeightMap, LocalEnsemble, LocalOptions, Measure, SpectrumDetrend,
};

use crate::common::{gaussian, inverse_fft, rng};
use crate::fbm::fbm_profiles;

const HURSTS: [f64; 4] = [0.3, 0.5, 0.7, 0.8];

/// The X traces of `map`, S(k) with the least-squares line removed.
fn along_x_least_squares(map: &HeightMap) -> LocalEnsemble {
    let options = LocalOptions {
        spectrum_detrend: SpectrumDetrend::LeastSquares,
        ..LocalOptions::along(Along::X)
    };
    LocalEnsemble::of(map, options).unwrap()
}

fn profiles_ensemble(profiles: &[Vec<f64>], detrend: SpectrumDetrend) -> LocalEnsemble {
    let map = HeightMap::from_nested(profiles).unwrap();
    let options = LocalOptions {
        spectrum_detrend: detrend,
        ..LocalOptions::along(Along::Y)
    };
    LocalEnsemble::of(&map, options).unwrap()
}

/// ζ of (Δh, w, S) over the default windows.
fn default_estimates(e: &LocalEnsemble) -> [(f64, f64); 3] {
    Measure::ALL.map(|m| {
        let f = e.zeta_default(m).unwrap();
        (f.value, f.error.unwrap())
    })
}

#[test]
fn fbm_profiles_recover_their_hurst_exponent() {
    // 100 profiles of 1024 points per H. Tolerances of the issue: Δh 0.02,
    // w and S 0.05. The least-squares S (the convention before 2026-12-23) cannot meet it above H = 1/2
    // (the jump of the detrended trace's periodic continuation adds a k⁻²
    // spectrum); its measured deficit is pinned instead, and the end-point
    // detrended spectrum must meet 0.05.
    let mut r = rng(2024);
    for hurst in HURSTS {
        let profiles = fbm_profiles(&mut r, hurst, 1024, 100);
        let e = profiles_ensemble(&profiles, SpectrumDetrend::LeastSquares);
        let [(dh, dh_err), (w, w_err), (s, s_err)] = default_estimates(&e);
        eprintln!("H {hurst}: Δh {dh:.4}±{dh_err:.4} w {w:.4}±{w_err:.4} S {s:.4}±{s_err:.4}");
        assert!((dh - hurst).abs() < 0.02, "H {hurst}: ζ_Δh = {dh}");
        assert!((w - hurst).abs() < 0.05, "H {hurst}: ζ_w = {w}");
        if hurst <= 0.5 {
            assert!((s - hurst).abs() < 0.05, "H {hurst}: ζ_S = {s}");
        } else {
            assert!(
                s < hurst - 0.05,
                "H {hurst}: ζ_S = {s} shows no leakage deficit"
            );
        }
        let end = profiles_ensemble(&profiles, SpectrumDetrend::EndPoints);
        let s_end = end.zeta_default(Measure::Spectrum).unwrap().value;
        eprintln!("H {hurst}: S (end points) {s_end:.4}");
        assert!(
            (s_end - hurst).abs() < 0.05,
            "H {hurst}: ζ_S(end points) = {s_end}"
        );
    }
}

/// Periodic isotropic self-affine surface of `lx × ly` (powers of two) by
/// Fourier filtering: complex Gaussian amplitudes with |a(k)| ∝ |k|^−(1+ζ), so
/// the 2D spectrum falls as |k|^−2(1+ζ) and every 1D cut as k^−(1+2ζ); the
/// real part of the inverse transform.
fn fourier_surface(r: &mut impl RngExt, lx: usize, ly: usize, zeta: f64) -> HeightMap {
    let (mut re, mut im) = (vec![0.0; lx * ly], vec![0.0; lx * ly]);
    for x in 0..lx {
        for y in 0..ly {
            let kx = 2.0
                * PI
                * (if x <= lx / 2 {
                    x as f64
                } else {
                    x as f64 - lx as f64
                })
                / lx as f64;
            let ky = 2.0
                * PI
                * (if y <= ly / 2 {
                    y as f64
                } else {
                    y as f64 - ly as f64
                })
                / ly as f64;
            let k = (kx * kx + ky * ky).sqrt();
            let amp = if k == 0.0 { 0.0 } else { k.powf(-(1.0 + zeta)) };
            re[x * ly + y] = amp * gaussian(r);
            im[x * ly + y] = amp * gaussian(r);
        }
    }
    // rows (along y) then columns (along x)
    for x in 0..lx {
        inverse_fft(&mut re[x * ly..(x + 1) * ly], &mut im[x * ly..(x + 1) * ly]);
    }
    for y in 0..ly {
        let mut cr: Vec<f64> = (0..lx).map(|x| re[x * ly + y]).collect();
        let mut ci: Vec<f64> = (0..lx).map(|x| im[x * ly + y]).collect();
        inverse_fft(&mut cr, &mut ci);
        for x in 0..lx {
            re[x * ly + y] = cr[x];
        }
    }
    HeightMap::new(lx, ly, re).unwrap()
}

#[test]
fn rows_of_fbm_are_self_affine_along_y_and_uncorrelated_along_x() {
    // 1024 rows (Y traces) of 64-point fBm, H = 0.7: along y the rows' exponent; along x
    // each column is a set of independent values.
    let mut r = rng(77);
    let rows = fbm_profiles(&mut r, 0.7, 64, 1024);
    let map = HeightMap::from_nested(&rows).unwrap();
    let along_y = LocalEnsemble::of(&map, LocalOptions::along(Along::Y)).unwrap();
    let dh = along_y.zeta_default(Measure::Dh).unwrap().value;
    let w = along_y.zeta_default(Measure::WLocal).unwrap().value;
    assert!(
        (dh - 0.7).abs() < 0.03 && (w - 0.7).abs() < 0.05,
        "{dh} {w}"
    );
    // Along x each column y is 1024 independent values of variance σ_y² = y^2H: Δh(ℓ)² =
    // 2⟨σ²⟩ for every ℓ (ζ = 0); S(k) = ⟨σ²⟩ flat (ζ = −1/2) but for the lowest modes,
    // which the line removal takes; a detrended window of ℓ points keeps ℓ − 2 of its ℓ
    // degrees of freedom, w(ℓ)² = ⟨σ²⟩ (ℓ − 2)/ℓ: the small-window excess of the bias
    // table, exactly.
    // (S with the least-squares line: the line through two noisy end points would add a k⁻²
    // spectrum of its own to these flat ones; Δh and w do not depend on the choice)
    let along_x = along_x_least_squares(&map);
    // The same 1024 rows make every column: their row-to-row noise is common to all
    // strips, which the strip jackknife does not see (crate docs, "Errors").
    let z = along_x.zeta_default(Measure::Dh).unwrap();
    assert!(z.value.abs() < 0.02, "Δh along x: {z:?}");
    let c = along_x.curves().unwrap();
    let sigma2 = c.dh.value[0].powi(2) / 2.0;
    for (l, w) in c.w_local.l.iter().zip(&c.w_local.value) {
        let expected = sigma2 * (l - 2.0) / l;
        assert!(
            (w * w / expected - 1.0).abs() < 0.05,
            "ℓ {l}: {} vs {expected}",
            w * w
        );
    }
    let s_mean = c.spectrum.value[3..256].iter().sum::<f64>() / 253.0;
    // (neighbouring columns hold nearly the same values, so few are independent: 7 % off here)
    assert!(
        (s_mean / sigma2 - 1.0).abs() < 0.1,
        "S {s_mean} vs σ² {sigma2}"
    );
}

#[test]
fn isotropic_fourier_surfaces_give_zeta_in_both_directions() {
    // Rectangular periodic surfaces, 256 × 128, eight samples per ζ.
    for zeta in [0.5, 0.8] {
        for along in [Along::X, Along::Y, Along::Both] {
            let options = LocalOptions::along(along).periodic();
            let mut e = LocalEnsemble::new(options);
            let mut r2 = rng(99 + (zeta * 10.0) as u64);
            for _ in 0..8 {
                e.push_map(&fourier_surface(&mut r2, 256, 128, zeta))
                    .unwrap();
            }
            let [(dh, _), (w, _), (s, _)] = default_estimates(&e);
            eprintln!("ζ {zeta} along {along:?}: Δh {dh:.3} w {w:.3} S {s:.3}");
            // The sharp lattice cutoff of the synthesis and the periodicity bend Δh and w
            // at ζ = 0.8 (bias table: 0.72 at n = 256, 0.70 and 0.68 at n = 128); S,
            // fitted below m = n/8, does not see it.
            let tol = if zeta < 0.6 { 0.05 } else { 0.15 };
            assert!((dh - zeta).abs() < tol, "{along:?} ζ {zeta}: Δh {dh}");
            assert!((w - zeta).abs() < tol, "{along:?} ζ {zeta}: w {w}");
            assert!((s - zeta).abs() < 0.05, "{along:?} ζ {zeta}: S {s}");
        }
    }
}

#[test]
fn jackknife_error_matches_the_spread_of_independent_ensembles() {
    // 24 independent ensembles of 32 fBm profiles (H = 0.5, 256 points): the
    // standard deviation of ζ between them against the mean jackknife error.
    let mut r = rng(31);
    let ensembles: Vec<LocalEnsemble> = (0..24)
        .map(|_| {
            profiles_ensemble(
                &fbm_profiles(&mut r, 0.5, 256, 32),
                SpectrumDetrend::LeastSquares,
            )
        })
        .collect();
    for m in Measure::ALL {
        let fits: Vec<_> = ensembles
            .iter()
            .map(|e| e.zeta_default(m).unwrap())
            .collect();
        let mean = fits.iter().map(|f| f.value).sum::<f64>() / 24.0;
        let spread = (fits.iter().map(|f| (f.value - mean).powi(2)).sum::<f64>() / 23.0).sqrt();
        let jack = fits.iter().map(|f| f.error.unwrap()).sum::<f64>() / 24.0;
        eprintln!("{m:?}: spread {spread:.4}, jackknife {jack:.4}");
        // 24 ensembles fix the spread to about ±15 %
        assert!(
            jack > 0.6 * spread && jack < 1.6 * spread,
            "{m:?}: {jack} vs {spread}"
        );
    }
}

/// Figures of the crate docs' bias table: ζ of 100 fBm profiles (open) per H
/// and n, default windows and variations.
#[test]
#[ignore]
fn bias_table() {
    let mut r = rng(2024);
    for hurst in HURSTS {
        for n in [64usize, 128, 256, 1024] {
            let profiles = fbm_profiles(&mut r, hurst, n, 100);
            let e = profiles_ensemble(&profiles, SpectrumDetrend::LeastSquares);
            let end = profiles_ensemble(&profiles, SpectrumDetrend::EndPoints);
            let q = (n / 4) as f64;
            let f = |e: &LocalEnsemble, m, lo: f64, hi: f64| {
                e.zeta(m, FitWindow::new(lo, hi))
                    .map_or(f64::NAN, |f| f.value)
            };
            let [(dh, dh_e), (w, w_e), (s, s_e)] = default_estimates(&e);
            let s_end = end.zeta_default(Measure::Spectrum).unwrap().value;
            println!(
                "H {hurst} n {n:4}: Δh {dh:.3}±{dh_e:.3} [4,n/4] {:.3} [1,n/2] {:.3} | w {w:.3}±{w_e:.3} [3,n/4] {:.3} [8,n/4] {:.3} [4,n] {:.3} | S {s:.3}±{s_e:.3} [2,n/4] {:.3} [8,n/2] {:.3} end-pt {s_end:.3} end-pt[2,n/4] {:.3}",
                f(&e, Measure::Dh, 4.0, q),
                f(&e, Measure::Dh, 1.0, (n / 2) as f64),
                f(&e, Measure::WLocal, 3.0, q),
                f(&e, Measure::WLocal, 8.0, q),
                f(&e, Measure::WLocal, 4.0, n as f64),
                f(&e, Measure::Spectrum, 2.0, q),
                f(&e, Measure::Spectrum, 8.0, (n / 2) as f64),
                f(&end, Measure::Spectrum, 2.0, q),
            );
        }
    }
    // periodic Fourier surfaces (periodic traces), n = 64 … 256
    for zeta in [0.5, 0.8] {
        for n in [64usize, 128, 256] {
            let mut e = LocalEnsemble::new(LocalOptions::along(Along::Both).periodic());
            for _ in 0..8 {
                e.push_map(&fourier_surface(&mut r, n, n, zeta)).unwrap();
            }
            let [(dh, _), (w, _), (s, _)] = default_estimates(&e);
            let q = (n / 4) as f64;
            println!(
                "Fourier ζ {zeta} n {n}: Δh {dh:.3} [1,n/2] {:.3} [4,n/4] {:.3} | w {w:.3} [8,n/4] {:.3} | S {s:.3} [2,n/4] {:.3}",
                e.zeta(Measure::Dh, FitWindow::new(1.0, (n / 2) as f64))
                    .unwrap()
                    .value,
                e.zeta(Measure::Dh, FitWindow::new(4.0, q)).unwrap().value,
                e.zeta(Measure::WLocal, FitWindow::new(8.0, q))
                    .unwrap()
                    .value,
                e.zeta(Measure::Spectrum, FitWindow::new(2.0, q))
                    .unwrap()
                    .value,
            );
        }
    }
}
