//! Synthetic self-affine profiles and surfaces of known Hurst exponent H:
//! the full pipeline (trace width → ensemble → weighted log-log fit) must
//! return ζ ≈ H.
//!
//! Every profile carries a random global drift. Drift removal makes it
//! irrelevant; without it the variance grows like L² and ζ → 1. Dividing by
//! the trace length matters too: an unnormalised sum of squares gives
//! ζ = H + 1/2. `wrong_statistics_fail_the_same_check` verifies that the
//! tolerance used here rejects both mistakes.

use rand::RngExt;
use roughness::{
    Ensemble, HeightMap, PowerLawFit, Roughness, RoughnessEnsemble, SizePoint, detrended_variance,
    fit_power_law,
};

use crate::common::{fourier_profile, random_walk, rng};

const SIZES: [usize; 6] = [16, 32, 64, 128, 256, 512];
/// Allowed |ζ − H|. Over seeds 0..12 the random walks gave ζ = 0.494–0.512
/// (fit error ≈ 0.005) and the H = 0.8 Fourier profiles ζ = 0.805–0.810
/// (error ≈ 0.003, a small systematic excess from lattice-scale
/// corrections), so 0.05 is ≥ 8σ away; wrong statistics miss by ≥ 0.2.
/// (Small H such as 0.3 has strong corrections to scaling at these sizes,
/// ζ ≈ 0.35, so it is not tested with this tolerance.)
const TOLERANCE: f64 = 0.05;
/// Length of the periodic Fourier profiles that windows are cut from
/// (16 × the largest window, so the periodicity does not show).
const FOURIER_LENGTH: usize = 8192;

/// The per-trace statistic: the crate's, or a deliberately wrong one.
#[derive(Clone, Copy, Debug)]
enum Statistic {
    /// `roughness::detrended_variance`.
    Detrended,
    /// Variance about the mean without drift removal (wrong).
    NotDetrended,
    /// Detrended sum of squares not divided by the length (wrong).
    NotNormalised,
}

impl Statistic {
    fn of(self, profile: &[f64]) -> f64 {
        match self {
            Statistic::Detrended => detrended_variance(profile),
            Statistic::NotDetrended => {
                let n = profile.len() as f64;
                let mean = profile.iter().sum::<f64>() / n;
                profile.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / n
            }
            Statistic::NotNormalised => detrended_variance(profile) * profile.len() as f64,
        }
    }
}

fn add_drift(profile: &mut [f64], slope: f64) {
    for (i, h) in profile.iter_mut().enumerate() {
        *h += slope * i as f64;
    }
}

fn points(ensembles: &[Ensemble]) -> Vec<SizePoint> {
    SIZES
        .iter()
        .zip(ensembles)
        .map(|(&l, e)| e.size_point(l as f64).unwrap())
        .collect()
}

fn fit(points: &[SizePoint]) -> PowerLawFit {
    let fit = fit_power_law(points, 16.0..=512.0).unwrap();
    assert_eq!(fit.sizes.len(), SIZES.len());
    fit
}

/// Brownian random walks (H = 1/2), `samples` independent walks per size.
fn random_walk_fit(seed: u64, samples: usize, stat: Statistic) -> PowerLawFit {
    let mut g = rng(seed);
    let ensembles: Vec<Ensemble> = SIZES
        .iter()
        .map(|&l| {
            let mut e = Ensemble::new();
            for _ in 0..samples {
                let mut h = random_walk(&mut g, l);
                let slope = g.random_range(-1.0..1.0);
                add_drift(&mut h, slope);
                e.push_w2(stat.of(&h)).unwrap();
            }
            e
        })
        .collect();
    fit(&points(&ensembles))
}

