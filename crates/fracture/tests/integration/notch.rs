//! The edge notch (docs/model.md "Model variants"): which beams, and that they are no breaks.

use std::collections::BTreeSet;

use fracture::{CriterionKind, FractureError, RunSettings, Silent, SolverSettings, notch_beams};
use lattice::Lattice;

use super::common::thresholds;

#[test]
fn the_notch_is_the_z_beams_below_the_middle_plane_up_to_depth_n() {
    for (l, n) in [(6, 2), (7, 3), (4, 1), (5, 4)] {
        let lat = Lattice::new(l).unwrap();
        let beams = notch_beams(&lat, n).unwrap();
        assert_eq!(beams.len(), n * l, "L = {l}, N = {n}");
        // c = ⌊L/2⌋ − 1: 2 for L = 6 and 7, 1 for L = 4 and 5
        let c = [(6, 2), (7, 2), (4, 1), (5, 1)]
            .iter()
            .find(|p| p.0 == l)
            .unwrap()
            .1;
        let mut want = BTreeSet::new();
        for x in 0..n {
            for y in 0..l {
                // b = 3 (x + L (y + L c)) + 2
                want.insert(3 * (x + l * (y + l * c)) + 2);
            }
        }
        let got: BTreeSet<usize> = beams.iter().copied().collect();
        assert_eq!(got, want, "L = {l}, N = {n}");
        for &b in &beams {
            let (x, _, z, axis) = lat.beam_coords(b);
            assert!(x < n && z == c && axis.index() == 2);
            assert!(lat.beam_exists(b));
        }
    }
    assert!(
        notch_beams(&Lattice::new(5).unwrap(), 0)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn a_notch_of_l_or_more_is_refused() {
    let lat = Lattice::new(5).unwrap();
    for n in [5, 6, 100] {
        let err = notch_beams(&lat, n).unwrap_err();
        assert!(matches!(err, FractureError::BadNotch(_)), "{err}");
        assert!(err.to_string().contains("less than L = 5"), "{err}");
    }
    let t = thresholds(5, 2.0, 1);
    let settings = RunSettings {
        notch: 5,
        ..RunSettings::default()
    };
    assert!(CriterionKind::Hhr.simulation(&t, settings).is_err());
}

#[test]
fn notch_beams_are_gone_before_loading_and_are_no_breaks() {
    let (l, n) = (6, 2);
    let t = thresholds(l, 2.0, 3);
    let notch: BTreeSet<usize> = notch_beams(t.lattice(), n).unwrap().into_iter().collect();
    let run = |notch| {
        let settings = RunSettings {
            solver: SolverSettings::Direct,
            notch,
            ..RunSettings::default()
        };
        CriterionKind::Hhr
            .simulation(&t, settings)
            .unwrap()
            .run(&mut Silent)
            .unwrap()
    };
    let plain = run(0);
    assert!(notch.len() == n * l);
    let notched = run(n);
    assert_eq!(notched.events[0].step, 1);
    for (i, e) in notched.events.iter().enumerate() {
        assert_eq!(e.step, i + 1);
        assert!(!notch.contains(&e.beam), "notch beam {} broke", e.beam);
    }
    // The notch carries no load: the unit-load force of the first state is below the
    // intact L²/(L−1) = 7.2 (the first break's force / λ is that unit force).
    let unit = |r: &fracture::RunResult| r.events[0].force / r.events[0].lambda;
    assert!(
        (unit(&plain) - 36.0 / 5.0).abs() < 1e-12,
        "{}",
        unit(&plain)
    );
    assert!(unit(&notched) < 36.0 / 5.0 - 1e-3, "{}", unit(&notched));
}
