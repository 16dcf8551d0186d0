//! The local-roughness figure of one disorder: Δh(ℓ) of every size on log-log axes (left) and
//! the same curves collapsed as Δh/L^ζ against ℓ/L with the headline ζ (right). Curves that
//! fall on one another in the right panel scale with the global exponent (no anomalous
//! scaling); a spread that grows with L means ζ_loc ≠ ζ.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Result, fail, log_ticks};
use scaling::DisorderReport;

/// Colour of the `i`-th of `n` sizes, from blue (smallest) to red (largest).
pub(super) fn size_colour(i: usize, n: usize) -> RGBColor {
    let t = if n > 1 {
        i as f64 / (n - 1) as f64
    } else {
        1.0
    };
    RGBColor((40.0 + 200.0 * t) as u8, 60, (220.0 - 190.0 * t) as u8)
}

/// A tick label with at most three significant digits (no binary-rounding tails).
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One log-log panel of `curves` (label, points).
pub(super) fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[(String, Vec<(f64, f64)>)],
    legend: SeriesLabelPosition,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = fail::<DrawingAreaErrorKind<DB::ErrorType>>(title);
    let pts = || curves.iter().flat_map(|c| c.1.iter().copied());
    let (x0, x1) = pts().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (y0, y1) = pts().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    if !(x0.is_finite() && y0.is_finite() && x0 > 0.0 && y0 > 0.0) {
        return Ok(());
    }
    let (xr, yr) = ((x0 / 1.2)..(x1 * 1.2), (y0 / 1.3)..(y1 * 1.3));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            xr.clone()
                .log_scale()
                .with_key_points(log_ticks(xr.start, xr.end)),
            yr.clone()
                .log_scale()
                .with_key_points(log_ticks(yr.start, yr.end)),
        )
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(&err)?;
    for (i, (label, points)) in curves.iter().enumerate() {
        let c = size_colour(i, curves.len());
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
            .map_err(&err)?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(&err)?;
    }
    chart
        .configure_series_labels()
        .position(legend)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(&err)?;
    Ok(())
}

/// Both panels of disorder `d` on `root`.
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &DisorderReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let title = format!("D = {}", d.disorder);
    root.fill(&WHITE).map_err(fail(&title))?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    let curves: Vec<(String, Vec<(f64, f64)>)> = d
        .local
        .iter()
        .map(|s| {
            let pts = s
                .curves
                .dh
                .l
                .iter()
                .copied()
                .zip(s.curves.dh.value.iter().copied());
            (format!("L = {}", s.l), pts.filter(|p| p.1 > 0.0).collect())
        })
        .collect();
    panel(
        &left,
        &format!("{title}: Δh(ℓ)"),
        "ℓ",
        "Δh",
        &curves,
        SeriesLabelPosition::UpperLeft,
    )?;
    if let Some(z) = d.zeta {
        let collapsed: Vec<(String, Vec<(f64, f64)>)> = d
            .local
            .iter()
            .zip(&curves)
            .map(|(s, (label, pts))| {
                let l = s.l as f64;
                let scaled = pts.iter().map(|&(x, y)| (x / l, y / l.powf(z))).collect();
                (label.clone(), scaled)
            })
            .collect();
        panel(
            &right,
            &format!("collapse with ζ = {z:.3}"),
            "ℓ / L",
            "Δh / L^ζ",
            &collapsed,
            SeriesLabelPosition::UpperLeft,
        )?;
    }
    Ok(())
}
