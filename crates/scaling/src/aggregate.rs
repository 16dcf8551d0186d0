//! From plain samples to the report: per disorder and size W(L), the headline ζ over the
//! disorder's window, and the finite-size analysis.
//!
//! Contract: a sample's widths are taken as given (a caller that read them from files checks
//! them against the stored heights first); the samples of one disorder are one model (one
//! criterion, notch and sides), their sizes distinct. Per size, `W(L) = √⟨W²⟩` with its
//! delta-method error ([`roughness::RoughnessEnsemble`]) and bootstrap resamples
//! ([`size_stats`]); ζ over the sizes of [`DisorderSamples::window`] that have samples
//! ([`fit_rows`]); then the local slopes, the window fits, the correction fit, the local
//! roughness and the fracture statistics. [`report`] gathers the disorders into the
//! serialisable [`Report`].

use roughness::{HeightMap, PowerLawFit, RoughnessEnsemble, SizePoint, fit_power_law};

use crate::analysis::{Settings, correction_report, size_stats};
use crate::bootstrap::std_dev;
use crate::error::ScalingError;
use crate::error_notes::error_notes;
use crate::fracture_stats::SizeFracture;
use crate::input::{DisorderSamples, SampleFracture, SizeSamples};
use crate::local::{SizeLocal, difference_distributions, local_headline};
use crate::model::{
    BootstrapInfo, DisorderReport, PaperValue, Report, SizeRow, SizeStats, SourceRow,
    SurfacePicture,
};
use crate::robust::robust_report;
use crate::slopes::local_slopes;
use crate::windows::{SizeWindow, fitted, kind_name, window_fits};

/// Format tag of [`Report`] (`report.json`).
pub const REPORT_FORMAT: &str = "beamfrac-report/2";

/// The error quoted for a fit's ζ: the larger of the fit's and the one scaled by
/// √(χ²/dof), whichever exist.
pub fn quoted_error(fit: &PowerLawFit) -> Option<f64> {
    match (fit.zeta_err, fit.zeta_err_scaled()) {
        (Some(e), Some(s)) => Some(e.max(s)),
        (e, s) => e.or(s),
    }
}

/// One size: its table row and the analysis input.
fn size(
    d: f64,
    input: &SizeSamples,
    settings: &Settings,
) -> Result<(SizeRow, SizeStats), ScalingError> {
    let (l, samples) = (input.l, &input.samples);
    if samples.is_empty() {
        return Err(ScalingError::NoSamples { l });
    }
    let mut ensemble = RoughnessEnsemble::new();
    let mut w2 = Vec::with_capacity(samples.len());
    let mut widths = Vec::with_capacity(samples.len());
    let (mut breaks, mut wall, mut cpu) = (0.0, 0.0, 0.0);
    for s in samples {
        ensemble.push(&s.widths)?;
        w2.push(s.widths.w_squared());
        widths.push(s.widths);
        breaks += s.fracture.broken as f64;
        wall += s.wall_time_s;
        cpu += s.cpu_time_s;
    }
    let n = samples.len();
    let point = ensemble.combined().size_point(l as f64)?;
    let anisotropy = roughness::anisotropy(&widths);
    let stats = size_stats(d, l, &w2, settings)?;
    let row = SizeRow {
        l,
        samples: n,
        planned: input.planned,
        w: point.w,
        w_err: point.w_err,
        w_err_bootstrap: stats.boot.as_deref().and_then(std_dev),
        w_x: ensemble.x().w().unwrap_or(0.0),
        w_y: ensemble.y().w().unwrap_or(0.0),
        w_x_over_w_y: anisotropy.map(|a| a.ratio),
        w_x_over_w_y_err: anisotropy.and_then(|a| a.ratio_err),
        breaks_mean: breaks / n as f64,
        wall_mean_s: wall / n as f64,
        cpu_time_s: cpu,
        in_fit: false,
    };
    Ok((row, stats))
}

