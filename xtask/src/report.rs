//! `cargo xtask report RESULTS_DIR... [--out DIR] [--reference FILE]`: W(L), ζ and the
//! finite-size analysis from campaign results, beside the paper's values.
//!
//! - Reads every `DIR/campaign.json` and `DIR/D*/L*/sample*.json` (see
//!   [`crate::campaign::store`]). Several directories merge (shards written to separate
//!   directories, or several campaigns); the same sample — same campaign hash, D, L and
//!   index — found twice counts once (and must be identical, or the report is refused).
//!   Files that are not valid records (a run in progress, corruption) are skipped with a
//!   warning ([`load()`]).
//! - Per disorder and size: the number of samples, `W(L) = √⟨W²⟩ ± se` (delta method,
//!   [`roughness::Ensemble`], W² recomputed from the stored height map with
//!   [`roughness::Roughness::of`] and checked against the stored W) and its bootstrap error,
//!   `W_x`, `W_y`, the mean number of breaks and the mean wall time per sample ([`aggregate()`]).
//! - ζ ± error: [`roughness::fit_power_law`] of ln W against ln L (weighted by `1/σ²`,
//!   `σ = se(W)/W`, when every point has an error) over the fit window of the campaign file —
//!   every size with `min_l ≤ L ≤ max_l` that has data. The window is a rule stated in the
//!   campaign file, not tuned here; campaigns that disagree on it are refused.
//! - Finite-size analysis per disorder: local slopes between successive sizes ([`slopes`]),
//!   ζ over windows dropping the smallest sizes one at a time ([`windows`]), the fit with a
//!   correction to scaling `W = A·L^ζ·(1 + B/L)` over `--correction-min-l ≤ L ≤ max_l`
//!   ([`correction`], [`analysis`]); errors by bootstrap over samples ([`bootstrap`], fixed
//!   seed) and from the fits' covariances, all described in the report's "Errors" section
//!   ([`errors`]).
//! - Writes `report.md` ([`markdown`], with the README's results table: [`results_table`]),
//!   `report.csv` ([`csv`]), `report.json` (the [`model::Report`]), per disorder
//!   `W_L_D{D}.svg`/`.png` (W(L) log-log with the fits and the paper's slope, local slopes
//!   below, like the paper's Figs. 3–6) and `W_L_all.svg`/`.png` (every disorder) ([`plot`])
//!   into `--out` (default `RESULTS_DIR/report` of the first directory), with the crack
//!   surfaces of two samples of the largest size as `surface_D{D}_L{L}_{index}.png`; surface
//!   pictures there that this report did not write (an earlier report's smaller sizes) are
//!   removed, other files are left alone.
//! - The paper's values come from `data/reference/skjetne-2014.json` (compiled in; `--reference`
//!   reads another file).
//! - Total CPU time is the sum of the samples' CPU times (each sample runs on one thread);
//!   samples that predate its recording count their wall time.
//!
//! ```text
//! cargo xtask report data/results/d4 --out /tmp/r4
//! ```

mod aggregate;
mod analysis;
mod bootstrap;
mod correction;
mod csv;
mod errors;
mod format;
mod fracture_stats;
mod load;
mod local;
mod markdown;
mod model;
mod plot;
mod results_table;
mod slopes;
pub mod variants;
mod windows;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use self::aggregate::aggregate;
use self::analysis::Settings;
use self::format::{ALL_PLOT_STEM, duration, list, plot_stem, pm};
use self::load::{load, reference};
use campaign::store;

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
    /// Bootstrap resamples per size.
    #[arg(long, default_value_t = bootstrap::DEFAULT_RESAMPLES)]
    pub resamples: usize,
    /// Root seed of the bootstrap (fixed, so the report is reproducible).
    #[arg(long, default_value_t = bootstrap::DEFAULT_SEED)]
    pub bootstrap_seed: u64,
    /// Smallest size of the correction-to-scaling fit W = A·L^ζ·(1 + B/L) (the campaign
    /// files' rule: 8; the largest is the fit window's).
    #[arg(long, default_value_t = 8)]
    pub correction_min_l: usize,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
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
    let settings = Settings {
        resamples: args.resamples,
        seed: args.bootstrap_seed,
        correction_min_l: args.correction_min_l,
    };
    let report = aggregate(&loaded, &reference, &settings)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.dirs[0].join("report"));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    store::write_atomic(
        &out.join("report.md"),
        markdown::markdown(&report).as_bytes(),
    )?;
    store::write_atomic(&out.join("report.csv"), csv::csv(&report).as_bytes())?;
    store::write_atomic(
        &out.join("report.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    for d in &report.disorders {
        plot::plot_disorder(d, &out.join(plot_stem(d.disorder)))?;
        plot::plot_local(d, &out.join(format!("dh_D{}", d.disorder)))?;
        plot::plot_bursts(d, &out.join(format!("bursts_D{}", d.disorder)))?;
        plot::plot_differences(d, &out.join(format!("pdh_D{}", d.disorder)))?;
        for p in &d.pictures {
            let map = roughness::HeightMap::from_nested(&p.heights)?;
            let view = render::View {
                width: 720,
                height: 560,
                title: format!(
                    "D = {}, L = {}, sample {}: crack surface",
                    d.disorder, p.l, p.index
                ),
            };
            let png = render::crack_surface(&map, &view)?.to_png()?;
            store::write_atomic(&out.join(&p.file), &png)?;
        }
    }
    plot::plot_all(&report.disorders, &out.join(ALL_PLOT_STEM))?;
    remove_stale_pictures(&out, &report, args.quiet)?;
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
            if let Some(f) = &d.correction.fit {
                println!(
                    "  with 1 + B/L over L = {}: ζ = {}, B = {} (χ²/dof = {:.2})",
                    list(&f.sizes),
                    pm(Some(f.zeta), Some(f.zeta_err.max(f.zeta_err_scaled)), 3),
                    pm(Some(f.b), Some(f.b_err.max(f.b_err_scaled)), 2),
                    f.chi2_per_dof
                );
            }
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

/// Removes the crack-surface pictures (`surface_D…_L…_….png`) in `out` that this report did
/// not write: a report that moved on to a larger size would otherwise leave the pictures of
/// the earlier one beside its own, unreferenced. Other files are left alone.
fn remove_stale_pictures(out: &Path, report: &model::Report, quiet: bool) -> Result<()> {
    let current: std::collections::BTreeSet<&str> = report
        .disorders
        .iter()
        .flat_map(|d| d.pictures.iter().map(|p| p.file.as_str()))
        .collect();
    let entries =
        std::fs::read_dir(out).with_context(|| format!("cannot read {}", out.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot read {}", out.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if name.starts_with("surface_D") && name.ends_with(".png") && !current.contains(name) {
            let path = entry.path();
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove {}", path.display()))?;
            if !quiet {
                eprintln!("removed the stale picture {}", path.display());
            }
        }
    }
    Ok(())
}
