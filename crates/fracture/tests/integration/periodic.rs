//! Periodic sides (docs/model.md "Model variants") in the breaking loop: CG against the direct solver
//! for every criterion with and without a notch, thresholds of the wrap beams and their
//! replay, and the summary (the first break is tested in `breaking_loop`, beside the open
//! cube's).

use fracture::{
    CriterionKind, Ending, FractureError, PreconditionerKind, RunResult, RunSettings,
    SampleSummary, Silent, SolverSettings, ThresholdSet,
};
use lattice::{Lattice, Sides};
use roughness::{Boundary, HeightMap, Roughness};

use super::common::assert_same_sequence;

fn periodic(l: usize, d: f64, seed: u64) -> ThresholdSet {
    ThresholdSet::generate(&Lattice::with_sides(l, Sides::Periodic).unwrap(), d, seed).unwrap()
}

fn settings(solver: SolverSettings, notch: usize) -> RunSettings {
    RunSettings {
        solver,
        notch,
        sides: Sides::Periodic,
        ..RunSettings::default()
    }
}

fn run_with(t: &ThresholdSet, kind: CriterionKind, s: RunSettings) -> RunResult {
    kind.simulation(t, s).unwrap().run(&mut Silent).unwrap()
}

/// AMG-CG breaks the same beams as the direct solver on periodic lattices, for every
/// criterion, with and without a notch; some wrap beams break along the way.
#[test]
fn periodic_iterative_equals_direct_for_every_criterion_and_notch() {
    let cg = SolverSettings::Cg {
        preconditioner: PreconditionerKind::Amg,
        rel_tol: 1e-8,
        lambda_tol: Some(1e-8),
        max_iter: 50_000,
    };
    let mut wraps = 0;
    for (i, kind) in CriterionKind::ALL.into_iter().enumerate() {
        for notch in [0, 2] {
            let (l, d, seed) = (5 + i % 2, [2.0, -4.0][i % 2], 10 + i as u64);
            let t = periodic(l, d, seed);
            let direct = run_with(&t, kind, settings(SolverSettings::Direct, notch));
            let iterative = run_with(&t, kind, settings(cg, notch));
            assert_eq!(direct.ending, Ending::Split);
            let what = format!("{kind}, notch {notch}, L = {l}");
            assert_same_sequence(&direct, &iterative, 1e-6, &what);
            wraps += direct
                .events
                .iter()
                .filter(|e| t.lattice().is_wrap_beam(e.beam))
                .count();
        }
    }
    assert!(wraps > 0, "no wrap beam broke in any sample");
}

/// Wrap beams draw thresholds from their slots like all others: the beams an open lattice
/// has keep theirs; the file records the sides and replays, and a mismatch is an error.
#[test]
fn wrap_beams_have_thresholds_of_their_own_and_files_replay_with_their_sides() {
    let (l, d, seed) = (4, 2.0, 42);
    let open = ThresholdSet::generate(&Lattice::new(l).unwrap(), d, seed).unwrap();
    let per = periodic(l, d, seed);
    let lat = *per.lattice();
    for b in 0..lat.slot_count() {
        match (open.get(b), per.get(b)) {
            (Some(a), Some(p)) => assert_eq!(a, p, "slot {b}"),
            (None, Some(p)) => {
                assert!(lat.is_wrap_beam(b), "slot {b}");
                assert!(p.axial > 0.0 && p.axial <= 1.0 && p.torsion <= 1.0);
            }
            (None, None) => assert!(!lat.beam_exists(b)),
            (Some(_), None) => panic!("slot {b}: an open beam is missing"),
        }
    }
    let text = per.to_json();
    assert!(text.contains(r#""sides":"periodic""#), "{}", &text[..80]);
    assert!(
        !open.to_json().contains("sides"),
        "open files stay as they were"
    );
    let back = ThresholdSet::from_json(&text).unwrap();
    assert_eq!(back, per);
    assert_eq!(back.lattice().sides(), Sides::Periodic);
    // the same file without its sides: its wrap slots hold thresholds an open lattice lacks
    let stripped = text.replace(r#","sides":"periodic""#, "");
    let err = ThresholdSet::from_json(&stripped).unwrap_err();
    assert!(err.to_string().contains("holds no beam"), "{err}");
    // replayed with settings of the other sides
    let s = RunSettings::default();
    let err = CriterionKind::Hhr.simulation(&back, s).err().unwrap();
    assert!(matches!(err, FractureError::SidesMismatch { .. }), "{err}");
    assert_eq!(
        err.to_string(),
        "the thresholds belong to a lattice with periodic sides, the run asks for open sides"
    );
    let s = RunSettings {
        sides: Sides::Periodic,
        ..RunSettings::default()
    };
    assert!(CriterionKind::Hhr.simulation(&open, s).is_err());
    let bad = text.replace("periodic", "twisted");
    assert!(ThresholdSet::from_json(&bad).is_err());
}

/// A periodic summary says so and its widths are those of periodic traces (mean removed);
/// an open summary has no `sides` field at all.
#[test]
fn periodic_summary_records_sides_and_periodic_widths() {
    let t = periodic(5, 2.0, 3);
    let s = settings(SolverSettings::Direct, 0);
    let r = run_with(&t, CriterionKind::Hhr, s);
    let summary = SampleSummary::new(&t, &r, s.params, s.solver, CriterionKind::Hhr).unwrap();
    assert_eq!(summary.sides, Sides::Periodic);
    let json = serde_json::to_string(&summary).unwrap();
    assert!(json.contains(r#""sides":"periodic""#));
    let map = HeightMap::from_nested(&summary.heights).unwrap();
    let w = Roughness::of_traces(&map, Boundary::Periodic);
    assert_eq!((summary.w_x, summary.w_y, summary.w), (w.w_x, w.w_y, w.w));
    let back: SampleSummary = serde_json::from_str(&json).unwrap();
    assert_eq!(back, summary);
    let open = ThresholdSet::generate(&Lattice::new(5).unwrap(), 2.0, 3).unwrap();
    let s = RunSettings {
        solver: SolverSettings::Direct,
        ..RunSettings::default()
    };
    let r = CriterionKind::Hhr
        .simulation(&open, s)
        .unwrap()
        .run(&mut Silent)
        .unwrap();
    let summary = SampleSummary::new(&open, &r, s.params, s.solver, CriterionKind::Hhr).unwrap();
    assert_eq!(summary.sides, Sides::Open);
    assert!(!serde_json::to_string(&summary).unwrap().contains("sides"));
}
