//! Local measures worked out by hand on 4- and 5-point traces, and the crate
//! against a plain re-implementation of the docs/model.md formulas on random maps.

use std::f64::consts::PI;

use roughness::{
    Along, Boundary, FitWindow, HeightMap, LocalCurves, LocalEnsemble, LocalOptions, Measure,
    RoughnessError, SpectrumDetrend, height_differences,
};

use crate::common::{assert_close, brute_force_detrended_variance, gaussian, rng};
use crate::dft::naive_dft_power;

fn one_trace(h: &[f64], boundary: Boundary) -> LocalCurves {
    LocalEnsemble::of_profiles(&[h], boundary)
        .unwrap()
        .curves()
        .unwrap()
}

#[track_caller]
fn assert_values(got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len(), "{got:?} vs {expected:?}");
    for (a, b) in got.iter().zip(expected) {
        assert_close(*a, *b, 1e-13);
    }
}

#[test]
fn open_four_point_trace_by_hand() {
    // h = 0, 1, 0, 2.
    // Δh(1): differences 1, −1, 2 → ⟨δ²⟩ = 6/3 = 2; ⟨δ⁴⟩ = 18/3 = 6 → kurtosis 6/4 − 3 = −1.5.
    // Δh(2): differences 0, 1 → ⟨δ²⟩ = 1/2; ⟨δ⁴⟩ = 1/2 → kurtosis (1/2)/(1/4) − 3 = −1.
    // w(3): window 0,1,0 has no slope, residuals −1/3, 2/3, −1/3 → variance 2/9;
    //       window 1,0,2: mean 1, slope 1/2, residuals 1/2, −1, 1/2 → variance 1/2;
    //       w(3)² = (2/9 + 1/2)/2 = 13/36.
    // w(4): the whole trace: mean 3/4, slope 5/2 / 5 = 1/2, residuals 0, 1/2, −1, 1/2
    //       → variance 3/8 (= W² of the trace).
    // S by default (the line through the end points): end_point_detrending_by_hand.
    // S with the least-squares line: h̃ = 0, 1/2, −1, 1/2. F_1 = Σ h̃_j (−i)^j
    //    = −i/2 + 1 + i/2 = 1 → S = 1/4 at k = π/2; F_2 = Σ h̃_j (−1)^j = −1/2 − 1 − 1/2
    //    = −2 → S = 4/4 = 1 at k = π.
    let c = one_trace(&[0.0, 1.0, 0.0, 2.0], Boundary::Open);
    assert_values(&c.spectrum.value, &[17.0 / 36.0, 25.0 / 36.0]);
    let options = LocalOptions {
        spectrum_detrend: SpectrumDetrend::LeastSquares,
        ..LocalOptions::along(Along::Y)
    };
    let map = HeightMap::from_nested(&[[0.0, 1.0, 0.0, 2.0]]).unwrap();
    let lsq = LocalEnsemble::of(&map, options).unwrap().curves().unwrap();
    assert_eq!(
        (&lsq.dh, &lsq.w_local),
        (&c.dh, &c.w_local),
        "S alone depends on it"
    );
    let c = lsq;
    assert_values(&c.dh.l, &[1.0, 2.0]);
    assert_values(&c.dh.value, &[2f64.sqrt(), 0.5f64.sqrt()]);
    assert_values(&c.kurtosis.value, &[-1.5, -1.0]);
    assert_values(&c.w_local.l, &[3.0, 4.0]);
    assert_values(&c.w_local.value, &[13f64.sqrt() / 6.0, 0.375f64.sqrt()]);
    assert_values(&c.spectrum.k, &[PI / 2.0, PI]);
    assert_values(&c.spectrum.value, &[0.25, 1.0]);
}

