//! Bursts, damage profiles and the break of peak force (docs/model.md "Local roughness and fracture
//! statistics"), on hand-made sequences and on a real run.

use fracture::{
    BreakEvent, CriterionKind, FractureStatistics, RunSettings, SampleSummary, Silent, Simulation,
    SolverSettings, burst_sizes,
};
use roughness::HeightMap;

use super::common::thresholds;

fn event(step: usize, z: usize, lambda: f64, force: f64) -> BreakEvent {
    BreakEvent {
        step,
        beam: 0,
        x: 0,
        y: 0,
        z,
        axis: 2,
        lambda,
        force,
        a: 0.0,
        m: 0.0,
        iterations: None,
        residual: None,
        recovery: None,
    }
}

#[test]
fn bursts_start_at_strict_records() {
    assert_eq!(burst_sizes([]), Vec::<usize>::new());
    assert_eq!(burst_sizes([0.5]), vec![1]);
    // Falling sequence: one burst of everything.
    assert_eq!(burst_sizes([3.0, 2.0, 1.0]), vec![3]);
    // Rising sequence: every break is a record.
    assert_eq!(burst_sizes([1.0, 2.0, 3.0]), vec![1, 1, 1]);
    // A value equal to the record is not a record; 1.1 < 1.2 joins the second burst.
    assert_eq!(burst_sizes([1.0, 0.8, 1.0, 1.2, 1.1, 1.3]), vec![3, 2, 1]);
    // The record is the maximum of all earlier values, not the last burst's start.
    assert_eq!(burst_sizes([1.0, 5.0, 2.0, 4.0, 4.5, 6.0]), vec![1, 4, 1]);
}

#[test]
fn statistics_of_a_hand_made_run() {
    // Forces 1, 3, 2, 4 (peak, step 4), 1.5; λ 1, 0.9, 1.1, 1.0, 1.2.
    let events = [
        event(1, 0, 1.0, 1.0),
        event(2, 1, 0.9, 3.0),
        event(3, 1, 1.1, 2.0),
        event(4, 2, 1.0, 4.0),
        event(5, 2, 1.2, 1.5),
    ];
    // Mean height 2.5 rounds up to plane 3.
    let map = HeightMap::new(2, 1, vec![2.0, 3.0]).unwrap();
    let s = FractureStatistics::of(4, &events, &map).unwrap();
    assert_eq!(s.peak_step, 4);
    // λ records: 1.0 (step 1), 1.1 (step 3), 1.2 (step 5).
    assert_eq!(s.bursts_displacement, vec![2, 2, 1]);
    // Force records before the peak: 1 (step 1), 3 (step 2); step 3 joins.
    assert_eq!(s.bursts_force, vec![1, 2]);
    assert_eq!(s.damage.crack_plane, 3);
    assert_eq!(s.damage.before_peak, vec![1, 2, 0, 0]);
    assert_eq!(s.damage.whole_run, vec![1, 2, 2, 0]);
    let rel: Vec<_> = s.damage.relative(&s.damage.whole_run).collect();
    assert_eq!(rel, vec![(-3, 1), (-2, 2), (-1, 2), (0, 0)]);

    // Mean 2.4 rounds down; the first of two equal peak forces is the peak.
    let map = HeightMap::new(5, 1, vec![2.0, 2.0, 2.0, 3.0, 3.0]).unwrap();
    let tied = [event(1, 0, 1.0, 2.0), event(2, 3, 0.5, 2.0)];
    let s = FractureStatistics::of(4, &tied, &map).unwrap();
    assert_eq!((s.damage.crack_plane, s.peak_step), (2, 1));
    assert!(s.bursts_force.is_empty());
    assert_eq!(s.damage.before_peak, vec![0; 4]);
    assert!(FractureStatistics::of(4, &[], &map).is_none());
}

#[test]
fn a_run_records_its_statistics_and_old_summaries_still_load() {
    let t = thresholds(5, 2.0, 11);
    let settings = RunSettings {
        solver: SolverSettings::Direct,
        ..RunSettings::default()
    };
    let result = Simulation::new(&t, settings)
        .unwrap()
        .run(&mut Silent)
        .unwrap();
    let summary = SampleSummary::new(
        &t,
        &result,
        Default::default(),
        SolverSettings::Direct,
        CriterionKind::Hhr,
    )
    .unwrap();
    let s = summary.statistics.as_ref().expect("statistics recorded");
    let n = result.events.len();
    assert_eq!(s.peak_step, result.peak().unwrap().step);
    assert_eq!(s.bursts_displacement.iter().sum::<usize>(), n);
    assert_eq!(s.bursts_force.iter().sum::<usize>(), s.peak_step - 1);
    assert_eq!(s.damage.whole_run.iter().sum::<usize>(), n);
    assert_eq!(s.damage.before_peak.iter().sum::<usize>(), s.peak_step - 1);
    // Every break is at or above the crack plane's neighbourhood: the crack is where damage is.
    let mean_h = summary.heights.iter().flatten().sum::<f64>() / 25.0;
    assert!((s.damage.crack_plane as f64 - mean_h).abs() <= 0.5);

    // Round trip, and a summary written before the statistics existed reads as `None`.
    let text = serde_json::to_string(&summary).unwrap();
    let back: SampleSummary = serde_json::from_str(&text).unwrap();
    assert_eq!(back, summary);
    let old = include_str!("../../../../data/regression/L5_D2_seed42/summary.json");
    let old: SampleSummary = serde_json::from_str(old).unwrap();
    assert!(old.statistics.is_none());
}