/// The analysis of one disorder, beside the paper's value when there is one.
///
/// # Errors
/// A size without samples, two entries for one size, or widths the roughness crate refuses
/// (negative or non-finite).
pub fn disorder_report(
    input: &DisorderSamples,
    paper: Option<&PaperValue>,
    settings: &Settings,
) -> Result<DisorderReport, ScalingError> {
    let d = input.disorder;
    let window = input.window;
    let mut by_size: Vec<&SizeSamples> = input.sizes.iter().collect();
    by_size.sort_by_key(|s| s.l);
    if let Some(pair) = by_size.windows(2).find(|p| p[0].l == p[1].l) {
        return Err(ScalingError::DuplicateSize {
            disorder: d,
            l: pair[0].l,
        });
    }
    let mut rows = Vec::new();
    let mut stats = Vec::new();
    for s in &by_size {
        let (row, st) = size(d, s, settings)?;
        rows.push(row);
        stats.push(st);
    }
    let (fit, fit_error, fitted) = fit_rows(&mut rows, window);
    let windows = window_fits(&stats, window);
    let mut local = Vec::new();
    let mut fracture = Vec::new();
    let largest = by_size.last().map(|s| s.l);
    let mut distributions = Vec::new();
    for s in &by_size {
        let maps: Vec<HeightMap> = s.samples.iter().map(|x| x.heights.clone()).collect();
        local.extend(SizeLocal::of(s.l, &maps, s.boundary));
        if Some(s.l) == largest {
            distributions = difference_distributions(s.l, &maps, s.boundary);
        }
        let summaries: Vec<&SampleFracture> = s.samples.iter().map(|x| &x.fracture).collect();
        fracture.push(SizeFracture::of(s.l, &summaries));
    }
    let correction = correction_report(&stats, settings.correction_min_l, window.max_l);
    let widths: Vec<(usize, Vec<f64>)> = by_size
        .iter()
        .map(|s| (s.l, s.samples.iter().map(|x| x.widths.w).collect()))
        .collect();
    let robust = robust_report(d, &widths, &fitted, settings);
    Ok(DisorderReport {
        disorder: d,
        zeta: fit.as_ref().map(|f| f.zeta),
        zeta_err: fit.as_ref().and_then(|f| f.zeta_err),
        zeta_err_scaled: fit.as_ref().and_then(|f| f.zeta_err_scaled()),
        zeta_err_quoted: fit.as_ref().and_then(quoted_error),
        zeta_err_bootstrap: windows
            .iter()
            .find(|w| w.headline && w.sizes == fitted)
            .and_then(|w| w.zeta_err_bootstrap),
        chi2_per_dof: fit.as_ref().and_then(|f| f.chi2_per_dof),
        intercept: fit.as_ref().map(|f| f.intercept),
        fit_kind: fit.as_ref().map(|f| kind_name(f.kind)),
        fit_error,
        fit_rule: format!(
            "every size with {} ≤ L ≤ {} that has samples (from the campaign file); a size \
             with one sample has no error and is left out while two sizes have errors",
            window.min_l, window.max_l
        ),
        fit_min_l: window.min_l,
        fit_max_l: window.max_l,
        window: fitted,
        paper: paper.cloned(),
        samples: by_size.iter().map(|s| s.samples.len()).sum(),
        cpu_time_s: rows.iter().map(|r| r.cpu_time_s).sum(),
        sizes: rows,
        local_slopes: local_slopes(&stats),
        windows,
        correction,
        robust,
        pictures: pictures(d, by_size.last().copied()),
        difference_distributions: distributions,
        zeta_local: local_headline(&local),
        local,
        fracture,
    })
}

