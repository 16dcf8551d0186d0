//! Model variants side by side (issue #23): ζ of each failure criterion, sides and notch per
//! disorder over one common window, its difference from the paper's model, and the series of
//! a figure per disorder.
//!
//! - A *model* is one [`Report`] of samples of one physics, named by the caller
//!   ([`ModelReport`]: e.g. the criterion, periodic sides and the notch).
//! - **Window rule** (fixed in `data/campaigns/principal.toml` before its samples ran): per
//!   disorder, every model is refitted ([`fit_rows`]) over the *intersection* of the models'
//!   fit windows — the largest window inside every model's own rule — so the variants compare
//!   over the same sizes.
//! - ζ ± error: the larger of the fit's error and the one scaled by √(χ²/dof), as in the
//!   report. Δζ = ζ − ζ(paper's model) with the two errors added in quadrature. Campaigns that
//!   share their seeds (t_A and t_M of sample i of (D, L) the same under every criterion) give
//!   positively correlated ζ, so the quadrature error overstates the error of Δζ: a |Δζ|
//!   beyond it is significant.
//! - ζ_loc from Δh(ℓ) is compared at one size per disorder: the largest at which every model
//!   has its headline ζ_loc (enough samples).

use std::fmt::Write as _;

use serde::Serialize;

use crate::aggregate::{fit_rows, quoted_error};
use crate::format::{duration, list, pm};
use crate::model::{DisorderReport, Report};
use crate::windows::SizeWindow;

/// Format tag of [`Comparison`] (`variants.json`).
pub const VARIANTS_FORMAT: &str = "beamfrac-variants/1";

/// One model: its name, whether it is the paper's model and its report.
#[derive(Debug, Clone)]
pub struct ModelReport {
    /// Its name in the tables and legends (e.g. `hhr, periodic`).
    pub label: String,
    /// Whether this is the paper's model, the baseline of Δζ.
    pub paper_model: bool,
    /// Its report.
    pub report: Report,
}

/// One (disorder, model) row of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct VariantRow {
    /// Disorder exponent.
    pub disorder: f64,
    /// The model's label.
    pub model: String,
    /// Whether it is the paper's model.
    pub paper_model: bool,
    /// Sizes fitted (those of the common window with samples).
    pub window: Vec<usize>,
    /// Roughness exponent over the common window.
    pub zeta: Option<f64>,
    /// Its quoted error.
    pub zeta_err: Option<f64>,
    /// χ² per degree of freedom of that fit.
    pub chi2_per_dof: Option<f64>,
    /// Why there is no ζ.
    pub fit_error: Option<String>,
    /// ζ − ζ of the paper's model at this disorder, same window.
    pub delta_zeta: Option<f64>,
    /// The two errors of `delta_zeta` in quadrature (an upper bound, see the module docs).
    pub delta_zeta_err: Option<f64>,
    /// ζ_loc from Δh(ℓ) at the largest size at which every model of this disorder has one
    /// (enough samples), and that size.
    pub zeta_local_dh: Option<f64>,
    /// Its jackknife error.
    pub zeta_local_dh_err: Option<f64>,
    /// The size of `zeta_local_dh`.
    pub zeta_local_l: Option<usize>,
    /// Samples of the sizes in the common window.
    pub samples_in_window: usize,
    /// Samples at this disorder.
    pub samples: usize,
    /// CPU time at this disorder, seconds.
    pub cpu_time_s: f64,
}

/// `variants.json`: the rows and the rule of their window.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// [`VARIANTS_FORMAT`].
    pub format: String,
    /// The window rule, in words.
    pub window_rule: String,
    /// One row per disorder and model.
    pub rows: Vec<VariantRow>,
}

/// The series of one disorder's figure: each model's report refitted over the common window.
#[derive(Debug, Clone)]
pub struct VariantSeries {
    /// Disorder exponent.
    pub disorder: f64,
    /// The models' labels, one per report.
    pub names: Vec<String>,
    /// The models' reports of this disorder, refitted.
    pub reports: Vec<DisorderReport>,
}

/// The common window of disorder `d`: the intersection of every model's window.
fn common_window(models: &[ModelReport], d: f64) -> Option<SizeWindow> {
    let windows = models
        .iter()
        .filter_map(|m| disorder_of(m, d))
        .map(|r| SizeWindow {
            min_l: r.fit_min_l,
            max_l: r.fit_max_l,
        });
    windows.reduce(|a, b| SizeWindow {
        min_l: a.min_l.max(b.min_l),
        max_l: a.max_l.min(b.max_l),
    })
}

fn disorder_of(m: &ModelReport, d: f64) -> Option<&DisorderReport> {
    m.report.disorders.iter().find(|r| r.disorder == d)
}

/// `d` refitted over `window` (for the table and the figure); the paper's value left out.
fn refit(d: &DisorderReport, window: SizeWindow) -> (DisorderReport, Option<String>) {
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

/// The comparison of `models` (the paper's model first, by convention) and the series of one
/// figure per disorder; disorders without a common window are left out.
pub fn compare(models: &[ModelReport]) -> (Comparison, Vec<VariantSeries>) {
    let mut disorders: Vec<f64> = models
        .iter()
        .flat_map(|m| m.report.disorders.iter().map(|d| d.disorder))
        .collect();
    disorders.sort_by(f64::total_cmp);
    disorders.dedup();
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for &d in &disorders {
        let Some(window) = common_window(models, d) else {
            continue;
        };
        let mut refits = Vec::new();
        for m in models {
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
            .find(|(m, _, _)| m.paper_model)
            .map(|(_, r, _)| (r.zeta, r.zeta_err_quoted));
        for (m, r, error) in &refits {
            let delta = match (baseline, m.paper_model) {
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
                paper_model: m.paper_model,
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
        figures.push(VariantSeries {
            disorder: d,
            names: refits.iter().map(|(m, _, _)| m.label.clone()).collect(),
            reports: refits.into_iter().map(|(_, r, _)| r).collect(),
        });
    }
    let comparison = Comparison {
        format: VARIANTS_FORMAT.into(),
        window_rule: "per disorder, the intersection of the fit windows of every campaign \
                      with that disorder"
            .into(),
        rows,
    };
    (comparison, figures)
}

/// The comparison table (Markdown), as the terminal shows it.
pub fn variants_table(rows: &[VariantRow]) -> String {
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

/// `variants.md`: the table and how its numbers are computed.
pub fn variants_markdown(rows: &[VariantRow]) -> String {
    let mut s = String::from("# Model variants side by side\n\n");
    s.push_str(&variants_table(rows));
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
