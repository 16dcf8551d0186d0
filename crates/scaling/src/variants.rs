//! `cargo xtask variants RESULTS_DIR... --out DIR`: model variants side by side (issue #23):
//! ζ of each failure criterion, sides and notch per disorder over one common window, its
//! difference from the paper's model, and W(L) of every variant in one figure per disorder.
//!
//! - A *model* is what a campaign's hash records beyond its tolerances: the criterion, the
//!   sides and the notch ([`model_label`]). The directories are grouped by model; each group is
//!   aggregated exactly as `cargo xtask report` does ([`super::aggregate()`]: W recomputed from
//!   the stored heights, one campaign hash per disorder).
//! - **Window rule** (fixed in `data/campaigns/principal.toml` before its samples ran): per
//!   disorder, every model is fitted over the *intersection* of the fit windows of the
//!   campaigns that have this disorder — the largest window inside every campaign's own rule
//!   — so the variants compare over the same sizes.
//! - ζ ± error: [`roughness::fit_power_law`] of ln W against ln L in that window (weighted by
//!   the delta-method errors of W); the error quoted is the larger of the fit's and the one
//!   scaled by √(χ²/dof), as in the report. Δζ = ζ − ζ(paper's model) with the two errors
//!   added in quadrature. The campaigns share their seeds (t_A and t_M of sample i of (D, L)
//!   are the same under every criterion), so the two ζ are positively correlated and the
//!   quadrature error overstates the error of Δζ: a |Δζ| beyond it is significant.
//! - ζ_loc from Δh(ℓ) is compared at one size per disorder: the largest at which every model
//!   has its headline ζ_loc (enough samples).
//! - Writes `variants.md`, `variants.json` and `W_L_variants_D{D}.svg`/`.png` into `--out`.
//!
//! ```text
//! cargo xtask variants data/results/d1 data/results/d2 data/results/d4 data/results/d-4 \
//!     data/results/principal data/results/mises --out data/results/variants
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use serde::Serialize;

use super::REFERENCE;
use super::aggregate::{aggregate, fit_rows, quoted_error};
use super::analysis::Settings;
use super::format::{duration, list, pm};
use super::load::load;
use super::model::{DisorderReport, Reference, Report};
use crate::campaign::spec::{Compat, FitWindow};
use crate::campaign::store;

#[derive(Debug, clap::Args)]
pub struct VariantsArgs {
    /// Campaign results directories (each with a campaign.json), of any models.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Bootstrap resamples per size (of the per-model reports).
    #[arg(long, default_value_t = super::bootstrap::DEFAULT_RESAMPLES)]
    pub resamples: usize,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// The model a campaign simulates, in words: the criterion's `--criterion` name, then
/// periodic sides and the notch when there are.
fn model_label(compat: &Compat) -> Result<String> {
    let mut label = compat.criterion_kind()?.flag().to_string();
    if compat.sides.is_periodic() {
        label.push_str(", periodic");
    }
    if compat.notch > 0 {
        write!(label, ", notch {}", compat.notch).ok();
    }
    Ok(label)
}

/// Whether `compat` is the paper's model (criterion `hhr`, open sides, no notch).
fn is_paper_model(compat: &Compat) -> bool {
    compat.criterion == fracture::CriterionKind::default().name()
        && compat.notch == 0
        && !compat.sides.is_periodic()
}

/// One model: its label, its directories and its report.
struct Model {
    label: String,
    paper: bool,
    report: Report,
}

/// One (disorder, model) row of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct VariantRow {
    pub disorder: f64,
    pub model: String,
    pub paper_model: bool,
    pub window: Vec<usize>,
    pub zeta: Option<f64>,
    pub zeta_err: Option<f64>,
    pub chi2_per_dof: Option<f64>,
    pub fit_error: Option<String>,
    /// ζ − ζ of the paper's model at this disorder, same window.
    pub delta_zeta: Option<f64>,
    pub delta_zeta_err: Option<f64>,
    /// ζ_loc from Δh(ℓ) at the largest size at which every model of this disorder has one
    /// (enough samples), and that size.
    pub zeta_local_dh: Option<f64>,
    pub zeta_local_dh_err: Option<f64>,
    pub zeta_local_l: Option<usize>,
    pub samples_in_window: usize,
    pub samples: usize,
    pub cpu_time_s: f64,
}

#[derive(Debug, Serialize)]
struct Comparison {
    format: String,
    window_rule: String,
    rows: Vec<VariantRow>,
}