#[test]
fn periodic_four_point_trace_by_hand() {
    // h = 0, 1, 0, 2 on a ring.
    // Δh(1): 1, −1, 2 and the wrap h(0) − h(3) = −2 → ⟨δ²⟩ = 10/4; ⟨δ⁴⟩ = 34/4
    //        → kurtosis 8.5/6.25 − 3 = −1.64.
    // Δh(2): 0, 1, 0, −1 → ⟨δ²⟩ = 1/2, ⟨δ⁴⟩ = 1/2 → kurtosis −1.
    // w(3), mean removed, four wrapped windows: 0,1,0 → 2/9; 1,0,2 → 2/3; 0,2,0 → 8/9;
    //       2,0,1 → 2/3; mean 11/18.  w(4): one window, deviations −3/4, 1/4, −3/4, 5/4
    //       → variance 11/16.
    // S: h̃ = −3/4, 1/4, −3/4, 5/4. F_1 = −3/4 − i/4 + 3/4 + 5i/4 = i → 1/4;
    //    F_2 = −3/4 − 1/4 − 3/4 − 5/4 = −3 → 9/4.
    let c = one_trace(&[0.0, 1.0, 0.0, 2.0], Boundary::Periodic);
    assert_values(&c.dh.value, &[2.5f64.sqrt(), 0.5f64.sqrt()]);
    assert_values(&c.kurtosis.value, &[8.5 / 6.25 - 3.0, -1.0]);
    assert_values(
        &c.w_local.value,
        &[(11.0f64 / 18.0).sqrt(), (11.0f64 / 16.0).sqrt()],
    );
    assert_values(&c.spectrum.value, &[0.25, 2.25]);
}

#[test]
fn periodic_five_point_spike_by_hand() {
    // h = 1, 0, 0, 0, 0 on a ring (odd n: the Bluestein path).
    // Δh(ℓ), ℓ = 1, 2: the spike gives one −1 and one +1 among 5 pairs → ⟨δ²⟩ = 2/5 and
    //   ⟨δ⁴⟩ = 2/5 → kurtosis (2/5)/(4/25) − 3 = −1/2.
    // w(ℓ), ℓ < 5: ℓ of the 5 windows hold the spike, each with variance (1/ℓ)(1 − 1/ℓ)
    //   → w² = (ℓ − 1)/(5ℓ): 2/15, 3/20; w(5)² = (1/5)(4/5) = 4/25.
    // S: h̃ = δ_j0 − 1/5; for m ≠ 0 the constant drops out, F_m = 1 → S = 1/5.
    let c = one_trace(&[1.0, 0.0, 0.0, 0.0, 0.0], Boundary::Periodic);
    assert_values(&c.dh.value, &[0.4f64.sqrt(), 0.4f64.sqrt()]);
    assert_values(&c.kurtosis.value, &[-0.5, -0.5]);
    assert_values(&c.w_local.l, &[3.0, 4.0, 5.0]);
    assert_values(
        &c.w_local.value,
        &[
            (2.0f64 / 15.0).sqrt(),
            (3.0f64 / 20.0).sqrt(),
            0.16f64.sqrt(),
        ],
    );
    assert_values(&c.spectrum.k, &[2.0 * PI / 5.0, 4.0 * PI / 5.0]);
    assert_values(&c.spectrum.value, &[0.2, 0.2]);
}

#[test]
fn end_point_detrending_by_hand() {
    // h = 0, 1, 0, 2: the line through the end points is 2j/3, so
    // h̃ = 0, 1/3, −4/3, 0. F_1 = −i/3 + 4/3 → |F|² = 17/9 → S = 17/36;
    // F_2 = −1/3 − 4/3 = −5/3 → S = 25/36.
    let map = HeightMap::from_nested(&[[0.0, 1.0, 0.0, 2.0]]).unwrap();
    let options = LocalOptions {
        spectrum_detrend: SpectrumDetrend::EndPoints,
        ..LocalOptions::along(Along::Y)
    };
    let c = LocalEnsemble::of(&map, options).unwrap().curves().unwrap();
    assert_values(&c.spectrum.value, &[17.0 / 36.0, 25.0 / 36.0]);
    // the convention (2026-12-23): the default
    assert_eq!(
        LocalOptions::default().spectrum_detrend,
        SpectrumDetrend::EndPoints
    );
}

/// Independent pooled sums of the docs/model.md formulas over a set of traces.
struct Reference {
    dh2: Vec<(f64, f64)>,
    dh4: Vec<f64>,
    w2: Vec<(f64, f64)>,
    s: Vec<(f64, f64, f64)>, // (m/n, sum, count)
}

