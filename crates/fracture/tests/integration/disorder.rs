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

const REGRESSION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/regression/L5_D2_seed42/thresholds.json"
);

/// t_A and t_M of every beam are those of the committed two-array file (drawn before t_V
/// and t_T existed), bit for bit; t_V and t_T are new draws of their own.
#[test]
fn shear_and_torsion_streams_leave_axial_and_bending_unchanged() {
    let old = ThresholdSet::from_json(&std::fs::read_to_string(REGRESSION).unwrap()).unwrap();
    assert!(!old.has_shear_torsion());
    let new = thresholds(5, 2.0, 42);
    assert!(new.has_shear_torsion());
    let lat = *new.lattice();
    for b in 0..lat.slot_count() {
        match (old.get(b), new.get(b)) {
            (None, None) => {}
            (Some(o), Some(n)) => {
                assert_eq!(o.axial.to_bits(), n.axial.to_bits(), "t_A of {b}");
                assert_eq!(o.bending.to_bits(), n.bending.to_bits(), "t_M of {b}");
                assert!(o.shear.is_nan() && o.torsion.is_nan());
                for v in [n.shear, n.torsion] {
                    assert!(v > 0.0 && v <= 1.0, "{v}");
                }
                // four different draws
                let all = [n.axial, n.bending, n.shear, n.torsion];
                for i in 0..4 {
                    for j in 0..i {
                        assert_ne!(all[i], all[j], "beam {b}");
                    }
                }
            }
            other => panic!("slot {b}: {other:?}"),
        }
    }
    // t_V and t_T follow t = r^D: with D = 2, √t is uniform on (0, 1]
    let big = thresholds(8, 2.0, 5);
    for pick in [
        |t: fracture::Threshold| t.shear,
        |t: fracture::Threshold| t.torsion,
    ] {
        let r: Vec<f64> = big
            .lattice()
            .beams()
            .map(|b| pick(big.get(b).unwrap()).sqrt())
            .collect();
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "mean of r {mean}");
    }
}

#[test]
fn files_hold_four_arrays_and_old_two_array_files_replay() {
    let t = thresholds(4, -4.0, 9);
    let text = t.to_json();
    for key in ["\"t_A\"", "\"t_M\"", "\"t_V\"", "\"t_T\""] {
        assert!(text.contains(key), "{key}");
    }
    assert_eq!(ThresholdSet::from_json(&text).unwrap(), t);
    // an old file is read and written back as it was
    let old_text = std::fs::read_to_string(REGRESSION).unwrap();
    let old = ThresholdSet::from_json(&old_text).unwrap();
    assert_eq!(ThresholdSet::from_json(&old.to_json()).unwrap(), old);
    let back: serde_json::Value = serde_json::from_str(&old.to_json()).unwrap();
    let orig: serde_json::Value = serde_json::from_str(&old_text).unwrap();
    assert_eq!(back, orig);
    // one of the two new arrays alone is refused
    let mut file: ThresholdsFile = serde_json::from_str(&text).unwrap();
    file.t_t = None;
    let err = ThresholdSet::from_file(&file).unwrap_err().to_string();
    assert!(err.contains("t_V and t_T"), "{err}");
    // a null t_V of a beam is refused as for t_A
    let mut file: ThresholdsFile = serde_json::from_str(&text).unwrap();
    file.t_v.as_mut().unwrap()[2] = None;
    let err = ThresholdSet::from_file(&file).unwrap_err().to_string();
    assert!(err.contains("beam 2 has a null threshold (t_V)"), "{err}");
}

#[test]
fn criteria_with_shear_refuse_an_old_file_and_the_others_run_it() {
    let old = ThresholdSet::from_json(&std::fs::read_to_string(REGRESSION).unwrap()).unwrap();
    let settings = fracture::RunSettings {
        solver: fracture::SolverSettings::Direct,
        ..fracture::RunSettings::default()
    };
    for k in fracture::CriterionKind::ALL {
        let sim = k.simulation(&old, settings);
        if k.uses_shear_torsion() {
            let err = sim.err().unwrap().to_string();
            assert!(
                err.starts_with(&format!("criterion {} needs", k.name())),
                "{err}"
            );
        } else {
            let r = sim.unwrap().run(&mut fracture::Silent).unwrap();
            assert_eq!(r.ending, fracture::Ending::Split);
        }
    }
}

/// A disorder so strong that some `r^D` is 0 or infinite in double precision is refused when
/// the thresholds are drawn, naming the beam and the draw (it made a NaN load, or no loaded
/// beam, at the first break, and a file that would not load back); `|D| = 19` draws every
/// threshold finite and positive, and its file loads back.
#[test]
fn a_disorder_too_strong_for_doubles_is_refused_when_drawn() {
    let lattice = Lattice::new(4).unwrap();
    for (d, zero_or_inf) in [(1000.0, 0.0), (-1000.0, f64::INFINITY)] {
        let err = ThresholdSet::generate(&lattice, d, 1).unwrap_err();
        let fracture::FractureError::DisorderTooStrong {
            disorder,
            beam,
            r,
            value,
            ..
        } = err
        else {
            panic!("{err}")
        };
        assert_eq!((disorder, value), (d, zero_or_inf));
        assert!(
            lattice.beam_exists(beam) && r > 0.0 && r < 1.0,
            "{beam} {r}"
        );
        assert_eq!(r.powf(d), value);
        let text = err.to_string();
        assert!(text.contains(&format!("D = {d} is too strong")), "{text}");
    }
    // the smallest draw, 2⁻⁵³, stays a positive finite threshold up to |D| = 19, not at 21
    let r_min = 0.5f64.powi(53);
    for d in [19.0, -19.0] {
        let t = fracture::threshold_from_uniform(r_min, d);
        assert!(t.is_finite() && t > 0.0, "{d}: {t}");
    }
    assert_eq!(fracture::threshold_from_uniform(r_min, 21.0), 0.0);
    assert_eq!(
        fracture::threshold_from_uniform(r_min, -21.0),
        f64::INFINITY
    );
    for d in [19.0, -19.0] {
        let set = ThresholdSet::generate(&lattice, d, 1).unwrap();
        let back = ThresholdSet::from_file(&set.to_file()).unwrap();
        assert_eq!(back.to_json(), set.to_json());
    }
}
