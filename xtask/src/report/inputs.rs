//! From the loaded campaign samples to the analysis' plain data ([`scaling::DisorderSamples`]),
//! and the analysis of all of them.
//!
//! Contract: every sample's W is recomputed from its stored height map ([`checked_surface`]:
//! [`fracture::crack_roughness`], traces detrended as its sides say) and must equal the stored
//! W (relative 1e-9), or the report is refused. The samples of one disorder must come from
//! one campaign hash, hence one model (criterion, notch, sides). The fit window of a disorder
//! must be the same in every campaign that has it. The samples keep the order of
//! [`Loaded::records`], so the ensemble sums and bootstrap draws are those of every earlier
//! report.

use std::collections::BTreeMap;

use anyhow::{Context, Result, bail};
use lattice::Lattice;
use roughness::{HeightMap, Roughness};
use scaling::{
    BreakStatistics, DisorderSamples, Reference, Report, Sample, SampleFracture, Settings,
    SizeSamples, SizeWindow,
};

use super::load::Loaded;
use campaign::store::SampleRecord;

/// The fit window of disorder `d`: the same in every campaign that has this disorder.
fn fit_window(loaded: &Loaded, d: f64) -> Result<SizeWindow> {
    let mut windows: Vec<(SizeWindow, &str)> = Vec::new();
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

/// A stored sample's crack surface, its body's lattice and its widths recomputed from the
/// heights as the body takes them ([`fracture::crack_roughness`]: every trace of the cube,
/// detrended as its sides say; the chords of a cylinder), checked against the stored W
/// (relative 1e-9). Refuses a height map that is not L × L. Shared by `report` and `torsion`.
pub fn checked_surface(r: &SampleRecord) -> Result<(HeightMap, Lattice, Roughness)> {
    let what = || r.sample().to_string();
    let s = &r.summary;
    let heights = HeightMap::from_nested(&s.heights)
        .with_context(|| format!("{}: bad height map", what()))?;
    if (heights.lx(), heights.ly()) != (r.l, r.l) {
        bail!(
            "{}: a {} × {} height map, not L × L",
            what(),
            heights.lx(),
            heights.ly()
        );
    }
    let lattice = Lattice::with_geometry(r.l, s.sides, s.geometry)?;
    let widths = fracture::crack_roughness(&lattice, &heights);
    if (widths.w - s.w).abs() > 1e-9 * s.w.max(1.0) {
        bail!(
            "{}: stored W = {} but its height map gives {}",
            what(),
            s.w,
            widths.w
        );
    }
    Ok((heights, lattice, widths))
}

/// One stored sample as the analysis reads it, its W checked against its height map.
fn sample(r: &SampleRecord) -> Result<Sample> {
    let (heights, _, widths) = checked_surface(r)?;
    let statistics = r.summary.statistics.as_ref().map(|s| BreakStatistics {
        peak_step: s.peak_step,
        bursts_displacement: s.bursts_displacement.clone(),
        bursts_force: s.bursts_force.clone(),
        crack_plane: s.damage.crack_plane,
        damage_before_peak: s.damage.before_peak.clone(),
        damage_whole_run: s.damage.whole_run.clone(),
    });
    Ok(Sample {
        index: r.index,
        seed: r.seed,
        widths,
        heights,
        fracture: SampleFracture {
            peak_force: r.summary.peak_force,
            broken: r.summary.broken,
            statistics,
        },
        wall_time_s: r.provenance.wall_time_s,
        cpu_time_s: r.provenance.cpu_time_s.unwrap_or(r.provenance.wall_time_s),
    })
}

/// The samples of disorder `d`, by size.
fn disorder(loaded: &Loaded, d: f64, records: &[&SampleRecord]) -> Result<DisorderSamples> {
    let window = fit_window(loaded, d)?;
    let mut by_size: BTreeMap<usize, Vec<&SampleRecord>> = BTreeMap::new();
    for r in records {
        by_size.entry(r.l).or_default().push(r);
    }
    let sizes = by_size
        .into_iter()
        .map(|(l, samples)| {
            let planned = loaded
                .manifests
                .iter()
                .filter(|m| m.disorders.contains(&d))
                .map(|m| m.planned(l))
                .sum();
            // One campaign hash per disorder (`one_model`), and the hash records the sides:
            // the samples of a size share their sides, so their traces are detrended alike.
            let boundary = fracture::trace_boundary(samples[0].summary.sides);
            Ok(SizeSamples {
                l,
                planned,
                boundary,
                samples: samples.iter().map(|r| sample(r)).collect::<Result<_>>()?,
            })
        })
        .collect::<Result<_>>()?;
    Ok(DisorderSamples {
        disorder: d,
        window,
        sizes,
    })
}

/// Analyses the loaded samples per disorder (in increasing D) into the report.
pub fn analyse(loaded: &Loaded, reference: &Reference, settings: &Settings) -> Result<Report> {
    let mut by_disorder: BTreeMap<u64, Vec<&SampleRecord>> = BTreeMap::new();
    for r in loaded.records.values() {
        by_disorder.entry(r.d.to_bits()).or_default().push(r);
    }
    let mut disorders: Vec<f64> = by_disorder.keys().map(|&b| f64::from_bits(b)).collect();
    disorders.sort_by(f64::total_cmp);
    for &d in &disorders {
        one_model(d, &by_disorder[&d.to_bits()])?;
    }
    let reports = disorders
        .into_iter()
        .map(|d| {
            let input = disorder(loaded, d, &by_disorder[&d.to_bits()])?;
            let paper = reference.disorders.iter().find(|p| p.disorder == d);
            Ok(scaling::disorder_report(&input, paper, settings)?)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(scaling::report(
        &reference.reference,
        loaded.sources.clone(),
        loaded.duplicates,
        settings,
        reports,
    ))
}
