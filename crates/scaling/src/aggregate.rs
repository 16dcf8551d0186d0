//! From loaded samples to the report: per disorder and size W(L) (recomputed from the stored
//! height maps), the headline ζ over the campaign file's window, and the finite-size analysis.
//!
//! Contract: every sample's W is recomputed with [`roughness::Roughness::of_traces`] from its
//! stored height map (traces detrended as its sides say: [`fracture::trace_boundary`]) and
//! must equal the stored W (relative 1e-9), or the report is refused. The samples of one
//! disorder must come from one campaign hash, hence one model (criterion, notch, sides). The fit
//! window of a disorder must be the same in every campaign that has it.

use std::collections::BTreeMap;

use anyhow::{Context, Result, bail};
use roughness::{HeightMap, PowerLawFit, Roughness, RoughnessEnsemble, SizePoint, fit_power_law};

use super::analysis::{Settings, correction_report, size_stats};
use super::errors::error_notes;
use super::fracture_stats::SizeFracture;
use super::load::Loaded;
use super::local::{SizeLocal, headline as local_headline};
use super::model::{
    BootstrapInfo, DisorderReport, Reference, Report, SizeRow, SizeStats, SurfacePicture,
};
use super::slopes::local_slopes;
use super::windows::{fitted, kind_name, window_fits};
use crate::campaign::spec::FitWindow;
use crate::campaign::store::SampleRecord;
use fracture::SampleSummary;

