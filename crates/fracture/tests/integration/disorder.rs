//! Threshold streams and files.

use fracture::{ThresholdSet, ThresholdsFile};
use lattice::Lattice;

use super::common::thresholds;

#[test]
fn tails_follow_the_sign_of_d() {
    for (d, lo, hi) in [(2.0, 0.0, 1.0), (-4.0, 1.0, f64::INFINITY)] {
        let t = thresholds(6, d, 1);
        let lat = *t.lattice();
        let mut mean_r = 0.0;
        let mut n = 0.0;
        for b in lat.beams() {
            let th = t.get(b).unwrap();
            for v in [th.axial, th.bending] {
                assert!(
                    v > lo - 1e-300 && v <= hi.max(1.0) || (d < 0.0 && v >= 1.0),
                    "D={d}: {v}"
                );
                mean_r += v.powf(1.0 / d);
                n += 1.0;
            }
        }
        mean_r /= n;
        assert!(
            (mean_r - 0.5).abs() < 0.02,
            "r must be uniform: mean {mean_r}"
        );
        if d > 0.0 {
            assert!(lat.beams().all(|b| t.get(b).unwrap().axial <= 1.0));
        } else {
            assert!(lat.beams().all(|b| t.get(b).unwrap().axial >= 1.0));
        }
    }
    let t = thresholds(4, 0.0, 3);
    assert!(
        t.lattice()
            .beams()
            .all(|b| t.get(b).unwrap().axial == 1.0 && t.get(b).unwrap().bending == 1.0)
    );
}

#[test]
fn stream_depends_only_on_seed_and_slot() {
    let a = thresholds(4, 2.0, 9);
    let b = thresholds(5, 2.0, 9);
    let c = thresholds(4, 2.0, 10);
    let (la, lb) = (*a.lattice(), *b.lattice());
    let mut shared = 0;
    for s in 0..la.slot_count() {
        if la.beam_exists(s) && lb.beam_exists(s) {
            assert_eq!(a.get(s), b.get(s), "slot {s}");
            shared += 1;
        }
    }
    assert!(shared > 50);
    let differ = la.beams().filter(|&s| a.get(s) != c.get(s)).count();
    assert_eq!(
        differ,
        la.beam_count(),
        "another seed gives other thresholds"
    );
    // axial and bending thresholds are different draws, and every beam's are its own
    assert!(
        la.beams()
            .all(|s| a.get(s).unwrap().axial != a.get(s).unwrap().bending)
    );
    let mut axial: Vec<f64> = la.beams().map(|s| a.get(s).unwrap().axial).collect();
    axial.sort_by(f64::total_cmp);
    axial.dedup();
    assert_eq!(axial.len(), la.beam_count());
    assert!(la.beams().all(|s| a.get(s).is_some()));
    assert!(
        (0..la.slot_count())
            .filter(|&s| !la.beam_exists(s))
            .all(|s| a.get(s).is_none())
    );
}

#[test]
fn files_round_trip_exactly_and_bad_files_are_refused() {
    let t = thresholds(4, -4.0, 2);
    let text = t.to_json();
    let back = ThresholdSet::from_json(&text).unwrap();
    assert_eq!(back, t);
    let file: ThresholdsFile = serde_json::from_str(&text).unwrap();
    assert_eq!(file.t_a.len(), 3 * 64);
    assert!(
        file.t_a[3 * Lattice::new(4).unwrap().node(3, 0, 0)].is_none(),
        "null where no beam"
    );

    let mut short = file.clone();
    short.t_a.pop();
    assert!(
        ThresholdSet::from_file(&short)
            .unwrap_err()
            .to_string()
            .contains("entries")
    );
    let mut negative = file.clone();
    negative.t_m[0] = Some(-1.0);
    assert!(
        ThresholdSet::from_file(&negative)
            .unwrap_err()
            .to_string()
            .contains("positive")
    );
    let mut zero = file.clone();
    zero.t_a[0] = Some(0.0);
    assert!(ThresholdSet::from_file(&zero).is_err());
    let mut missing = file.clone();
    missing.t_a[1] = None;
    assert!(ThresholdSet::from_file(&missing).is_err());
    let mut extra = file.clone();
    extra.t_a[3 * 3] = Some(1.0); // slot (3,0,0) X leaves the cube
    assert!(ThresholdSet::from_file(&extra).is_err());
    assert!(ThresholdSet::from_json("{not json").is_err());
    assert!(ThresholdSet::generate(&Lattice::new(3).unwrap(), f64::NAN, 1).is_err());
}