/// Fourier-synthesised profiles of exponent `hurst`; every window of each
/// size is one sample.
fn fourier_fit(seed: u64, profiles: usize, hurst: f64, stat: Statistic) -> PowerLawFit {
    let mut g = rng(seed);
    let mut ensembles = vec![Ensemble::new(); SIZES.len()];
    for _ in 0..profiles {
        let mut h = fourier_profile(&mut g, FOURIER_LENGTH, hurst);
        let slope = g.random_range(-0.05..0.05);
        add_drift(&mut h, slope);
        for (e, &l) in ensembles.iter_mut().zip(&SIZES) {
            for window in h.chunks_exact(l) {
                e.push_w2(stat.of(window)).unwrap();
            }
        }
    }
    fit(&points(&ensembles))
}

#[track_caller]
fn assert_zeta(fit: &PowerLawFit, hurst: f64) {
    assert!(
        (fit.zeta - hurst).abs() < TOLERANCE,
        "ζ = {} ± {:?}, expected {hurst} ± {TOLERANCE}; fit {fit:?}",
        fit.zeta,
        fit.zeta_err
    );
}

#[test]
fn random_walk_gives_zeta_one_half() {
    let fit = random_walk_fit(2014, 400, Statistic::Detrended);
    assert_zeta(&fit, 0.5);
    assert!(fit.zeta_err.unwrap() < 0.02, "{fit:?}");
}

#[test]
fn fourier_profiles_give_zeta_point_eight() {
    let fit = fourier_fit(68, 24, 0.8, Statistic::Detrended);
    assert_zeta(&fit, 0.8);
}

#[test]
fn wrong_statistics_fail_the_same_check() {
    for stat in [Statistic::NotDetrended, Statistic::NotNormalised] {
        let walk = random_walk_fit(2014, 400, stat);
        assert!(
            (walk.zeta - 0.5).abs() > 2.0 * TOLERANCE,
            "{stat:?}: {walk:?}"
        );
        let fourier = fourier_fit(68, 24, 0.8, stat);
        assert!(
            (fourier.zeta - 0.8).abs() > 2.0 * TOLERANCE,
            "{stat:?}: {fourier:?}"
        );
    }
}

/// Surfaces h(x, y) = f(x) + g(y) + tilt with independent random walks f, g:
/// every X trace is f plus a constant, every Y trace g plus a constant, so
/// W_x, W_y and W all scale with ζ = 1/2.
#[test]
fn random_walk_surfaces_give_zeta_one_half_in_both_directions() {
    let mut g = rng(77);
    let sizes = &SIZES[..5]; // up to 256 to keep the test fast
    let mut ensembles = Vec::new();
    for &l in sizes {
        let mut e = RoughnessEnsemble::new();
        for _ in 0..120 {
            let f = random_walk(&mut g, l);
            let h = random_walk(&mut g, l);
            let (a, b) = (g.random_range(-1.0..1.0), g.random_range(-1.0..1.0));
            let map =
                HeightMap::from_fn(l, l, |x, y| f[x] + h[y] + a * x as f64 + b * y as f64).unwrap();
            let r = Roughness::of(&map);
            // The map's widths are exactly the profiles' widths.
            let (fx, gy) = (detrended_variance(&f), detrended_variance(&h));
            assert!((r.w_x_squared() - fx).abs() <= 1e-9 * fx.max(1.0));
            assert!((r.w_y_squared() - gy).abs() <= 1e-9 * gy.max(1.0));
            e.push(&r).unwrap();
        }
        ensembles.push(e);
    }
    let window = 16.0..=256.0;
    for (name, pick) in [
        (
            "w_x",
            (|e: &RoughnessEnsemble| *e.x()) as fn(&RoughnessEnsemble) -> Ensemble,
        ),
        ("w_y", |e| *e.y()),
        ("w", |e| *e.combined()),
    ] {
        let pts: Vec<SizePoint> = sizes
            .iter()
            .zip(&ensembles)
            .map(|(&l, e)| pick(e).size_point(l as f64).unwrap())
            .collect();
        let fit = fit_power_law(&pts, window.clone()).unwrap();
        assert!((fit.zeta - 0.5).abs() < TOLERANCE, "{name}: {fit:?}");
    }
}
