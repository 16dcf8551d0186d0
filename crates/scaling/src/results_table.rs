//! The results table of the README: one row per disorder with the headline ζ and its window,
//! the last local slope, ζ_loc from Δh, the paper's value, the sizes and samples, the CPU time
//! and how many standard errors lie between ours and the paper's. `report.md` carries it under
//! "Results table", and the README copies it from the combined report of the four paper
//! campaigns (the `xtask` tests check that the two agree).
//!
//! "k σ" is `(ζ − ζ_paper)/√(σ² + σ_paper²)`, σ the quoted error of the headline ζ
//! ([`DisorderReport::zeta_err_quoted`]); it is left out where either ζ or the paper's value is
//! missing.

use std::fmt::Write as _;

use crate::format::pm;
use crate::model::{DisorderReport, Report};

/// The header line of the table, as the README has it.
pub const RESULTS_TABLE_HEADER: &str = "| D | ζ (ours) | window | last local slope | ζ_loc (Δh) | ζ (paper) | paper's window | sizes | samples: all (by size from L = 10) | CPU time | k σ |";

/// The table: header, separator and one row per disorder of the report, in its order.
pub fn results_table(report: &Report) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "{RESULTS_TABLE_HEADER}");
    let _ = writeln!(t, "|{}", "---|".repeat(11));
    for d in &report.disorders {
        let _ = writeln!(t, "{}", row(d));
    }
    t
}

/// `first–last` of a list of sizes, `—` when empty.
fn span(sizes: &[usize]) -> String {
    match (sizes.first(), sizes.last()) {
        (Some(a), Some(b)) => format!("{a}–{b}"),
        _ => "—".into(),
    }
}

fn row(d: &DisorderReport) -> String {
    let slope = d.local_slopes.last().map_or("—".into(), |s| {
        format!(
            "{} ({}→{})",
            pm(Some(s.zeta), s.err_bootstrap, 2),
            s.l_lo,
            s.l_hi
        )
    });
    let local = d.zeta_local.as_ref().map_or("—".into(), |h| match &h.dh {
        Some(z) => format!("{} (L = {})", pm(Some(z.value), z.error, 2), h.l),
        None => "—".into(),
    });
    let (paper, paper_window) = d.paper.as_ref().map_or(("—".into(), "—".into()), |p| {
        (format!("{} ± {}", p.zeta, p.zeta_err), span(&p.window))
    });
    let k = match (d.zeta, d.zeta_err_quoted, &d.paper) {
        (Some(z), Some(e), Some(p)) => format!("{:.1}", (z - p.zeta) / e.hypot(p.zeta_err)),
        _ => "—".into(),
    };
    let sizes: Vec<usize> = d.sizes.iter().map(|s| s.l).collect();
    let large = d
        .sizes
        .iter()
        .filter(|s| s.l >= 10)
        .map(|s| format!("{}: {}", s.l, s.samples))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "| {} | {} | {} | {slope} | {local} | {paper} | {paper_window} | {} | {} ({large}) | {:.1} h | {k} |",
        d.disorder,
        pm(d.zeta, d.zeta_err_quoted, 2),
        span(&d.window),
        span(&sizes),
        d.samples,
        d.cpu_time_s / 3600.0,
    )
}
