//! One disorder's analysis and the report built from it.

use scaling::{
    DisorderReport, PaperValue, ScalingError, Settings, SizeWindow, disorder_report, report,
    report_csv, report_markdown, results_table,
};

use super::common::*;

const WINDOW: SizeWindow = SizeWindow {
    min_l: 10,
    max_l: 24,
};

fn settings() -> Settings {
    Settings {
        resamples: 200,
        ..Settings::default()
    }
}

fn paper() -> PaperValue {
    PaperValue {
        disorder: 2.0,
        zeta: 0.62,
        zeta_err: 0.02,
        window: vec![10, 13, 16],
        figure: Some(3),
        source: String::new(),
        note: String::new(),
    }
}

fn analysed(sizes: &[usize]) -> DisorderReport {
    let input = disorder(2.0, sizes, 5, 0.6, WINDOW);
    disorder_report(&input, Some(&paper()), &settings()).unwrap()
}

#[test]
fn w_of_each_size_is_the_root_mean_square_and_zeta_is_exact() {
    // Sizes given out of order: the analysis sorts them.
    let d = analysed(&[16, 8, 24, 10, 12, 20]);
    let ls: Vec<usize> = d.sizes.iter().map(|r| r.l).collect();
    assert_eq!(ls, [8, 10, 12, 16, 20, 24]);
    let mean_factor = FACTORS.iter().sum::<f64>() / FACTORS.len() as f64;
    for r in &d.sizes {
        let expected = amplitude(r.l, 0.6) * mean_factor.sqrt();
        assert!((r.w - expected).abs() < 1e-12 * expected, "{r:?}");
        assert_eq!((r.samples, r.planned), (5, 6));
        assert!(r.w_err.unwrap() > 0.0 && r.w_err_bootstrap.unwrap() > 0.0);
        assert_eq!(r.in_fit, WINDOW.contains(r.l));
        assert!((r.w_x_over_w_y.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(r.breaks_mean, 10.0 * r.l as f64);
        assert!((r.cpu_time_s - 7.5).abs() < 1e-12);
    }
    // W ∝ L^0.6 exactly: every fit and slope finds 0.6.
    assert_eq!(d.window, [10, 12, 16, 20, 24]);
    assert!((d.zeta.unwrap() - 0.6).abs() < 1e-10);
    assert!(d.local_slopes.iter().all(|s| (s.zeta - 0.6).abs() < 1e-10));
    assert!(d.windows.iter().all(|w| (w.zeta - 0.6).abs() < 1e-10));
    let c = d.correction.fit.as_ref().unwrap();
    assert_eq!(c.sizes, [8, 10, 12, 16, 20, 24]);
    assert!((c.zeta - 0.6).abs() < 1e-6 && c.b.abs() < 1e-4, "{c:?}");
    assert_eq!(d.samples, 30);
}

#[test]
fn a_new_size_leaves_the_others_bootstrap_unchanged() {
    let small = analysed(&[8, 10, 12, 16]);
    let large = analysed(&[8, 10, 12, 16, 20]);
    for (a, b) in small.sizes.iter().zip(&large.sizes) {
        assert_eq!(a.w_err_bootstrap, b.w_err_bootstrap);
    }
    assert_eq!(small.local_slopes[..], large.local_slopes[..3]);
    // Same input, same bits.
    let again = analysed(&[8, 10, 12, 16]);
    assert_eq!(
        serde_json::to_string(&small).unwrap(),
        serde_json::to_string(&again).unwrap()
    );
}

#[test]
fn fracture_statistics_local_roughness_and_pictures() {
    let d = analysed(&[8, 12, 16]);
    let f = &d.fracture[0];
    assert_eq!((f.samples, f.with_statistics), (5, 3)); // indices 0, 2, 4
    assert!((f.peak_force_mean - 3.0).abs() < 1e-12); // forces 1 … 5
    assert_eq!(f.bursts_displacement.bursts, 12);
    assert!((f.pre_peak_fraction.unwrap() - 1.0 / 80.0).abs() < 1e-15); // (2 − 1)/80 breaks
    assert_eq!(d.local.len(), 3);
    assert_eq!(d.zeta_local.as_ref().map(|h| h.l), None); // 5 samples < 8
    // The two lowest indices of the largest size, whatever their order in the input.
    let files: Vec<&str> = d.pictures.iter().map(|p| p.file.as_str()).collect();
    assert_eq!(
        files,
        ["surface_D2_L16_00000.png", "surface_D2_L16_00001.png"]
    );
    assert_eq!(d.pictures[1].seed, 1001);
    assert_eq!(d.pictures[0].heights.lx(), 16);
}

#[test]
fn bad_inputs_are_errors() {
    let mut input = disorder(2.0, &[8, 10], 3, 0.6, WINDOW);
    input.sizes.push(input.sizes[0].clone());
    assert!(matches!(
        disorder_report(&input, None, &settings()),
        Err(ScalingError::DuplicateSize { l: 8, .. })
    ));
    let mut input = disorder(2.0, &[8, 10], 3, 0.6, WINDOW);
    input.sizes[1].samples.clear();
    assert!(matches!(
        disorder_report(&input, None, &settings()),
        Err(ScalingError::NoSamples { l: 10 })
    ));
    let mut input = disorder(2.0, &[8, 10], 3, 0.6, WINDOW);
    input.sizes[0].samples[0].widths.w_x = f64::NAN;
    assert!(matches!(
        disorder_report(&input, None, &settings()),
        Err(ScalingError::Roughness(_))
    ));
}

#[test]
fn the_report_its_text_and_its_json() {
    let d = analysed(&[8, 10, 12, 16, 20, 24]);
    let (zeta, err) = (d.zeta.unwrap(), d.zeta_err_quoted.unwrap());
    let r = report("a paper", Vec::new(), 0, &settings(), vec![d]);
    assert_eq!((r.samples, r.disorders.len()), (30, 1));
    assert!((r.cpu_time_s - 45.0).abs() < 1e-9);
    assert_eq!(r.bootstrap.resamples, 200);
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["format"], "beamfrac-report/2");
    assert_eq!(json["disorders"][0]["sizes"][0]["L"], 8);
    assert!(json["disorders"][0]["pictures"][0].get("heights").is_none());

    // k σ of the results table, computed here independently.
    let k = (zeta - 0.62) / (err * err + 0.02 * 0.02).sqrt();
    let table = results_table(&r);
    let row = table.lines().nth(2).unwrap();
    assert!(row.starts_with("| 2 | 0.60 ± "), "{row}");
    assert!(row.ends_with(&format!("| {k:.1} |")), "{row}");

    let md = report_markdown(&r);
    assert!(md.contains("## D = 2\n"));
    assert!(md.contains(&format!("**ζ = {zeta:.3} ± {err:.3}**")));
    assert!(md.contains("Paper (Fig. 3): ζ = 0.62 ± 0.02 over L = 10, 13, 16."));
    assert!(md.contains(&table));

    let csv = report_csv(&r);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines.iter().all(|l| l.split(',').count() == 15));
    assert!(lines[1].starts_with("2,8,5,6,"));
    assert!(lines[1].ends_with(",false") && lines[2].ends_with(",true"));
}