fn reference(traces: &[Vec<f64>], periodic: bool, detrend: SpectrumDetrend) -> Reference {
    let longest = traces.iter().map(Vec::len).max().unwrap();
    let mut r = Reference {
        dh2: vec![(0.0, 0.0); longest + 1],
        dh4: vec![0.0; longest + 1],
        w2: vec![(0.0, 0.0); longest + 1],
        s: Vec::new(),
    };
    for h in traces {
        let n = h.len();
        for l in 1..=n / 2 {
            let pairs = if periodic { n } else { n - l };
            for i in 0..pairs {
                let d = h[(i + l) % n] - h[i];
                r.dh2[l].0 += d * d;
                r.dh2[l].1 += 1.0;
                r.dh4[l] += d.powi(4);
            }
        }
        for l in 3..=n {
            let starts = if !periodic {
                n - l + 1
            } else if l == n {
                1
            } else {
                n
            };
            for a in 0..starts {
                let window: Vec<f64> = (a..a + l).map(|i| h[i % n]).collect();
                let v = if periodic {
                    let mean = window.iter().sum::<f64>() / l as f64;
                    window.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / l as f64
                } else {
                    brute_force_detrended_variance(&window)
                };
                r.w2[l].0 += v;
                r.w2[l].1 += 1.0;
            }
        }
        // h̃: the mean, the line through the end points, or the least-squares line by the
        // raw-sum normal equations; then the plain DFT.
        let h_tilde: Vec<f64> = if periodic {
            let mean = h.iter().sum::<f64>() / n as f64;
            h.iter().map(|x| x - mean).collect()
        } else if detrend == SpectrumDetrend::EndPoints {
            let rise = h[n - 1] - h[0];
            h.iter()
                .enumerate()
                .map(|(i, v)| v - (h[0] + rise * i as f64 / (n - 1) as f64))
                .collect()
        } else {
            let nf = n as f64;
            let sx: f64 = (0..n).map(|i| i as f64).sum();
            let sxx: f64 = (0..n).map(|i| (i * i) as f64).sum();
            let sy: f64 = h.iter().sum();
            let sxy: f64 = h.iter().enumerate().map(|(i, v)| i as f64 * v).sum();
            let det = nf * sxx - sx * sx;
            let (c, b) = ((sy * sxx - sx * sxy) / det, (nf * sxy - sx * sy) / det);
            h.iter()
                .enumerate()
                .map(|(i, v)| v - c - b * i as f64)
                .collect()
        };
        for (i, p) in naive_dft_power(&h_tilde).into_iter().enumerate() {
            let key = (i + 1) as f64 / n as f64;
            match r.s.iter_mut().find(|e| (e.0 - key).abs() < 1e-12) {
                Some(e) => {
                    e.1 += p / n as f64;
                    e.2 += 1.0;
                }
                None => r.s.push((key, p / n as f64, 1.0)),
            }
        }
    }
    r.s.sort_by(|a, b| a.0.total_cmp(&b.0));
    r
}

fn compare(c: &LocalCurves, r: &Reference) {
    let dh: Vec<(f64, f64)> = (1..r.dh2.len())
        .filter(|&l| r.dh2[l].1 > 0.0)
        .map(|l| (l as f64, (r.dh2[l].0 / r.dh2[l].1).sqrt()))
        .collect();
    assert_eq!(c.dh.l.len(), dh.len());
    for (i, (l, v)) in dh.iter().enumerate() {
        assert_eq!(c.dh.l[i], *l);
        assert_close(c.dh.value[i], *v, 1e-12);
        let lu = *l as usize;
        let k = r.dh2[lu].1 * r.dh4[lu] / (r.dh2[lu].0 * r.dh2[lu].0) - 3.0;
        assert_close(c.kurtosis.value[i], k, 1e-12);
    }
    let w: Vec<(f64, f64)> = (3..r.w2.len())
        .filter(|&l| r.w2[l].1 > 0.0)
        .map(|l| (l as f64, (r.w2[l].0 / r.w2[l].1).sqrt()))
        .collect();
    assert_eq!(c.w_local.l.len(), w.len());
    for (i, (l, v)) in w.iter().enumerate() {
        assert_eq!(c.w_local.l[i], *l);
        assert_close(c.w_local.value[i], *v, 1e-10);
    }
    assert_eq!(c.spectrum.k.len(), r.s.len());
    for (i, (key, sum, count)) in r.s.iter().enumerate() {
        assert_close(c.spectrum.k[i], 2.0 * PI * key, 1e-14);
        assert_close(c.spectrum.value[i], sum / count, 1e-11);
    }
}

fn x_traces(map: &HeightMap) -> Vec<Vec<f64>> {
    (0..map.ly()).map(|y| map.x_trace(y).collect()).collect()
}

fn y_traces(map: &HeightMap) -> Vec<Vec<f64>> {
    (0..map.lx()).map(|x| map.y_trace(x).to_vec()).collect()
}

