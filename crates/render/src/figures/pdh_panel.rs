//! p(Δh(ℓ)) of one disorder's largest size: the height differences at a few lags in units
//! of Δh(ℓ), on a logarithmic density axis, with the unit Gaussian. Curves that fall on one
//! another collapse; a Gaussian shape means zero excess kurtosis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::dh_panel::size_colour;
use super::{Result, fail, log_ticks};
use scaling::DisorderReport;

/// The figure of disorder `d` on `root` (nothing drawn without distributions).
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &DisorderReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let l = d.local.last().map_or(0, |s| s.l);
    let title = format!("D = {}, L = {l}: p(Δh(ℓ)) in units of Δh(ℓ)", d.disorder);
    let err = fail::<DrawingAreaErrorKind<DB::ErrorType>>(&title);
    root.fill(&WHITE).map_err(&err)?;
    let pts = || {
        d.difference_distributions
            .iter()
            .flat_map(|p| p.density.iter())
    };
    let u_max = pts().map(|p| p.0.abs()).fold(3.0f64, f64::max).min(8.0);
    let p_min = pts().map(|p| p.1).fold(f64::INFINITY, f64::min).max(1e-6);
    let yr = (p_min / 2.0)..1.0;
    let mut chart = ChartBuilder::on(root)
        .caption(&title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            -u_max..u_max,
            yr.clone()
                .log_scale()
                .with_key_points(log_ticks(yr.start, yr.end)),
        )
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("δ / Δh(ℓ)")
        .y_desc("density")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(&err)?;
    let gauss = (0..=200).map(|i| {
        let u = -u_max + 2.0 * u_max * i as f64 / 200.0;
        (
            u,
            (-u * u / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt(),
        )
    });
    chart
        .draw_series(LineSeries::new(
            gauss.filter(|p| p.1 >= yr.start),
            BLACK.stroke_width(1),
        ))
        .map_err(&err)?
        .label("unit Gaussian")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.stroke_width(1)));
    let n = d.difference_distributions.len();
    for (i, p) in d.difference_distributions.iter().enumerate() {
        let c = size_colour(i, n);
        let points: Vec<(f64, f64)> = p
            .density
            .iter()
            .copied()
            .filter(|q| q.0.abs() <= u_max)
            .collect();
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
            .map_err(&err)?
            .label(format!("ℓ = {}", p.l))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
        chart
            .draw_series(points.iter().map(|&q| Circle::new(q, 3, c.filled())))
            .map_err(&err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(&err)?;
    Ok(())
}