/// The common window of disorder `d`: the intersection of every model's window.
fn common_window(models: &[Model], d: f64) -> Option<FitWindow> {
    let windows = models
        .iter()
        .filter_map(|m| disorder_of(m, d))
        .map(|r| FitWindow {
            min_l: r.fit_min_l,
            max_l: r.fit_max_l,
        });
    windows.reduce(|a, b| FitWindow {
        min_l: a.min_l.max(b.min_l),
        max_l: a.max_l.min(b.max_l),
    })
}

fn disorder_of(m: &Model, d: f64) -> Option<&DisorderReport> {
    m.report.disorders.iter().find(|r| r.disorder == d)
}

/// `d` refitted over `window` (for the table and the figure); the paper's value left out.
fn refit(d: &DisorderReport, window: FitWindow) -> (DisorderReport, Option<String>) {
    let mut out = d.clone();
    out.paper = None;
    out.fit_min_l = window.min_l;
    out.fit_max_l = window.max_l;
    let (fit, error, fitted) = fit_rows(&mut out.sizes, window);
    out.zeta = fit.as_ref().map(|f| f.zeta);
    out.zeta_err = fit.as_ref().and_then(|f| f.zeta_err);
    out.zeta_err_scaled = fit.as_ref().and_then(|f| f.zeta_err_scaled());
    out.zeta_err_quoted = fit.as_ref().and_then(quoted_error);
    out.chi2_per_dof = fit.as_ref().and_then(|f| f.chi2_per_dof);
    out.intercept = fit.as_ref().map(|f| f.intercept);
    out.window = fitted;
    (out, error)
}

pub fn run(args: VariantsArgs) -> Result<()> {
    let reference: Reference = serde_json::from_str(REFERENCE).context("reference values")?;
    let settings = Settings {
        resamples: args.resamples,
        seed: super::bootstrap::DEFAULT_SEED,
        correction_min_l: 8,
    };
    // Group the directories by model, in the order given (the paper's model first).
    let mut groups: Vec<(String, bool, Vec<PathBuf>)> = Vec::new();
    for dir in &args.dirs {
        let manifest = store::Manifest::read(dir)?
            .with_context(|| format!("{} has no {}", dir.display(), store::MANIFEST_FILE))?;
        let label = model_label(&manifest.compat).with_context(|| format!("{}", dir.display()))?;
        match groups.iter_mut().find(|(l, _, _)| *l == label) {
            Some((_, _, dirs)) => dirs.push(dir.clone()),
            None => groups.push((label, is_paper_model(&manifest.compat), vec![dir.clone()])),
        }
    }
    groups.sort_by_key(|(_, paper, _)| !paper);
    if groups.len() < 2 {
        bail!("all the directories hold one model: nothing to compare (use `cargo xtask report`)");
    }
    let mut models = Vec::new();
    for (label, paper, dirs) in groups {
        let loaded = load(&dirs, args.quiet)?;
        let report =
            aggregate(&loaded, &reference, &settings).with_context(|| format!("model {label}"))?;
        models.push(Model {
            label,
            paper,
            report,
        });
    }
    let mut disorders: Vec<f64> = models
        .iter()
        .flat_map(|m| m.report.disorders.iter().map(|d| d.disorder))
        .collect();
    disorders.sort_by(f64::total_cmp);
    disorders.dedup();

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut rows = Vec::new();
    for &d in &disorders {
        let Some(window) = common_window(&models, d) else {
            continue;
        };
        let mut refits = Vec::new();
        for m in &models {
            if let Some(r) = disorder_of(m, d) {
                let (refit, error) = refit(r, window);
                refits.push((m, refit, error));
            }
        }
        // ζ_loc compared at one size: the largest every model has a headline ζ_loc at.
        let local_l = refits
            .iter()
            .map(|(_, r, _)| r.zeta_local.as_ref().map(|h| h.l))
            .collect::<Option<Vec<usize>>>()
            .and_then(|ls| ls.into_iter().min());
        let baseline = refits
            .iter()
            .find(|(m, _, _)| m.paper)
            .map(|(_, r, _)| (r.zeta, r.zeta_err_quoted));
        for (m, r, error) in &refits {
            let delta = match (baseline, m.paper) {
                (Some((Some(z0), e0)), false) => r.zeta.map(|z| (z - z0, e0)),
                _ => None,
            };
            let dh = local_l.and_then(|l| {
                r.local
                    .iter()
                    .find(|s| s.l == l)
                    .and_then(|s| s.zeta_dh)
                    .map(|f| (f, l))
            });
            rows.push(VariantRow {
                disorder: d,
                model: m.label.clone(),
                paper_model: m.paper,
                window: r.window.clone(),
                zeta: r.zeta,
                zeta_err: r.zeta_err_quoted,
                chi2_per_dof: r.chi2_per_dof,
                fit_error: error.clone(),
                delta_zeta: delta.map(|(v, _)| v),
                delta_zeta_err: delta
                    .and_then(|(_, e0)| Some((e0?.powi(2) + r.zeta_err_quoted?.powi(2)).sqrt())),
                zeta_local_dh: dh.map(|(f, _)| f.value),
                zeta_local_dh_err: dh.and_then(|(f, _)| f.error),
                zeta_local_l: dh.map(|(_, l)| l),
                samples_in_window: r
                    .sizes
                    .iter()
                    .filter(|s| window.contains(s.l))
                    .map(|s| s.samples)
                    .sum(),
                samples: r.samples,
                cpu_time_s: r.cpu_time_s,
            });
        }
        let series: Vec<&DisorderReport> = refits.iter().map(|(_, r, _)| r).collect();
        let names: Vec<String> = refits.iter().map(|(m, _, _)| m.label.clone()).collect();
        super::plot::plot_series(
            &series,
            &names,
            &format!("D = {d}: W(L) per model variant"),
            &args.out.join(format!("W_L_variants_D{d}")),
        )?;
    }
    let comparison = Comparison {
        format: "beamfrac-variants/1".into(),
        window_rule: "per disorder, the intersection of the fit windows of every campaign \
                      with that disorder"
            .into(),
        rows,
    };
    store::write_atomic(
        &args.out.join("variants.json"),
        serde_json::to_string_pretty(&comparison)?.as_bytes(),
    )?;
    store::write_atomic(
        &args.out.join("variants.md"),
        markdown(&comparison.rows).as_bytes(),
    )?;
    if !args.quiet {
        print!("{}", table(&comparison.rows));
        println!("comparison in {}", args.out.display());
    }
    Ok(())
}