#[test]
fn rectangular_maps_match_a_plain_reimplementation() {
    let mut g = rng(21);
    for (lx, ly) in [(9usize, 14usize), (16, 5), (12, 12)] {
        // rough, with a large offset and a tilt
        let map = HeightMap::from_fn(lx, ly, |x, y| {
            1.0e3 + 0.3 * x as f64 - 0.2 * y as f64 + gaussian(&mut g)
        })
        .unwrap();
        for boundary in [Boundary::Open, Boundary::Periodic] {
            let periodic = boundary == Boundary::Periodic;
            for (along, traces) in [
                (Along::X, x_traces(&map)),
                (Along::Y, y_traces(&map)),
                (Along::Both, [x_traces(&map), y_traces(&map)].concat()),
            ] {
                for detrend in [SpectrumDetrend::EndPoints, SpectrumDetrend::LeastSquares] {
                    let options = LocalOptions {
                        along,
                        boundary,
                        spectrum_detrend: detrend,
                    };
                    let c = LocalEnsemble::of(&map, options).unwrap().curves().unwrap();
                    compare(&c, &reference(&traces, periodic, detrend));
                }
            }
        }
    }
}

#[test]
fn ensembles_pool_every_trace_of_every_sample() {
    // Three samples of different sizes pooled = one reference over all their traces.
    let mut g = rng(8);
    let maps: Vec<HeightMap> = [(6usize, 10usize), (10, 6), (8, 8)]
        .iter()
        .map(|&(lx, ly)| HeightMap::from_fn(lx, ly, |_, _| gaussian(&mut g)).unwrap())
        .collect();
    let mut e = LocalEnsemble::new(LocalOptions::default());
    let mut traces = Vec::new();
    for m in &maps {
        e.push_map(m).unwrap();
        traces.extend(x_traces(m));
        traces.extend(y_traces(m));
    }
    assert_eq!(e.samples(), 3);
    assert_eq!(e.traces(), traces.len() as u64);
    assert_eq!(e.shortest_trace(), Some(6));
    // the default S(k): the end points' line removed
    compare(
        &e.curves().unwrap(),
        &reference(&traces, false, SpectrumDetrend::EndPoints),
    );
}

#[test]
fn directions_swap_under_transposition() {
    let mut g = rng(4);
    let map = HeightMap::from_fn(11, 7, |_, _| gaussian(&mut g)).unwrap();
    let t = map.transposed();
    let a = LocalEnsemble::of(&map, LocalOptions::along(Along::X)).unwrap();
    let b = LocalEnsemble::of(&t, LocalOptions::along(Along::Y)).unwrap();
    assert_eq!(a.curves().unwrap(), b.curves().unwrap());
    // w(n) along X is W_x of the map: the window of all points is the trace.
    let c = a.curves().unwrap();
    let r = roughness::Roughness::of(&map);
    assert_close(*c.w_local.value.last().unwrap(), r.w_x, 1e-12);
}

#[test]
fn height_differences_match_dh_and_kurtosis() {
    let mut g = rng(6);
    let map = HeightMap::from_fn(10, 13, |_, _| gaussian(&mut g)).unwrap();
    for boundary in [Boundary::Open, Boundary::Periodic] {
        let options = LocalOptions {
            boundary,
            ..LocalOptions::default()
        };
        let c = LocalEnsemble::of(&map, options).unwrap().curves().unwrap();
        for l in 1..=5usize {
            let d = height_differences(&map, Along::Both, boundary, l).unwrap();
            let pairs = if boundary == Boundary::Open {
                13 * (10 - l) + 10 * (13 - l)
            } else {
                2 * 130
            };
            assert_eq!(d.len(), pairs);
            let m2 = d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64;
            let m4 = d.iter().map(|v| v.powi(4)).sum::<f64>() / d.len() as f64;
            assert_close(c.dh.value[l - 1], m2.sqrt(), 1e-12);
            assert_close(c.kurtosis.value[l - 1], m4 / (m2 * m2) - 3.0, 1e-12);
        }
    }
    assert!(matches!(
        height_differences(&map, Along::Both, Boundary::Open, 6),
        Err(RoughnessError::InvalidLag { l: 6, .. })
    ));
}

#[test]
fn exact_power_law_gives_its_exponent_in_any_window() {
    // A trace whose Δh is not a power law cannot be built by hand, but the fit
    // itself can be checked: a ramp h = i has Δh(ℓ) = ℓ exactly (ζ = 1) and no
    // kurtosis (all differences equal: ⟨δ⁴⟩/⟨δ²⟩² = 1 → −2).
    let c = LocalEnsemble::of_profiles(
        &[(0..32).map(f64::from).collect::<Vec<_>>()],
        Boundary::Open,
    )
    .unwrap();
    let fit = c.zeta(Measure::Dh, FitWindow::new(2.0, 16.0)).unwrap();
    assert_close(fit.value, 1.0, 1e-12);
    assert_eq!((fit.l_min, fit.l_max, fit.points), (2.0, 16.0, 15));
    assert_eq!(fit.error, None, "one trace: no jackknife");
    for k in c.curves().unwrap().kurtosis.value {
        assert_close(k, -2.0, 1e-12);
    }
}

