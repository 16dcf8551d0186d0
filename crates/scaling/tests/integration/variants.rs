//! Model variants compared over the intersection of their windows.

use scaling::{
    ModelReport, Settings, SizeWindow, compare, disorder_report, report, variants_markdown,
};

use super::common::*;

fn model(label: &str, paper: bool, zeta: f64, window: SizeWindow) -> ModelReport {
    let settings = Settings {
        resamples: 50,
        ..Settings::default()
    };
    let input = disorder(4.0, &[8, 10, 12, 16, 20], 4, zeta, window);
    let d = disorder_report(&input, None, &settings).unwrap();
    ModelReport {
        label: label.into(),
        paper_model: paper,
        report: report("", Vec::new(), 0, &settings, vec![d]),
    }
}

#[test]
fn variants_share_the_intersection_of_their_windows() {
    let models = [
        model(
            "hhr",
            true,
            0.6,
            SizeWindow {
                min_l: 8,
                max_l: 16,
            },
        ),
        model(
            "mises",
            false,
            0.7,
            SizeWindow {
                min_l: 10,
                max_l: 20,
            },
        ),
    ];
    let (comparison, series) = compare(&models);
    assert_eq!(comparison.rows.len(), 2);
    for r in &comparison.rows {
        assert_eq!(r.window, [10, 12, 16]);
        assert_eq!(r.samples_in_window, 12);
    }
    let (hhr, mises) = (&comparison.rows[0], &comparison.rows[1]);
    assert!((hhr.zeta.unwrap() - 0.6).abs() < 1e-10);
    assert!(hhr.delta_zeta.is_none());
    assert!((mises.delta_zeta.unwrap() - 0.1).abs() < 1e-10);
    let e = (hhr.zeta_err.unwrap().powi(2) + mises.zeta_err.unwrap().powi(2)).sqrt();
    assert!((mises.delta_zeta_err.unwrap() - e).abs() < 1e-15);
    // One figure for the disorder, its series refitted over the common window.
    assert_eq!(series.len(), 1);
    assert_eq!(series[0].names, ["hhr", "mises"]);
    assert!(series[0].reports.iter().all(|r| r.window == [10, 12, 16]));
    assert!(variants_markdown(&comparison.rows).contains("| 4 | mises | 10, 12, 16 |"));
}