/// The comparison table (Markdown).
fn table(rows: &[VariantRow]) -> String {
    let mut s = String::from(
        "| D | model | window | ζ | Δζ vs hhr | ζ_loc (Δh) | samples in window | CPU time |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let delta = match (r.delta_zeta, r.delta_zeta_err) {
            (Some(v), Some(e)) if e > 0.0 => format!("{v:+.3} ± {e:.3} ({:+.1}σ)", v / e),
            (Some(v), e) => pm(Some(v), e, 3),
            _ => "—".into(),
        };
        let local = match r.zeta_local_l {
            Some(l) => format!("{} (L = {l})", pm(r.zeta_local_dh, r.zeta_local_dh_err, 2)),
            None => "—".into(),
        };
        let zeta = match &r.fit_error {
            Some(e) => format!("no fit: {e}"),
            None => pm(r.zeta, r.zeta_err, 3),
        };
        writeln!(
            s,
            "| {} | {} | {} | {zeta} | {delta} | {local} | {} | {} |",
            r.disorder,
            r.model,
            if r.window.is_empty() {
                "—".into()
            } else {
                list(&r.window)
            },
            r.samples_in_window,
            duration(r.cpu_time_s)
        )
        .ok();
    }
    s
}

fn markdown(rows: &[VariantRow]) -> String {
    let mut s = String::from("# Model variants side by side\n\n");
    s.push_str(&table(rows));
    s.push_str(
        "\n## How the numbers are computed\n\n\
         - Window: per disorder, the intersection of the fit windows of every campaign with \
         that disorder, so every model is fitted over the same sizes.\n\
         - ζ: weighted least squares of ln W against ln L over the window's sizes with \
         samples (W = √⟨W²⟩ recomputed from the stored heights, delta-method errors); the \
         error is the larger of the fit's and the one scaled by √(χ²/dof).\n\
         - Δζ: ζ minus the paper's model's (`hhr`) ζ at the same disorder and window, the two \
         errors added in quadrature. The campaigns share their seeds (the same t_A and t_M \
         per sample), so the two ζ are positively correlated and this error is an upper \
         bound: a |Δζ| beyond it is significant.\n\
         - ζ_loc (Δh): the local exponent of the Δh(ℓ) fit at one size per disorder, the \
         largest at which every model has enough samples (see the per-model reports).\n\
         - Figures: `W_L_variants_D*.png` (one series per model; filled circles are the \
         window's sizes).\n",
    );
    s
}
