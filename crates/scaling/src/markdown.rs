//! `report.md`: the summary table, the README's results table ([`crate::results_table`]), the
//! "Errors" section and per disorder the size table, the headline ζ, the local slopes, ζ over
//! windows, the correction-to-scaling fit and the figure.

use std::fmt::Write as _;

use crate::format::{ALL_PLOT_STEM, duration, list, opt, plot_stem, pm};
use crate::model::{CorrectionReport, DisorderReport, Report};

/// The Markdown text of `report.md`.
pub fn report_markdown(report: &Report) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Crack roughness W(L) and ζ\n");
    let _ = writeln!(
        md,
        "{} distinct samples, total CPU time {} (sum of per-sample CPU times — wall times for samples that predate their recording — one thread per sample).\n",
        report.samples,
        duration(report.cpu_time_s)
    );
    let _ = writeln!(md, "Sources:\n");
    for s in &report.sources {
        let _ = writeln!(
            md,
            "- `{}`: campaign `{}` (hash `{}`), {} sample files{}{}",
            s.dir,
            s.campaign,
            &s.hash[..12.min(s.hash.len())],
            s.files,
            if s.invalid > 0 {
                format!(", {} invalid skipped", s.invalid)
            } else {
                String::new()
            },
            if s.recovered > 0 {
                format!(
                    ", {} of them with a solve recovered after a breakdown of conjugate gradients",
                    s.recovered
                )
            } else {
                String::new()
            }
        );
    }
    if report.duplicates > 0 {
        let _ = writeln!(md, "- {} duplicate sample files merged", report.duplicates);
    }
    summary(&mut md, report);
    let _ = writeln!(md, "\n## Results table\n");
    let _ = writeln!(
        md,
        "As in the README: ζ with its quoted error, the last local slope with its bootstrap error, ζ_loc from Δh at the largest size with enough samples (jackknife error), k σ = (ours − paper)/√(σ² + σ_paper²).\n"
    );
    md.push_str(&crate::results_table::results_table(report));
    let _ = writeln!(md, "\n## Errors\n");
    for note in &report.errors {
        let _ = writeln!(md, "- {note}");
    }
    for d in &report.disorders {
        disorder(&mut md, d);
    }
    md
}

