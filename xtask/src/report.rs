//! `cargo xtask report RESULTS_DIR... [--out DIR] [--reference FILE]`: W(L) and ζ from
//! campaign results, beside the paper's values.
//!
//! - Reads every `DIR/campaign.json` and `DIR/D*/L*/sample*.json` (see
//!   [`crate::campaign::store`]). Several directories merge (shards written to separate
//!   directories, or several campaigns); the same sample — same campaign hash, D, L and
//!   index — found twice counts once (and must be identical, or the report is refused).
//!   Files that are not valid records (a run in progress, corruption) are skipped with a
//!   warning.
//! - Per disorder and size: the number of samples, `W(L) = √⟨W²⟩ ± se` (delta method,
//!   [`roughness::Ensemble`], W² recomputed from the stored height map with
//!   [`roughness::Roughness::of`] and checked against the stored W), `W_x`, `W_y`, the mean
//!   number of breaks and the mean wall time per sample.
//! - ζ ± error: [`roughness::fit_power_law`] of ln W against ln L (weighted by `1/σ²`,
//!   `σ = se(W)/W`, when every point has an error) over the fit window of the campaign file —
//!   every size with `min_l ≤ L ≤ max_l` that has data. The window is a rule stated in the
//!   campaign file, not tuned here; campaigns that disagree on it are refused.
//! - Writes `report.md`, `report.csv`, `report.json` and per disorder `W_L_D{D}.svg` and
//!   `.png` (log-log W against L with error bars, the fitted line, and a line with the paper's
//!   slope through the middle of our fit for comparison) into `--out` (default
//!   `RESULTS_DIR/report` of the first directory).
//! - The paper's values come from `data/reference/skjetne-2014.json` (compiled in; `--reference`
//!   reads another file).
//! - Total CPU time is the sum of the samples' wall times (each sample runs on one thread).

mod fracture_stats;
mod local;
mod plot;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use roughness::{FitKind, HeightMap, Roughness, RoughnessEnsemble, SizePoint, fit_power_law};
use serde::{Deserialize, Serialize};

use crate::campaign::spec::FitWindow;
use crate::campaign::store::{self, Manifest, SAMPLE_FORMAT, SampleRecord};

/// The paper's values, compiled in.
const REFERENCE: &str = include_str!("../../data/reference/skjetne-2014.json");

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Campaign results directories (each with a campaign.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory [default: FIRST_DIR/report].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Paper values to compare with [default: data/reference/skjetne-2014.json, compiled in].
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// `data/reference/skjetne-2014.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct Reference {
    /// Citation.
    pub reference: String,
    /// Values per disorder.
    pub disorders: Vec<PaperValue>,
}

/// The paper's ζ at one disorder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PaperValue {
    /// Disorder exponent.
    pub disorder: f64,
    /// Roughness exponent.
    pub zeta: f64,
    /// Its error.
    pub zeta_err: f64,
    /// Sizes fitted.
    pub window: Vec<usize>,
    /// Figure of the paper.
    #[serde(default)]
    pub figure: Option<u32>,
    /// Remarks.
    #[serde(default)]
    pub note: String,
}

/// One results directory read.
#[derive(Debug, Clone, Serialize)]
pub struct SourceRow {
    /// Directory.
    pub dir: String,
    /// Campaign name.
    pub campaign: String,
    /// Campaign hash.
    pub hash: String,
    /// Valid sample files found.
    pub files: usize,
    /// Files skipped as invalid.
    pub invalid: usize,
}

/// One size of one disorder.
#[derive(Debug, Clone, Serialize)]
pub struct SizeRow {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Samples found.
    pub samples: usize,
    /// Samples planned by the campaign files.
    pub planned: usize,
    /// `W(L) = √⟨W²⟩`.
    pub w: f64,
    /// Standard error of `w` (`null` with one sample).
    pub w_err: Option<f64>,
    /// `√⟨W_x²⟩`.
    pub w_x: f64,
    /// `√⟨W_y²⟩`.
    pub w_y: f64,
    /// Mean number of broken beams.
    pub breaks_mean: f64,
    /// Mean wall time per sample, seconds.
    pub wall_mean_s: f64,
    /// Sum of the wall times, seconds.
    pub cpu_time_s: f64,
    /// Whether this size entered the ζ fit.
    pub in_fit: bool,
}

