//! The upper panel: W against L on log-log axes with error bars, the headline fit and, for a
//! single disorder, the correction-to-scaling fit and the paper's slope. With several
//! series, each is named by the caller (a disorder, or a model variant) and labelled with its ζ.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Result, all_sizes, colour, error_bar, fail, log_ticks};
use scaling::{DisorderReport, SizeRow};

/// 41 points of `W = exp(c + z ln L)` from `from` to `to`, evenly spaced in ln L.
fn power_line(z: f64, c: f64, from: f64, to: f64) -> impl Iterator<Item = (f64, f64)> + Clone {
    (0..=40).map(move |i| {
        let l = from * (to / from).powf(i as f64 / 40.0);
        (l, (c + z * l.ln()).exp())
    })
}

/// Lower and upper end of a size's error bar (kept positive for the log axis).
fn bar_ends(r: &SizeRow) -> (f64, f64) {
    let e = r.w_err.unwrap_or(0.0);
    ((r.w - e).max(r.w * 0.5), r.w + e)
}

pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ds: &[&DisorderReport],
    names: &[String],
    title: &str,
    x_range: Range<f64>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = fail::<DrawingAreaErrorKind<DB::ErrorType>>(title);
    let rows = || ds.iter().flat_map(|d| d.sizes.iter());
    let w_min = rows()
        .map(|r| bar_ends(r).0)
        .fold(f64::INFINITY, f64::min)
        .max(1e-6);
    let w_max = rows()
        .map(|r| bar_ends(r).1)
        .fold(0.0, f64::max)
        .max(w_min * 1.01);
    let y_range = (w_min / 1.3)..(w_max * 1.3);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            x_range.clone().log_scale().with_key_points(all_sizes(ds)),
            y_range
                .clone()
                .log_scale()
                .with_key_points(log_ticks(y_range.start, y_range.end)),
        )
        .map_err(&err)?;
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
        .map_err(&err)?;

    let single = ds.len() == 1;
    for (i, d) in ds.iter().enumerate() {
        let c = colour(i, ds.len());
        for r in d.sizes.iter().filter(|r| r.w_err.is_some()) {
            let (y0, y1) = bar_ends(r);
            chart
                .draw_series(
                    error_bar(r.l as f64, y0, y1)
                        .into_iter()
                        .map(|seg| PathElement::new(seg, c.stroke_width(1))),
                )
                .map_err(&err)?;
        }
        let label = if single {
            "W(L) ± se (filled: fitted)".to_string()
        } else {
            format!(
                "{}: ζ = {}",
                names.get(i).map_or("", String::as_str),
                scaling::format::pm(d.zeta, d.zeta_err_quoted, 3)
            )
        };
        chart
            .draw_series(d.sizes.iter().map(|r| {
                let style = if r.in_fit {
                    c.filled()
                } else {
                    c.stroke_width(2)
                };
                Circle::new((r.l as f64, r.w), 5, style)
            }))
            .map_err(&err)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));

        let (Some(zeta), Some(intercept), Some(&a), Some(&b)) = (
            d.zeta,
            d.intercept,
            d.window.iter().min(),
            d.window.iter().max(),
        ) else {
            continue;
        };
        let (a, b) = (a as f64, b as f64);
        let red = if single { RGBColor(200, 30, 30) } else { c };
        let fit = chart
            .draw_series(LineSeries::new(
                power_line(zeta, intercept, a, b),
                red.stroke_width(2),
            ))
            .map_err(&err)?;
        if single {
            fit.label(format!("fit: ζ = {zeta:.3} (L = {a}–{b})"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2))
                });
        }
        if !single {
            continue;
        }
        if let Some(f) = &d.correction.fit {
            let green = RGBColor(0, 140, 60);
            let (lo, hi) = (f.sizes[0] as f64, *f.sizes.last().unwrap_or(&0) as f64);
            let curve = (0..=60).map(|i| {
                let l = lo * (hi / lo).powf(i as f64 / 60.0);
                (l, f.predict(l))
            });
            chart
                .draw_series(DashedLineSeries::new(curve, 3, 4, green.stroke_width(3)))
                .map_err(&err)?
                .label(format!(
                    "A·L^ζ·(1 + B/L): ζ = {:.3}, B = {:.2}",
                    f.zeta, f.b
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(3))
                });
        }
        if let Some(p) = &d.paper {
            // Through our fitted line at the geometric middle of the fitted sizes.
            let mid = (a * b).sqrt().ln();
            let c = intercept + (zeta - p.zeta) * mid;
            let blue = RGBColor(30, 80, 200);
            chart
                .draw_series(DashedLineSeries::new(
                    power_line(p.zeta, c, x_range.start, x_range.end),
                    8,
                    5,
                    blue.stroke_width(2),
                ))
                .map_err(&err)?
                .label(format!("paper's slope ζ = {} ± {}", p.zeta, p.zeta_err))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(&err)?;
    Ok(())
}
