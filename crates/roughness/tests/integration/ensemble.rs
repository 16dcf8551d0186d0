//! Sample averages W(L) = sqrt(<W²>) and their standard errors.

use roughness::{Ensemble, Roughness, RoughnessEnsemble, RoughnessError, SizePoint};

use crate::common::{assert_close, gaussian, rng};

#[test]
fn mean_and_standard_error_by_hand() {
    // W² = 1, 2, 3, 4: mean 5/2, sample variance (9/4 + 1/4 + 1/4 + 9/4)/3 = 5/3,
    // se(mean) = sqrt(5/3)/2, W = sqrt(5/2), se(W) = se(mean)/(2W).
    let e = Ensemble::from_w2([1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(e.count(), 4);
    assert_close(e.mean_w2().unwrap(), 2.5, 1e-15);
    assert_close(e.w2_std().unwrap(), (5.0f64 / 3.0).sqrt(), 1e-15);
    let se_mean = (5.0f64 / 3.0).sqrt() / 2.0;
    assert_close(e.mean_w2_err().unwrap(), se_mean, 1e-15);
    assert_close(e.w().unwrap(), 2.5f64.sqrt(), 1e-15);
    assert_close(e.w_err().unwrap(), se_mean / (2.0 * 2.5f64.sqrt()), 1e-15);

    let p = e.size_point(32.0).unwrap();
    assert_eq!(p.l, 32.0);
    assert_close(p.w, 2.5f64.sqrt(), 1e-15);
    assert_close(p.w_err.unwrap(), se_mean / (2.0 * 2.5f64.sqrt()), 1e-15);
    assert_close(p.ln_w_err().unwrap(), se_mean / 5.0, 1e-15);

    let s = e.summary().unwrap();
    assert_eq!(s.count, 4);
    assert_eq!(s.w, e.w().unwrap());
    assert_eq!(s.w_err, e.w_err());
}

#[test]
fn second_hand_example_averages_squares_not_widths() {
    // Widths 1 and 3: W(L) = sqrt((1 + 9)/2) = sqrt(5), not 2.
    let mut e = Ensemble::new();
    e.push(&Roughness::from_squares(1.0, 1.0)).unwrap();
    e.push(&Roughness::from_squares(9.0, 9.0)).unwrap();
    assert_close(e.w().unwrap(), 5.0f64.sqrt(), 1e-15);
    // s² = ((1-5)² + (9-5)²)/1 = 32, se(mean) = sqrt(32/2) = 4, se(W) = 4/(2 sqrt 5).
    assert_close(e.mean_w2_err().unwrap(), 4.0, 1e-14);
    assert_close(e.w_err().unwrap(), 2.0 / 5.0f64.sqrt(), 1e-14);
}

#[test]
fn one_sample_has_no_error() {
    let e = Ensemble::from_w2([0.25]).unwrap();
    assert_eq!(e.w(), Some(0.5));
    assert_eq!(e.w2_std(), None);
    assert_eq!(e.mean_w2_err(), None);
    assert_eq!(e.w_err(), None);
    assert_eq!(
        e.size_point(8.0).unwrap(),
        SizePoint::without_error(8.0, 0.5)
    );
    assert_eq!(e.summary().unwrap().w_err, None);
}

#[test]
fn empty_ensemble() {
    let e = Ensemble::new();
    assert!(e.is_empty());
    assert_eq!(e.mean_w2(), None);
    assert_eq!(e.w(), None);
    assert_eq!(e.w_err(), None);
    assert_eq!(e.summary(), None);
    assert_eq!(e.size_point(16.0), Err(RoughnessError::EmptyEnsemble));
    assert_eq!(RoughnessEnsemble::new().summary(), None);
}

#[test]
fn identical_samples_have_zero_error() {
    let e = Ensemble::from_w2([2.0; 5]).unwrap();
    assert_eq!(e.w_err(), Some(0.0));
    let flat = Ensemble::from_w2([0.0; 3]).unwrap();
    assert_eq!(flat.w(), Some(0.0));
    assert_eq!(flat.w_err(), Some(0.0));
}

#[test]
fn invalid_samples_are_rejected_and_leave_the_ensemble_unchanged() {
    let mut e = Ensemble::from_w2([1.0, 2.0]).unwrap();
    let before = e;
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            e.push_w2(bad),
            Err(RoughnessError::InvalidSample { .. })
        ));
    }
    assert_eq!(e, before);
    assert!(Ensemble::from_w2([1.0, -0.5]).is_err());

    let mut re = RoughnessEnsemble::new();
    let bad = Roughness {
        w_x: f64::NAN,
        w_y: 1.0,
        w: 1.0,
    };
    assert!(re.push(&bad).is_err());
    assert!(re.is_empty());
}

#[test]
fn merging_equals_pushing_everything() {
    let mut g = rng(21);
    let samples: Vec<f64> = (0..50).map(|_| 3.0 + gaussian(&mut g).abs()).collect();
    let all = Ensemble::from_w2(samples.iter().copied()).unwrap();
    let mut a = Ensemble::from_w2(samples[..17].iter().copied()).unwrap();
    let b = Ensemble::from_w2(samples[17..].iter().copied()).unwrap();
    a.merge(&b);
    a.merge(&Ensemble::new());
    assert_eq!(a.count(), 50);
    assert_close(a.mean_w2().unwrap(), all.mean_w2().unwrap(), 1e-14);
    assert_close(a.w2_std().unwrap(), all.w2_std().unwrap(), 1e-12);
    let mut empty = Ensemble::new();
    empty.merge(&all);
    assert_eq!(empty, all);
}

#[test]
fn large_common_value_keeps_precision() {
    // W² = 1e9 + {1, 2, 3, 4}: same spread as the hand example.
    let e = Ensemble::from_w2([1.0, 2.0, 3.0, 4.0].map(|v| 1.0e9 + v)).unwrap();
    assert_close(e.w2_std().unwrap(), (5.0f64 / 3.0).sqrt(), 1e-6);
}

#[test]
fn roughness_ensemble_tracks_each_direction() {
    let mut re = RoughnessEnsemble::new();
    let samples = [(1.0, 4.0), (3.0, 2.0), (2.0, 0.0)];
    for (x2, y2) in samples {
        re.push(&Roughness::from_squares(x2, y2)).unwrap();
    }
    assert_eq!(re.count(), 3);
    assert_close(re.x().mean_w2().unwrap(), 2.0, 1e-14);
    assert_close(re.y().mean_w2().unwrap(), 2.0, 1e-14);
    // W² per sample = 2.5, 2.5, 1.0 → mean 2.
    assert_close(re.combined().mean_w2().unwrap(), 2.0, 1e-14);
    assert_close(re.combined().w2_std().unwrap(), 0.75f64.sqrt(), 1e-14);
    let s = re.summary().unwrap();
    assert_eq!(s.count, 3);
    assert_eq!(s.w_x.count, 3);
    let mut other = RoughnessEnsemble::new();
    other.push(&Roughness::from_squares(5.0, 5.0)).unwrap();
    re.merge(&other);
    assert_eq!(re.count(), 4);
    assert_close(re.x().mean_w2().unwrap(), 11.0 / 4.0, 1e-14);

    let json = serde_json::to_string(&s).unwrap();
    let back: roughness::RoughnessSummary = serde_json::from_str(&json).unwrap();
    assert_eq!(back, s);
}
