//! Damaged files (issue #38): `thresholds.json` (`ThresholdSet::from_json`), the lines of
//! `events.jsonl` (`BreakEvent`) and `summary.json` (`SampleSummary`), fed truncations,
//! flipped bits and values of the wrong type, are refused with an error, never a panic; what
//! a damaged thresholds file may still pass as is a valid thresholds set.

use fracture::{BreakEvent, SampleSummary, SolverSettings, ThresholdSet};
use proptest::prelude::*;
use test_support::damage::{config, flipped, replace_field, truncated, wrong_value};

use super::common::{run, thresholds};

/// The three files of a direct-solver run at L = 3 (events: the first line).
fn files() -> &'static (String, String, String) {
    static ONCE: std::sync::OnceLock<(String, String, String)> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let t = thresholds(3, 2.0, 7);
        let result = run(&t, SolverSettings::Direct);
        let summary = SampleSummary::new(
            &t,
            &result,
            Default::default(),
            SolverSettings::Direct,
            fracture::CriterionKind::Hhr,
        )
        .expect("a split run");
        (
            t.to_json(),
            serde_json::to_string(&result.events[0]).unwrap(),
            serde_json::to_string_pretty(&summary).unwrap(),
        )
    })
}

/// `text` (JSON) with its `k`-th path replaced by `by` ([`replace_field`]): the new text,
/// the path, and whether the old value had `by`'s JSON type.
fn replaced(text: &str, k: usize, by: serde_json::Value) -> (String, String, bool) {
    let mut value: serde_json::Value = serde_json::from_str(text).unwrap();
    let (path, same) = replace_field(&mut value, k, by);
    (value.to_string(), path, same)
}

/// The fixture is what the tests below damage: a valid file of each kind.
#[test]
fn the_undamaged_files_load() {
    let (t, e, s) = files();
    let set = ThresholdSet::from_json(t).unwrap();
    assert_eq!(set.lattice().size(), 3);
    assert_eq!(serde_json::from_str::<BreakEvent>(e).unwrap().step, 1);
    assert_eq!(serde_json::from_str::<SampleSummary>(s).unwrap().l, 3);
}

proptest! {
    #![proptest_config(config(48))]

    /// Cut short: always an error.
    #[test]
    fn truncated_files_are_refused(cut in 0.0..1.0f64) {
        let (t, e, s) = files();
        let err = ThresholdSet::from_json(truncated(t, cut)).unwrap_err();
        prop_assert!(err.to_string().contains("thresholds"), "{}", err);
        prop_assert!(serde_json::from_str::<BreakEvent>(truncated(e, cut)).is_err());
        prop_assert!(serde_json::from_str::<SampleSummary>(truncated(s, cut)).is_err());
    }

    /// A value of the wrong type: always an error.
    #[test]
    fn wrong_types_are_refused(k in 0..256usize, by in wrong_value()) {
        let (t, e, s) = files();
        let (text, path, same) = replaced(t, k, by.clone());
        prop_assert!(same || ThresholdSet::from_json(&text).is_err(), "thresholds {} accepted", path);
        let (text, path, same) = replaced(e, k, by.clone());
        prop_assert!(same || serde_json::from_str::<BreakEvent>(&text).is_err(), "event {} accepted", path);
        let (text, path, same) = replaced(s, k, by);
        // `criterion` and `version` are free text
        prop_assert!(
            same || serde_json::from_str::<SampleSummary>(&text).is_err(),
            "summary {} accepted",
            path
        );
    }

    /// A flipped bit never panics; a thresholds file that still loads is a valid set of the
    /// same lattice (every threshold positive and finite: `from_json` checks them).
    #[test]
    fn flipped_bits_never_panic(at in 0.0..1.0f64, bit in 0..8u8) {
        let (t, e, s) = files();
        if let Ok(set) = ThresholdSet::from_json(&flipped(t, at, bit)) {
            let lat = *set.lattice();
            prop_assert_eq!(lat.size(), 3);
            for b in (0..lat.slot_count()).filter(|&b| lat.beam_exists(b)) {
                let th = set.get(b);
                prop_assert!(
                    th.is_some_and(|t| [t.axial, t.bending].iter().all(|v| v.is_finite() && *v > 0.0)),
                    "beam {}: {:?}",
                    b,
                    th
                );
            }
        }
        let _ = serde_json::from_str::<BreakEvent>(&flipped(e, at, bit));
        let _ = serde_json::from_str::<SampleSummary>(&flipped(s, at, bit));
    }
}
