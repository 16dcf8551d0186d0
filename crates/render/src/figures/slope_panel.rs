//! The lower panel: local slopes ζ_i against L (at the geometric mean of the two sizes, log
//! axis) with their bootstrap errors, and horizontal lines at our ζ, the corrected ζ (one
//! disorder) and the paper's ζ.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Result, all_sizes, colour, error_bar, fail};
use scaling::{DisorderReport, LocalSlope};

/// The error drawn: bootstrap, else delta method, else none.
fn slope_err(s: &LocalSlope) -> Option<f64> {
    s.err_bootstrap.or(s.err_delta)
}

/// The y range: every slope with its error bar and every reference line, with a margin,
/// clipped to [−1, 3] (a slope with a huge error must not squash the others).
fn y_range(ds: &[&DisorderReport]) -> Range<f64> {
    let mut values: Vec<f64> = Vec::new();
    for d in ds {
        for s in &d.local_slopes {
            let e = slope_err(s).unwrap_or(0.0);
            values.extend([s.zeta - e, s.zeta + e]);
        }
        values.extend(d.zeta);
        values.extend(d.paper.as_ref().map(|p| p.zeta));
        if ds.len() == 1 {
            values.extend(d.correction.fit.as_ref().map(|f| f.zeta));
        }
    }
    let finite = values.iter().filter(|v| v.is_finite());
    let lo = finite
        .clone()
        .fold(f64::INFINITY, |a, &b| a.min(b))
        .max(-1.0);
    let hi = finite.fold(f64::NEG_INFINITY, |a, &b| a.max(b)).min(3.0);
    if lo.is_finite() && hi.is_finite() && hi > lo {
        let pad = 0.08 * (hi - lo);
        (lo - pad)..(hi + pad)
    } else {
        0.0..1.0
    }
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
    let y = y_range(ds);
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            x_range.clone().log_scale().with_key_points(all_sizes(ds)),
            y.clone(),
        )
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("L (local slope between successive sizes, at their geometric mean)")
        .y_desc("local slope ζ_i")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .y_labels(8)
        .max_light_lines(1)
        .draw()
        .map_err(&err)?;
    let single = ds.len() == 1;
    let hline = |v: f64| vec![(x_range.start, v), (x_range.end, v)];
    let clip = |v: f64| v.clamp(y.start, y.end);
    for (i, d) in ds.iter().enumerate() {
        let c = colour(i, ds.len());
        // A small horizontal offset per disorder keeps the error bars apart.
        let shift = if single {
            1.0
        } else {
            1.0 + 0.018 * (i as f64 - (ds.len() as f64 - 1.0) / 2.0)
        };
        let at = |s: &LocalSlope| ((s.l_lo * s.l_hi) as f64).sqrt() * shift;
        if single {
            if let Some(z) = d.zeta {
                let red = RGBColor(200, 30, 30);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        hline(z),
                        red.stroke_width(2),
                    )))
                    .map_err(&err)?
                    .label(format!("headline fit ζ = {z:.3}"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2))
                    });
            }
            if let Some(f) = &d.correction.fit {
                let green = RGBColor(0, 140, 60);
                chart
                    .draw_series(DashedLineSeries::new(
                        hline(f.zeta),
                        3,
                        4,
                        green.stroke_width(3),
                    ))
                    .map_err(&err)?
                    .label(format!("ζ with 1 + B/L = {:.3}", f.zeta))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(3))
                    });
            }
        }
        if let Some(p) = &d.paper {
            let blue = if single { RGBColor(30, 80, 200) } else { c };
            let series = chart
                .draw_series(DashedLineSeries::new(
                    hline(p.zeta),
                    8,
                    5,
                    blue.stroke_width(2),
                ))
                .map_err(&err)?;
            if single {
                series
                    .label(format!("paper ζ = {} ± {}", p.zeta, p.zeta_err))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
                    });
            }
        }
        for s in &d.local_slopes {
            if let Some(e) = slope_err(s) {
                let (y0, y1) = (clip(s.zeta - e), clip(s.zeta + e));
                chart
                    .draw_series(
                        error_bar(at(s), y0, y1)
                            .into_iter()
                            .map(|seg| PathElement::new(seg, c.stroke_width(1))),
                    )
                    .map_err(&err)?;
            }
        }
        let label = if single {
            "local slope ± bootstrap error".to_string()
        } else {
            let name = names.get(i).map_or("", String::as_str);
            match d.paper {
                Some(_) => format!("{name} (dashed: paper)"),
                None => name.to_string(),
            }
        };
        chart
            .draw_series(
                d.local_slopes
                    .iter()
                    .filter(|s| s.zeta.is_finite())
                    .map(|s| TriangleMarker::new((at(s), clip(s.zeta)), 6, c.filled())),
            )
            .map_err(&err)?
            .label(label)
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, c.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(&err)?;
    Ok(())
}