/// Issue #38: an 8 × 8 map (a crack surface of L = 8) has too few modes for the default S(k)
/// window but fits Δh and w; `zetas` gives each measure its own outcome, equal to the
/// single-measure fits.
#[test]
fn each_measure_is_fitted_where_the_map_allows() {
    let map = HeightMap::from_fn(8, 8, |x, y| {
        ((x * 5 + y * 3) % 7) as f64 + 0.1 * (x * y) as f64
    })
    .unwrap();
    let e = LocalEnsemble::of(&map, LocalOptions::default()).unwrap();
    let z = e.zetas(None);
    assert_eq!(z.dh, e.zeta_default(Measure::Dh));
    assert_eq!(z.w_local, e.zeta_default(Measure::WLocal));
    assert!(z.dh.as_ref().unwrap().value.is_finite());
    assert!(z.w_local.as_ref().unwrap().value.is_finite());
    // 2π/k = 8/m inside min(8, 8/6) … 2: only m = 4
    assert!(matches!(
        z.spectrum,
        Err(RoughnessError::TooFewLags {
            measure: "spectrum",
            found: 1,
            needed: 3,
            ..
        })
    ));
    for m in Measure::ALL {
        assert_eq!(z.get(m), &e.zeta_default(m));
    }
    // from 12 points on every default window holds enough lags
    let twelve = HeightMap::from_fn(12, 12, |x, y| ((x * 5 + y * 3) % 7) as f64).unwrap();
    let z = LocalEnsemble::of(&twelve, LocalOptions::default())
        .unwrap()
        .zetas(None);
    assert!(Measure::ALL.iter().all(|&m| z.get(m).is_ok()), "{z:?}");
    // one window for all: each measure is fitted or refused on its own
    let window = FitWindow::new(1.0, 3.0);
    let z = e.zetas(Some(window));
    assert_eq!(z.dh, e.zeta(Measure::Dh, window));
    assert!(z.dh.is_ok());
    assert!(matches!(
        z.w_local,
        Err(RoughnessError::TooFewLags {
            measure: "w_local",
            found: 1,
            ..
        })
    ));
    // an empty ensemble: every measure says so
    let empty = LocalEnsemble::new(LocalOptions::default()).zetas(None);
    for m in Measure::ALL {
        assert_eq!(empty.get(m), &Err(RoughnessError::EmptyEnsemble));
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let narrow = HeightMap::from_fn(3, 10, |x, y| (x * y) as f64).unwrap();
    assert!(matches!(
        LocalEnsemble::of(&narrow, LocalOptions::default()),
        Err(RoughnessError::TraceTooShort {
            along: "x",
            len: 3,
            ..
        })
    ));
    // the short direction unused: fine
    assert!(LocalEnsemble::of(&narrow, LocalOptions::along(Along::Y)).is_ok());
    // a map too small for the default windows
    // (5-point traces: lags 1 and 2 only)
    let small = HeightMap::from_fn(5, 5, |x, y| ((x * 7 + y * 3) % 5) as f64).unwrap();
    let e = LocalEnsemble::of(&small, LocalOptions::default()).unwrap();
    assert!(matches!(
        e.zeta_default(Measure::Dh),
        Err(RoughnessError::TooFewLags { measure: "dh", .. })
    ));
    // flat traces
    let flat = HeightMap::from_fn(32, 32, |_, _| 1.0).unwrap();
    let e = LocalEnsemble::of(&flat, LocalOptions::default()).unwrap();
    assert!(matches!(
        e.zeta_default(Measure::WLocal),
        Err(RoughnessError::NonPositiveLocal { .. })
    ));
    assert!(e.curves().unwrap().kurtosis.l.is_empty());
    for bad in [
        (f64::NAN, 4.0),
        (4.0, 2.0),
        (0.0, 4.0),
        (1.0, f64::INFINITY),
    ] {
        assert!(matches!(
            e.zeta(Measure::Dh, FitWindow::new(bad.0, bad.1)),
            Err(RoughnessError::InvalidWindow { .. })
        ));
    }
    assert!(matches!(
        LocalEnsemble::new(LocalOptions::default()).curves(),
        Err(RoughnessError::EmptyEnsemble)
    ));
}