fn summary(md: &mut String, report: &Report) {
    let _ = writeln!(md, "\n## Summary\n");
    let _ = writeln!(
        md,
        "| D | ζ (ours) | sizes fitted | χ²/dof | ζ with 1 + B/L | B | ζ_loc Δh (L) | ζ_loc S (L) | ζ (paper) | paper's sizes |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for d in &report.disorders {
        let (pz, pw) = match &d.paper {
            Some(p) => (format!("{} ± {}", p.zeta, p.zeta_err), list(&p.window)),
            None => ("—".into(), "—".into()),
        };
        let (cz, cb) = match &d.correction.fit {
            Some(f) => (
                pm(Some(f.zeta), Some(f.zeta_err.max(f.zeta_err_scaled)), 3),
                pm(Some(f.b), Some(f.b_err.max(f.b_err_scaled)), 2),
            ),
            None => ("—".into(), "—".into()),
        };
        let (ld, ls) = match &d.zeta_local {
            Some(h) => (
                format!("{} ({})", crate::local::show(&h.dh), h.l),
                format!("{} ({})", crate::local::show(&h.spectrum), h.l),
            ),
            None => ("—".into(), "—".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {cz} | {cb} | {ld} | {ls} | {pz} | {pw} |",
            d.disorder,
            pm(d.zeta, d.zeta_err_quoted, 3),
            list(&d.window),
            opt(d.chi2_per_dof, 2),
        );
    }
    let _ = writeln!(md, "\nReference: {}.", report.reference);
    let _ = writeln!(md, "\n![W against L, all disorders]({ALL_PLOT_STEM}.svg)");
}

fn disorder(md: &mut String, d: &DisorderReport) {
    let _ = writeln!(md, "\n## D = {}\n", d.disorder);
    let _ = writeln!(md, "Fit window: {}.\n", d.fit_rule);
    let _ = writeln!(
        md,
        "| L | samples | W | ± | ± (bootstrap) | W_x | W_y | W_x/W_y | breaks (mean) | wall/sample | fitted |"
    );
    let _ = writeln!(
        md,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|"
    );
    for r in &d.sizes {
        let samples = if r.planned > 0 && r.planned != r.samples {
            format!("{} of {}", r.samples, r.planned)
        } else {
            r.samples.to_string()
        };
        let _ = writeln!(
            md,
            "| {} | {} | {:.4} | {} | {} | {:.4} | {:.4} | {} | {:.1} | {:.2} s | {} |",
            r.l,
            samples,
            r.w,
            opt(r.w_err, 4),
            opt(r.w_err_bootstrap, 4),
            r.w_x,
            r.w_y,
            pm(r.w_x_over_w_y, r.w_x_over_w_y_err, 3),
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
                 rescaled by √(χ²/dof) {}; the larger is quoted; bootstrap {}).",
                pm(d.zeta, d.zeta_err_quoted, 3),
                d.fit_kind.as_deref().unwrap_or("?"),
                list(&d.window),
                opt(d.chi2_per_dof, 2),
                opt(d.zeta_err, 3),
                opt(d.zeta_err_scaled, 3),
                opt(d.zeta_err_bootstrap, 3),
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
    slopes(md, d);
    windows(md, d);
    correction(md, &d.correction);
    robust(md, &d.robust);
    let stem = plot_stem(d.disorder);
    let _ = writeln!(md, "\n![W against L, D = {}]({stem}.svg)", d.disorder);
    let _ = writeln!(
        md,
        "\n### Local roughness\n\nEvery X and Y trace of every crack surface of a size, \
         pooled (docs/model.md \"Local roughness\"); ζ_loc over the roughness crate's default windows, \
         jackknife errors over samples.\n\n![Δh(ℓ) of every size, and collapsed as Δh/L^ζ \
         against ℓ/L with the headline ζ](dh_D{}.svg)\n",
        d.disorder
    );
    md.push_str(&crate::local::markdown(&d.local));
    if !d.difference_distributions.is_empty() {
        let _ = writeln!(
            md,
            "\n![p(Δh(ℓ)) of the largest size in units of Δh(ℓ), with the unit Gaussian](pdh_D{}.svg)",
            d.disorder
        );
    }
    let _ = writeln!(
        md,
        "\n### Fracture statistics\n\nPeak force over all samples; bursts and damage over the \
         samples that record them (files from before 2026-12-20 do not: counted as missing). \
         Rules: `crates/scaling/src/fracture_stats.rs`.\n"
    );
    md.push_str(&crate::fracture_stats::markdown(&d.fracture));
    if d.fracture.iter().any(|s| s.bursts_displacement.bursts > 0) {
        let _ = writeln!(
            md,
            "\n![Burst-size distributions P(s) per L, displacement and force control](bursts_D{}.svg)",
            d.disorder
        );
    }
    if !d.pictures.is_empty() {
        let _ = writeln!(md, "\n### Crack surfaces (`beamfrac render`)\n");
        for p in &d.pictures {
            let _ = writeln!(
                md,
                "![D = {}, L = {}, sample {} (seed {})]({})",
                d.disorder, p.l, p.index, p.seed, p.file
            );
        }
    }
}

fn slopes(md: &mut String, d: &DisorderReport) {
    let _ = writeln!(md, "\n### Local slopes\n");
    if d.local_slopes.is_empty() {
        let _ = writeln!(md, "Not enough sizes (one).");
        return;
    }
    let _ = writeln!(md, "| L → L' | ζ_i | ± (bootstrap) | ± (delta method) |");
    let _ = writeln!(md, "|---|---:|---:|---:|");
    for s in &d.local_slopes {
        let _ = writeln!(
            md,
            "| {} → {} | {:.3} | {} | {} |",
            s.l_lo,
            s.l_hi,
            s.zeta,
            opt(s.err_bootstrap, 3),
            opt(s.err_delta, 3)
        );
    }
}

fn windows(md: &mut String, d: &DisorderReport) {
    let _ = writeln!(md, "\n### ζ over windows\n");
    if d.windows.is_empty() {
        let _ = writeln!(md, "Not enough sizes.");
        return;
    }
    let _ = writeln!(
        md,
        "| window | sizes | ζ | ± | ± scaled | ± (bootstrap) | χ²/dof | |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|---|");
    for w in &d.windows {
        let _ = writeln!(
            md,
            "| {}–{} | {} | {:.3} | {} | {} | {} | {} | {} |",
            w.min_l,
            w.max_l,
            w.sizes.len(),
            w.zeta,
            opt(w.zeta_err, 3),
            opt(w.zeta_err_scaled, 3),
            opt(w.zeta_err_bootstrap, 3),
            opt(w.chi2_per_dof, 2),
            if w.headline { "headline" } else { "" }
        );
    }
}

fn correction(md: &mut String, c: &CorrectionReport) {
    let _ = writeln!(
        md,
        "\n### Correction to scaling, W = A·L^ζ·(1 + B/L), {} ≤ L ≤ {}\n",
        c.min_l, c.max_l
    );
    if !c.left_out.is_empty() {
        let _ = writeln!(
            md,
            "Left out (one sample, no error): L = {}.\n",
            list(&c.left_out)
        );
    }
    match (&c.fit, &c.refused) {
        (Some(f), _) => {
            let _ = writeln!(
                md,
                "ζ = {:.3} ± {:.3} (scaled {:.3}, bootstrap {}), B = {:.2} ± {:.2} (scaled {:.2}, \
                 bootstrap {}), A = {:.4}; χ² = {:.2} for {} dof (χ²/dof = {:.2}), L = {}.{}",
                f.zeta,
                f.zeta_err,
                f.zeta_err_scaled,
                opt(f.zeta_err_bootstrap, 3),
                f.b,
                f.b_err,
                f.b_err_scaled,
                opt(f.b_err_bootstrap, 2),
                f.a,
                f.chi2,
                f.dof,
                f.chi2_per_dof,
                list(&f.sizes),
                if f.bootstrap_failed > 0 {
                    format!(
                        " Bootstrap resamples that did not fit (not used): {}.",
                        f.bootstrap_failed
                    )
                } else {
                    String::new()
                }
            );
        }
        (None, Some(e)) => {
            let _ = writeln!(md, "No fit: {e}.");
        }
        (None, None) => {}
    }
}

/// The robust estimator's section (`crate::robust`).
fn robust(md: &mut String, r: &crate::robust::RobustReport) {
    let _ = writeln!(md, "\n### Robust estimator: the {}\n", r.estimator);
    let _ = writeln!(
        md,
        "ζ is the unweighted least-squares slope of ln W against ln L over the headline fit's \
         sizes with at least {} samples ({}), for the median and for ⟨W²⟩^½ alike; errors are \
         bootstrap standard deviations over paired resamples (the same draws for both).{}\n",
        crate::robust::MEDIAN_MIN_SAMPLES,
        list(&r.window),
        if r.left_out.is_empty() {
            String::new()
        } else {
            format!(
                " Left out for too few samples (a median of so few is biased towards their \
                 mean): {}.",
                r.left_out
                    .iter()
                    .map(|(l, n)| format!("L = {l} ({n})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    );
    let _ = writeln!(md, "| L | median W | ± (bootstrap) |");
    let _ = writeln!(md, "|---:|---:|---:|");
    for s in &r.sizes {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {} |",
            s.l,
            s.w_median,
            opt(s.w_median_err, 4)
        );
    }
    let verdict = match r.agree {
        Some(true) => "the two agree (within twice the error of their difference)",
        Some(false) => "the two DISAGREE (by more than twice the error of their difference)",
        None => "no verdict (no bootstrap error)",
    };
    let _ = writeln!(
        md,
        "\nζ (median) = {}; ζ (⟨W²⟩^½, same fit) = {}; difference {}: {verdict}.",
        pm(r.zeta, r.zeta_err, 3),
        opt(r.zeta_rms, 3),
        pm(r.difference, r.difference_err, 3),
    );
}