/// One disorder.
#[derive(Debug, Clone, Serialize)]
pub struct DisorderReport {
    /// Disorder exponent.
    pub disorder: f64,
    /// Roughness exponent (`null` if the fit was impossible, see `fit_error`).
    pub zeta: Option<f64>,
    /// Its standard error (from the input errors).
    pub zeta_err: Option<f64>,
    /// Error rescaled by √(χ²/dof).
    pub zeta_err_scaled: Option<f64>,
    /// The error quoted in the tables and plots: `zeta_err` scaled up by √(χ²/dof) when
    /// χ²/dof > 1 (the points scatter more than their errors say), never scaled down.
    pub zeta_err_quoted: Option<f64>,
    /// χ² per degree of freedom.
    pub chi2_per_dof: Option<f64>,
    /// Intercept of ln W = intercept + ζ ln L.
    pub intercept: Option<f64>,
    /// `weighted` or `unweighted`.
    pub fit_kind: Option<String>,
    /// Why there is no ζ.
    pub fit_error: Option<String>,
    /// The fit window rule from the campaign file.
    pub fit_rule: String,
    /// Smallest size of the window rule.
    pub fit_min_l: usize,
    /// Largest size of the window rule.
    pub fit_max_l: usize,
    /// Sizes fitted.
    pub window: Vec<usize>,
    /// The paper's value, if it has this disorder.
    pub paper: Option<PaperValue>,
    /// Samples at this disorder.
    pub samples: usize,
    /// CPU time at this disorder, seconds.
    pub cpu_time_s: f64,
    /// Per size.
    pub sizes: Vec<SizeRow>,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Format tag.
    pub format: String,
    /// Program version.
    pub version: String,
    /// Reference compared with.
    pub reference: String,
    /// Directories read.
    pub sources: Vec<SourceRow>,
    /// Distinct samples.
    pub samples: usize,
    /// Duplicate sample files merged.
    pub duplicates: usize,
    /// Total CPU time (sum of sample wall times), seconds.
    pub cpu_time_s: f64,
    /// Per disorder.
    pub disorders: Vec<DisorderReport>,
}

/// Sample key for deduplication: (campaign hash, D bits, L, index).
type Key = (String, u64, usize, usize);

/// Everything read from the results directories.
struct Loaded {
    manifests: BTreeMap<String, Manifest>,
    records: BTreeMap<Key, SampleRecord>,
    sources: Vec<SourceRow>,
    duplicates: usize,
}

fn load(dirs: &[PathBuf], quiet: bool) -> Result<Loaded> {
    let mut loaded = Loaded {
        manifests: BTreeMap::new(),
        records: BTreeMap::new(),
        sources: Vec::new(),
        duplicates: 0,
    };
    for dir in dirs {
        let manifest = Manifest::read(dir)?.with_context(|| {
            format!(
                "{} has no {}: not a campaign results directory",
                dir.display(),
                store::MANIFEST_FILE
            )
        })?;
        let (mut files, mut invalid) = (0, 0);
        for path in store::result_files(dir)? {
            let parsed = std::fs::read(&path)
                .map_err(anyhow::Error::from)
                .and_then(|t| Ok(serde_json::from_slice::<SampleRecord>(&t)?));
            let record = match parsed {
                Ok(r) if r.format == SAMPLE_FORMAT && r.campaign_hash == manifest.hash => r,
                Ok(r) => {
                    invalid += 1;
                    if !quiet {
                        eprintln!(
                            "skipping {}: not a result of this campaign (hash {})",
                            path.display(),
                            r.campaign_hash
                        );
                    }
                    continue;
                }
                Err(e) => {
                    invalid += 1;
                    if !quiet {
                        eprintln!("skipping {}: {e:#}", path.display());
                    }
                    continue;
                }
            };
            files += 1;
            let key = (
                record.campaign_hash.clone(),
                record.d.to_bits(),
                record.l,
                record.index,
            );
            match loaded.records.get(&key) {
                Some(old) if old.summary == record.summary => loaded.duplicates += 1,
                Some(_) => bail!(
                    "{} differs from another copy of the same sample (campaign {}, D = {}, L = {}, index {}): \
                     results are not reproducible or were edited",
                    path.display(),
                    record.campaign,
                    record.d,
                    record.l,
                    record.index
                ),
                None => {
                    loaded.records.insert(key, record);
                }
            }
        }
        loaded.sources.push(SourceRow {
            dir: dir.display().to_string(),
            campaign: manifest.name.clone(),
            hash: manifest.hash.clone(),
            files,
            invalid,
        });
        loaded.manifests.insert(manifest.hash.clone(), manifest);
    }
    Ok(loaded)
}