/// The ζ fit of `rows` over `window` (the [`fitted`] sizes among those in it with samples):
/// the fit or why there is none, and the sizes it used; marks each row's `in_fit`.
pub fn fit_rows(
    rows: &mut [SizeRow],
    window: SizeWindow,
) -> (Option<PowerLawFit>, Option<String>, Vec<usize>) {
    let in_window: Vec<SizePoint> = rows
        .iter()
        .filter(|r| window.contains(r.l))
        .map(SizeRow::point)
        .collect();
    let points: Vec<SizePoint> = fitted(&in_window, |p| p.w_err.is_some())
        .into_iter()
        .copied()
        .collect();
    let (fit, error) = match fit_power_law(&points, ..) {
        Ok(f) => (Some(f), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let fitted: Vec<usize> = fit.as_ref().map_or(Vec::new(), |f| {
        f.sizes.iter().map(|&l| l as usize).collect()
    });
    for row in rows.iter_mut() {
        row.in_fit = fitted.contains(&row.l);
    }
    (fit, error, fitted)
}

/// Samples pictured per disorder: the lowest indices of the largest size.
pub const PICTURES_PER_DISORDER: usize = 2;

/// The crack surfaces of the [`PICTURES_PER_DISORDER`] lowest-index samples of the largest
/// size (the same samples whatever else a campaign adds).
fn pictures(d: f64, largest: Option<&SizeSamples>) -> Vec<SurfacePicture> {
    let Some(size) = largest else {
        return Vec::new();
    };
    let mut chosen: Vec<_> = size.samples.iter().collect();
    chosen.sort_by_key(|s| s.index);
    chosen
        .into_iter()
        .take(PICTURES_PER_DISORDER)
        .map(|s| SurfacePicture {
            l: size.l,
            index: s.index,
            seed: s.seed,
            file: format!("surface_D{d}_L{}_{:05}.png", size.l, s.index),
            heights: s.heights.clone(),
        })
        .collect()
}

/// The report of the analysed `disorders` (in the order given): `reference` is the citation
/// of the paper compared with, `sources` the inputs read and `duplicates` the inputs found
/// twice and merged (0 for data not read from files).
pub fn report(
    reference: &str,
    sources: Vec<SourceRow>,
    duplicates: usize,
    settings: &Settings,
    disorders: Vec<DisorderReport>,
) -> Report {
    Report {
        format: REPORT_FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        reference: reference.into(),
        sources,
        samples: disorders.iter().map(|d| d.samples).sum(),
        duplicates,
        cpu_time_s: disorders.iter().map(|d| d.cpu_time_s).sum(),
        bootstrap: BootstrapInfo {
            resamples: settings.resamples,
            seed: settings.seed,
        },
        errors: error_notes(settings),
        disorders,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(l: usize, samples: usize) -> SizeRow {
        let w = 0.3 * (l as f64).powf(0.6);
        SizeRow {
            l,
            samples,
            planned: 10,
            w: if samples > 1 { w } else { 3.0 * w },
            w_err: (samples > 1).then_some(0.02 * w),
            w_err_bootstrap: None,
            w_x: w,
            w_y: w,
            w_x_over_w_y: None,
            w_x_over_w_y_err: None,
            breaks_mean: 0.0,
            wall_mean_s: 0.0,
            cpu_time_s: 0.0,
            in_fit: false,
        }
    }

    #[test]
    fn a_new_size_with_one_sample_stays_out_of_the_headline_fit() {
        let mut rows = vec![row(8, 50), row(10, 20), row(12, 10), row(16, 1)];
        let window = SizeWindow {
            min_l: 10,
            max_l: 16,
        };
        let (fit, error, fitted) = fit_rows(&mut rows, window);
        let fit = fit.expect("a fit");
        assert!(error.is_none());
        assert_eq!(fitted, [10, 12]);
        assert_eq!(fit.kind, roughness::FitKind::Weighted);
        assert!((fit.zeta - 0.6).abs() < 1e-10, "{}", fit.zeta);
        let marks: Vec<bool> = rows.iter().map(|r| r.in_fit).collect();
        assert_eq!(marks, [false, true, true, false]);
    }
}
