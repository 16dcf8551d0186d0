//! `report.csv`: one line per disorder and size (the per-size table of `report.md`).

use std::fmt::Write as _;

use crate::model::Report;

/// The CSV text of `report.csv`, with a header line.
pub fn report_csv(report: &Report) -> String {
    let mut s = String::from(
        "disorder,L,samples,planned,w,w_err,w_err_bootstrap,w_x,w_y,w_x_over_w_y,w_x_over_w_y_err,breaks_mean,wall_mean_s,cpu_time_s,in_fit\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |e| e.to_string());
    for d in &report.disorders {
        for r in &d.sizes {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                d.disorder,
                r.l,
                r.samples,
                r.planned,
                r.w,
                opt(r.w_err),
                opt(r.w_err_bootstrap),
                r.w_x,
                r.w_y,
                opt(r.w_x_over_w_y),
                opt(r.w_x_over_w_y_err),
                r.breaks_mean,
                r.wall_mean_s,
                r.cpu_time_s,
                r.in_fit
            );
        }
    }
    s
}
