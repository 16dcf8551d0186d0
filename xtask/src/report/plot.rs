//! Log-log plots of W against L (like the paper's Figs. 3–6), as SVG and PNG.
//!
//! Filled circles are the sizes in the fit, open circles the others, with ±1 standard-error
//! bars; the solid line is our fit over the fitted sizes, the dashed line has the paper's
//! slope and passes through our fitted line at the geometric middle of the fitted sizes, so
//! the two slopes can be compared by eye. Text uses the bundled Ubuntu Light font
//! (`epaint_default_fonts`), registered with plotters' `ab_glyph` backend: no system fonts.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::DisorderReport;

/// Registers the bundled font as "sans-serif" once.
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("cannot load the bundled font"))
    }
}

/// Writes `{stem}.svg` and `{stem}.png`.
pub fn plot_disorder(d: &DisorderReport, stem: &Path) -> Result<()> {
    register_font()?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    {
        let root = SVGBackend::new(&svg, (800, 600)).into_drawing_area();
        draw(&root, d)?;
        root.present()
            .map_err(|e| anyhow!("cannot write {}: {e}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, (800, 600)).into_drawing_area();
        draw(&root, d)?;
        root.present()
            .map_err(|e| anyhow!("cannot write {}: {e}", png.display()))?;
    }
    Ok(())
}

/// Tick values 1-2-5 × 10^k inside `[lo, hi]`, or 1…9 × 10^k when that gives fewer than
/// three, or the two ends.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let pick = |mantissas: &[f64]| -> Vec<f64> {
        let (k0, k1) = (lo.log10().floor() as i32 - 1, hi.log10().ceil() as i32 + 1);
        (k0..=k1)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| *v >= lo && *v <= hi)
            .collect()
    };
    let coarse = pick(&[1.0, 2.0, 5.0]);
    if coarse.len() >= 3 {
        return coarse;
    }
    let fine = pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if fine.len() >= 2 { fine } else { vec![lo, hi] }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &DisorderReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("plot D = {}: {e:?}", d.disorder);
    root.fill(&WHITE).map_err(err)?;
    let rows = &d.sizes;
    let l_min = rows
        .iter()
        .map(|r| r.l as f64)
        .fold(f64::INFINITY, f64::min);
    let l_max = rows.iter().map(|r| r.l as f64).fold(0.0, f64::max);
    let lo = |r: &super::SizeRow| (r.w - r.w_err.unwrap_or(0.0)).max(r.w * 0.5);
    let hi = |r: &super::SizeRow| r.w + r.w_err.unwrap_or(0.0);
    let w_min = rows.iter().map(lo).fold(f64::INFINITY, f64::min).max(1e-6);
    let w_max = rows.iter().map(hi).fold(0.0, f64::max).max(w_min * 1.01);
    let x_range = (l_min / 1.25)..(l_max * 1.25);
    let y_range = (w_min / 1.3)..(w_max * 1.3);
    let title = match d.zeta {
        Some(z) => format!(
            "D = {}: ζ = {z:.3} ± {:.3}",
            d.disorder,
            d.zeta_err_quoted.unwrap_or(f64::NAN)
        ),
        None => format!("D = {}", d.disorder),
    };
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(
            x_range
                .clone()
                .log_scale()
                .with_key_points(rows.iter().map(|r| r.l as f64).collect()),
            y_range
                .clone()
                .log_scale()
                .with_key_points(log_ticks(y_range.start, y_range.end)),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("L")
        .y_desc("W")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| {
            format!("{y:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        })
        .draw()
        .map_err(err)?;

    // Error bars: vertical segments with small caps (multiplicative width on the log axis).
    for r in rows {
        if let Some(e) = r.w_err {
            let (x, cap) = (r.l as f64, 1.03);
            let (y0, y1) = ((r.w - e).max(r.w * 0.5), r.w + e);
            for seg in [
                vec![(x, y0), (x, y1)],
                vec![(x / cap, y0), (x * cap, y0)],
                vec![(x / cap, y1), (x * cap, y1)],
            ] {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        seg,
                        BLACK.stroke_width(1),
                    )))
                    .map_err(err)?;
            }
        }
    }
    chart
        .draw_series(rows.iter().map(|r| {
            let style = if r.in_fit {
                BLACK.filled()
            } else {
                BLACK.stroke_width(2)
            };
            Circle::new((r.l as f64, r.w), 5, style)
        }))
        .map_err(err)?
        .label("W(L) (filled: fitted)")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));

    if let (Some(zeta), Some(intercept), Some(&a), Some(&b)) = (
        d.zeta,
        d.intercept,
        d.window.iter().min(),
        d.window.iter().max(),
    ) {
        let (a, b) = (a as f64, b as f64);
        let line = |z: f64, c: f64, from: f64, to: f64| {
            (0..=40).map(move |i| {
                let l = from * (to / from).powf(i as f64 / 40.0);
                (l, (c + z * l.ln()).exp())
            })
        };
        let red = RGBColor(200, 30, 30);
        chart
            .draw_series(LineSeries::new(
                line(zeta, intercept, a, b),
                red.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("fit: ζ = {zeta:.3} (L = {}–{})", a, b))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
        if let Some(p) = &d.paper {
            // Through our fitted line at the geometric middle of the fitted sizes.
            let mid = (a * b).sqrt().ln();
            let c = intercept + (zeta - p.zeta) * mid;
            let blue = RGBColor(30, 80, 200);
            chart
                .draw_series(DashedLineSeries::new(
                    line(p.zeta, c, x_range.start, x_range.end),
                    8,
                    5,
                    blue.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("paper's slope ζ = {} ± {}", p.zeta, p.zeta_err))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    Ok(())
}