/// The fit window of disorder `d`: the same in every campaign that has this disorder.
fn fit_window(loaded: &Loaded, d: f64) -> Result<FitWindow> {
    let mut windows: Vec<(FitWindow, &str)> = Vec::new();
    for m in &loaded.manifests {
        if let Some(w) = m.fit_of(d)
            && !windows.iter().any(|(x, _)| *x == w)
        {
            windows.push((w, &m.name));
        }
    }
    match windows.as_slice() {
        [(w, _)] => Ok(*w),
        [] => bail!("no campaign file gives a fit window for D = {d}"),
        many => bail!(
            "the campaigns disagree on the fit window of D = {d}: {}; report them separately",
            many.iter()
                .map(|(w, n)| format!("{n}: {} ≤ L ≤ {}", w.min_l, w.max_l))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The stored height maps of one size's samples.
fn height_maps(d: f64, l: usize, samples: &[&SampleRecord]) -> Result<Vec<HeightMap>> {
    samples
        .iter()
        .map(|r| {
            HeightMap::from_nested(&r.summary.heights)
                .with_context(|| format!("D = {d} L = {l} sample {}: bad height map", r.index))
        })
        .collect()
}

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
    loaded: &Loaded,
    d: f64,
    l: usize,
    samples: &[&SampleRecord],
    maps: &[HeightMap],
    settings: &Settings,
) -> Result<(SizeRow, SizeStats)> {
    let mut ensemble = RoughnessEnsemble::new();
    let mut w2 = Vec::with_capacity(samples.len());
    let mut widths = Vec::with_capacity(samples.len());
    let (mut breaks, mut wall, mut cpu) = (0.0, 0.0, 0.0);
    for (r, map) in samples.iter().zip(maps) {
        let rough = Roughness::of_traces(map, fracture::trace_boundary(r.summary.sides));
        if (rough.w - r.summary.w).abs() > 1e-9 * r.summary.w.max(1.0) {
            bail!(
                "D = {d} L = {l} sample {}: stored W = {} but its height map gives {}",
                r.index,
                r.summary.w,
                rough.w
            );
        }
        ensemble.push(&rough)?;
        w2.push(rough.w_squared());
        widths.push(rough);
        breaks += r.summary.broken as f64;
        wall += r.provenance.wall_time_s;
        cpu += r.provenance.cpu_time_s.unwrap_or(r.provenance.wall_time_s);
    }
    let n = samples.len();
    let point = ensemble.combined().size_point(l as f64)?;
    let anisotropy = roughness::anisotropy(&widths);
    let stats = size_stats(d, l, &w2, settings)?;
    let planned = loaded
        .manifests
        .iter()
        .filter(|m| m.disorders.contains(&d))
        .map(|m| m.planned(l))
        .sum();
    let row = SizeRow {
        l,
        samples: n,
        planned,
        w: point.w,
        w_err: point.w_err,
        w_err_bootstrap: stats.boot.as_deref().and_then(super::bootstrap::std_dev),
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

fn disorder(
    loaded: &Loaded,
    reference: &Reference,
    d: f64,
    records: &[&SampleRecord],
    settings: &Settings,
) -> Result<DisorderReport> {
    let window = fit_window(loaded, d)?;
    let mut by_size: BTreeMap<usize, Vec<&SampleRecord>> = BTreeMap::new();
    for r in records {
        by_size.entry(r.l).or_default().push(r);
    }
    let maps: BTreeMap<usize, Vec<HeightMap>> = by_size
        .iter()
        .map(|(&l, samples)| Ok((l, height_maps(d, l, samples)?)))
        .collect::<Result<_>>()?;
    let mut rows = Vec::new();
    let mut stats = Vec::new();
    for (&l, samples) in &by_size {
        let (row, s) = size(loaded, d, l, samples, &maps[&l], settings)?;
        rows.push(row);
        stats.push(s);
    }
    let (fit, fit_error, fitted) = fit_rows(&mut rows, window);
    let windows = window_fits(&stats, window);
    let mut local = Vec::new();
    let mut fracture = Vec::new();
    let largest = by_size.keys().next_back().copied();
    let mut difference_distributions = Vec::new();
    for (&l, samples) in &by_size {
        let maps = &maps[&l];
        // One campaign hash per disorder (`one_model`), and the hash records the sides: the
        // samples of a size share their sides, so their traces are detrended alike.
        let boundary = fracture::trace_boundary(samples[0].summary.sides);
        local.extend(SizeLocal::of(l, maps, boundary));
        if Some(l) == largest {
            difference_distributions = super::local::difference_distributions(l, maps, boundary);
        }
        let summaries: Vec<&SampleSummary> = samples.iter().map(|r| &r.summary).collect();
        fracture.push(SizeFracture::of(l, &summaries));
    }
    let correction = correction_report(&stats, settings.correction_min_l, window.max_l);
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
        paper: reference
            .disorders
            .iter()
            .find(|p| p.disorder == d)
            .cloned(),
        samples: records.len(),
        cpu_time_s: rows.iter().map(|r| r.cpu_time_s).sum(),
        sizes: rows,
        local_slopes: local_slopes(&stats),
        windows,
        correction,
        pictures: pictures(d, &by_size),
        difference_distributions,
        zeta_local: local_headline(&local),
        local,
        fracture,
    })
}

/// The ζ fit of `rows` over `window` (the [`fitted`] sizes among those in it with samples):
/// the fit or why there is none, and the sizes it used; marks each row's `in_fit`.
pub fn fit_rows(
    rows: &mut [SizeRow],
    window: FitWindow,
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
fn pictures(d: f64, by_size: &BTreeMap<usize, Vec<&SampleRecord>>) -> Vec<SurfacePicture> {
    let Some((&l, samples)) = by_size.iter().next_back() else {
        return Vec::new();
    };
    let mut chosen: Vec<&&SampleRecord> = samples.iter().collect();
    chosen.sort_by_key(|r| r.index);
    chosen
        .into_iter()
        .take(PICTURES_PER_DISORDER)
        .map(|r| SurfacePicture {
            l,
            index: r.index,
            seed: r.seed,
            file: format!("surface_D{d}_L{l}_{:05}.png", r.index),
            heights: r.summary.heights.clone(),
        })
        .collect()
}

/// Refuses samples of one disorder from campaigns of different physics (different hashes:
/// another criterion, notch, tolerance or seed rule), which would merge into one ensemble.
fn one_model(d: f64, records: &[&SampleRecord]) -> Result<()> {
    let mut campaigns: Vec<(&str, &str)> = Vec::new();
    for r in records {
        if !campaigns.iter().any(|(h, _)| *h == r.campaign_hash) {
            campaigns.push((&r.campaign_hash, &r.campaign));
        }
    }
    if campaigns.len() > 1 {
        bail!(
            "D = {d} has samples of campaigns with different physics ({}): one report merges \
             one model per disorder; report them separately or side by side with \
             `cargo xtask variants`",
            campaigns
                .iter()
                .map(|(h, n)| format!("{n} {}", &h[..h.len().min(12)]))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

/// Aggregates the loaded samples per disorder and size, fits ζ and runs the analysis.
pub fn aggregate(loaded: &Loaded, reference: &Reference, settings: &Settings) -> Result<Report> {
    let mut by_disorder: BTreeMap<u64, Vec<&SampleRecord>> = BTreeMap::new();
    for r in loaded.records.values() {
        by_disorder.entry(r.d.to_bits()).or_default().push(r);
    }
    let mut disorders: Vec<f64> = by_disorder.keys().map(|&b| f64::from_bits(b)).collect();
    disorders.sort_by(f64::total_cmp);
    for &d in &disorders {
        one_model(d, &by_disorder[&d.to_bits()])?;
    }
    let out = disorders
        .into_iter()
        .map(|d| disorder(loaded, reference, d, &by_disorder[&d.to_bits()], settings))
        .collect::<Result<Vec<_>>>()?;
    Ok(Report {
        format: "beamfrac-report/2".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        reference: reference.reference.clone(),
        sources: loaded.sources.clone(),
        samples: loaded.records.len(),
        duplicates: loaded.duplicates,
        cpu_time_s: out.iter().map(|d| d.cpu_time_s).sum(),
        bootstrap: BootstrapInfo {
            resamples: settings.resamples,
            seed: settings.seed,
        },
        errors: error_notes(settings),
        disorders: out,
    })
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
        let window = FitWindow {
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