fn reference(args: &ReportArgs) -> Result<Reference> {
    let text = match &args.reference {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?
        }
        None => REFERENCE.to_string(),
    };
    serde_json::from_str(&text).context("invalid reference file")
}

/// Aggregates the loaded samples per disorder and size, and fits ζ.
fn aggregate(loaded: &Loaded, reference: &Reference) -> Result<Report> {
    let mut by_disorder: BTreeMap<u64, Vec<&SampleRecord>> = BTreeMap::new();
    for r in loaded.records.values() {
        by_disorder.entry(r.d.to_bits()).or_default().push(r);
    }
    let mut disorders: Vec<f64> = by_disorder.keys().map(|&b| f64::from_bits(b)).collect();
    disorders.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for d in disorders {
        let records = &by_disorder[&d.to_bits()];
        // The fit window: the same in every campaign that has this disorder.
        let mut windows: Vec<(FitWindow, &str)> = Vec::new();
        for m in loaded.manifests.values() {
            if let Some(w) = m.fit_of(d)
                && !windows.iter().any(|(x, _)| *x == w)
            {
                windows.push((w, &m.name));
            }
        }
        let window = match windows.as_slice() {
            [(w, _)] => *w,
            [] => bail!("no campaign file gives a fit window for D = {d}"),
            many => bail!(
                "the campaigns disagree on the fit window of D = {d}: {}; report them separately",
                many.iter()
                    .map(|(w, n)| format!("{n}: {} ≤ L ≤ {}", w.min_l, w.max_l))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let mut by_size: BTreeMap<usize, Vec<&SampleRecord>> = BTreeMap::new();
        for r in records {
            by_size.entry(r.l).or_default().push(r);
        }
        let mut rows = Vec::new();
        let mut points = Vec::new();
        for (&l, samples) in &by_size {
            let mut ensemble = RoughnessEnsemble::new();
            let (mut breaks, mut wall) = (0.0, 0.0);
            for r in samples {
                let map = HeightMap::from_nested(&r.summary.heights).with_context(|| {
                    format!("D = {d} L = {l} sample {}: bad height map", r.index)
                })?;
                let rough = Roughness::of(&map);
                if (rough.w - r.summary.w).abs() > 1e-9 * r.summary.w.max(1.0) {
                    bail!(
                        "D = {d} L = {l} sample {}: stored W = {} but its height map gives {}",
                        r.index,
                        r.summary.w,
                        rough.w
                    );
                }
                ensemble.push(&rough)?;
                breaks += r.summary.broken as f64;
                wall += r.provenance.wall_time_s;
            }
            let n = samples.len();
            let point = ensemble.combined().size_point(l as f64)?;
            let planned = loaded
                .manifests
                .values()
                .filter(|m| m.disorders.contains(&d))
                .map(|m| m.planned(l))
                .sum();
            rows.push(SizeRow {
                l,
                samples: n,
                planned,
                w: point.w,
                w_err: point.w_err,
                w_x: ensemble.x().w().unwrap_or(0.0),
                w_y: ensemble.y().w().unwrap_or(0.0),
                breaks_mean: breaks / n as f64,
                wall_mean_s: wall / n as f64,
                cpu_time_s: wall,
                in_fit: false,
            });
            points.push(point);
        }
        let in_window: Vec<SizePoint> = points
            .iter()
            .filter(|p| window.contains(p.l as usize))
            .copied()
            .collect();
        let fit = fit_power_law(&in_window, ..);
        let (fit, fit_error) = match fit {
            Ok(f) => (Some(f), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let fitted: Vec<usize> = fit.as_ref().map_or(Vec::new(), |f| {
            f.sizes.iter().map(|&l| l as usize).collect()
        });
        for row in &mut rows {
            row.in_fit = fitted.contains(&row.l);
        }
        out.push(DisorderReport {
            disorder: d,
            zeta: fit.as_ref().map(|f| f.zeta),
            zeta_err: fit.as_ref().and_then(|f| f.zeta_err),
            zeta_err_scaled: fit.as_ref().and_then(|f| f.zeta_err_scaled()),
            zeta_err_quoted: fit
                .as_ref()
                .and_then(|f| match (f.zeta_err, f.zeta_err_scaled()) {
                    (Some(e), Some(s)) => Some(e.max(s)),
                    (e, s) => e.or(s),
                }),
            chi2_per_dof: fit.as_ref().and_then(|f| f.chi2_per_dof),
            intercept: fit.as_ref().map(|f| f.intercept),
            fit_kind: fit.as_ref().map(|f| {
                match f.kind {
                    FitKind::Weighted => "weighted",
                    FitKind::Unweighted => "unweighted",
                }
                .to_string()
            }),
            fit_error,
            fit_rule: format!(
                "every size with {} ≤ L ≤ {} that has samples (from the campaign file)",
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
        });
    }
    Ok(Report {
        format: "beamfrac-report/1".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        reference: reference.reference.clone(),
        sources: loaded.sources.clone(),
        samples: loaded.records.len(),
        duplicates: loaded.duplicates,
        cpu_time_s: out.iter().map(|d| d.cpu_time_s).sum(),
        disorders: out,
    })
}

/// `0.6213 ± 0.0123` or `0.6213` without an error.
fn pm(v: Option<f64>, e: Option<f64>, digits: usize) -> String {
    match (v, e) {
        (Some(v), Some(e)) => format!("{v:.digits$} ± {e:.digits$}"),
        (Some(v), None) => format!("{v:.digits$}"),
        _ => "—".into(),
    }
}

fn list(sizes: &[usize]) -> String {
    sizes
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Hours, minutes or seconds.
fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!("{:.2} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

/// File stem of a disorder's plot.
pub fn plot_stem(d: f64) -> String {
    format!("W_L_D{d}")
}

fn markdown(report: &Report) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Crack roughness W(L) and ζ\n");
    let _ = writeln!(
        md,
        "{} distinct samples, total CPU time {} (sum of per-sample wall times, one thread per sample).\n",
        report.samples,
        duration(report.cpu_time_s)
    );
    let _ = writeln!(md, "Sources:\n");
    for s in &report.sources {
        let _ = writeln!(
            md,
            "- `{}`: campaign `{}` (hash `{}`), {} sample files{}",
            s.dir,
            s.campaign,
            &s.hash[..12.min(s.hash.len())],
            s.files,
            if s.invalid > 0 {
                format!(", {} invalid skipped", s.invalid)
            } else {
                String::new()
            }
        );
    }
    if report.duplicates > 0 {
        let _ = writeln!(md, "- {} duplicate sample files merged", report.duplicates);
    }
    let _ = writeln!(md, "\n## Summary\n");
    let _ = writeln!(
        md,
        "| D | ζ (ours) | sizes fitted | ζ (paper) | paper's sizes |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for d in &report.disorders {
        let (pz, pw) = match &d.paper {
            Some(p) => (format!("{} ± {}", p.zeta, p.zeta_err), list(&p.window)),
            None => ("—".into(), "—".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            d.disorder,
            pm(d.zeta, d.zeta_err_quoted, 3),
            list(&d.window),
            pz,
            pw
        );
    }
    let _ = writeln!(md, "\nReference: {}.", report.reference);
    for d in &report.disorders {
        let _ = writeln!(md, "\n## D = {}\n", d.disorder);
        let _ = writeln!(md, "Fit window: {}.\n", d.fit_rule);
        let _ = writeln!(
            md,
            "| L | samples | W | ± | W_x | W_y | breaks (mean) | wall/sample | fitted |"
        );
        let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|---:|:---:|");
        for r in &d.sizes {
            let samples = if r.planned > 0 && r.planned != r.samples {
                format!("{} of {}", r.samples, r.planned)
            } else {
                r.samples.to_string()
            };
            let _ = writeln!(
                md,
                "| {} | {} | {:.4} | {} | {:.4} | {:.4} | {:.1} | {:.2} s | {} |",
                r.l,
                samples,
                r.w,
                r.w_err.map_or("—".into(), |e| format!("{e:.4}")),
                r.w_x,
                r.w_y,
                r.breaks_mean,
                r.wall_mean_s,
                if r.in_fit { "●" } else { "○" }
            );
        }
        let _ = writeln!(md);
        match (d.zeta, &d.fit_error) {
            (Some(_), _) => {
                let _ = writeln!(
                    md,
                    "**ζ = {}** ({} fit over L = {}; χ²/dof = {}; error from the W errors {}, \
                     rescaled by √(χ²/dof) {}; the larger is quoted).",
                    pm(d.zeta, d.zeta_err_quoted, 3),
                    d.fit_kind.as_deref().unwrap_or("?"),
                    list(&d.window),
                    d.chi2_per_dof.map_or("—".into(), |c| format!("{c:.2}")),
                    d.zeta_err.map_or("—".into(), |e| format!("{e:.3}")),
                    d.zeta_err_scaled.map_or("—".into(), |e| format!("{e:.3}"))
                );
            }
            (None, Some(e)) => {
                let _ = writeln!(md, "No ζ: {e}.");
            }
            (None, None) => {}
        }
        if let Some(p) = &d.paper {
            let _ = writeln!(
                md,
                "\nPaper{}: ζ = {} ± {} over L = {}.{}",
                p.figure.map_or(String::new(), |f| format!(" (Fig. {f})")),
                p.zeta,
                p.zeta_err,
                list(&p.window),
                if p.note.is_empty() {
                    String::new()
                } else {
                    format!(" {}.", p.note.trim_end_matches('.'))
                }
            );
        }
        let stem = plot_stem(d.disorder);
        let _ = writeln!(md, "\n![W against L, D = {}]({stem}.svg)", d.disorder);
    }
    md
}

fn csv(report: &Report) -> String {
    let mut s = String::from(
        "disorder,L,samples,planned,w,w_err,w_x,w_y,breaks_mean,wall_mean_s,cpu_time_s,in_fit\n",
    );
    for d in &report.disorders {
        for r in &d.sizes {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                d.disorder,
                r.l,
                r.samples,
                r.planned,
                r.w,
                r.w_err.map_or(String::new(), |e| e.to_string()),
                r.w_x,
                r.w_y,
                r.breaks_mean,
                r.wall_mean_s,
                r.cpu_time_s,
                r.in_fit
            );
        }
    }
    s
}

pub fn run(args: ReportArgs) -> Result<()> {
    let reference = reference(&args)?;
    let loaded = load(&args.dirs, args.quiet)?;
    if loaded.records.is_empty() {
        bail!(
            "no finished samples in {}",
            args.dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let report = aggregate(&loaded, &reference)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.dirs[0].join("report"));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    store::write_atomic(&out.join("report.md"), markdown(&report).as_bytes())?;
    store::write_atomic(&out.join("report.csv"), csv(&report).as_bytes())?;
    store::write_atomic(
        &out.join("report.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    for d in &report.disorders {
        plot::plot_disorder(d, &out.join(plot_stem(d.disorder)))?;
    }
    if !args.quiet {
        for d in &report.disorders {
            let paper = d.paper.as_ref().map_or(String::new(), |p| {
                format!(" (paper: {} ± {})", p.zeta, p.zeta_err)
            });
            println!(
                "D = {}: ζ = {} over L = {}{paper}",
                d.disorder,
                pm(d.zeta, d.zeta_err_quoted, 3),
                if d.window.is_empty() {
                    "—".into()
                } else {
                    list(&d.window)
                }
            );
        }
        println!(
            "{} samples, CPU time {}; report in {}",
            report.samples,
            duration(report.cpu_time_s),
            out.display()
        );
    }
    Ok(())
}
