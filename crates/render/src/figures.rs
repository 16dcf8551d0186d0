//! Figures like the paper's Figs. 3–6, as SVG and PNG: per disorder and for all disorders.
//!
//! Each figure has two panels: W against L on log-log axes (upper, [`w_panel`]) and the local
//! slopes between successive sizes (lower, [`slope_panel`]), on the same logarithmic L axis.
//! In the upper panel filled circles are the sizes in the headline fit, open circles the
//! others, with ±1 standard-error bars (delta method); the solid line is the headline fit over
//! its sizes; in the one-disorder figure the dotted green curve is the fit with a correction
//! to scaling and the dashed blue line has the paper's slope, drawn through our fitted line at
//! the geometric middle of the fitted sizes so the two slopes compare by eye. In the lower
//! panel each local slope sits at the geometric mean of its two sizes, with its bootstrap
//! error (the delta-method one when there is no bootstrap); horizontal lines mark our ζ, the
//! corrected ζ and the paper's. Text uses the bundled Ubuntu Light font that
//! [`render::register_font`] registers with plotters' `ab_glyph` backend: no system fonts.

mod burst_panel;
mod dh_panel;
mod pdh_panel;
mod slope_panel;
mod w_panel;

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::model::DisorderReport;

/// Figure size in pixels.
const SIZE: (u32, u32) = (820, 1000);
/// Height of the upper panel.
const UPPER: u32 = 620;

/// A drawing error as an [`anyhow::Error`].
fn fail<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> anyhow::Error + '_ {
    move |e| anyhow!("plot {what}: {e:?}")
}

/// Line colour of the `i`-th disorder (of `n`) in a shared figure; black when alone.
fn colour(i: usize, n: usize) -> RGBColor {
    const PALETTE: [RGBColor; 6] = [
        RGBColor(0, 90, 180),
        RGBColor(200, 30, 30),
        RGBColor(0, 140, 60),
        RGBColor(230, 130, 0),
        RGBColor(120, 50, 160),
        RGBColor(90, 90, 90),
    ];
    if n == 1 {
        BLACK
    } else {
        PALETTE[i % PALETTE.len()]
    }
}

/// Writes `{stem}.svg` and `{stem}.png`, drawing each with `draw`.
fn write_both(
    stem: &Path,
    draw: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    write_sized(stem, SIZE, draw, draw_png)
}

/// [`write_both`] at another size.
fn write_sized(
    stem: &Path,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    render::register_font()?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw(&root)?;
        root.present()
            .map_err(|e| anyhow!("cannot write {}: {e}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_png(&root)?;
        root.present()
            .map_err(|e| anyhow!("cannot write {}: {e}", png.display()))?;
    }
    Ok(())
}

/// The two panels of the given disorders on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    ds: &[&DisorderReport],
    names: &[String],
    title: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(fail(title))?;
    let (upper, lower) = root.split_vertically(UPPER);
    let x_range = x_range(ds);
    w_panel::draw(&upper, ds, names, title, x_range.clone())?;
    slope_panel::draw(&lower, ds, names, title, x_range)
}

/// Writes `{stem}.svg` and `{stem}.png` for one disorder.
pub fn plot_disorder(d: &DisorderReport, stem: &Path) -> Result<()> {
    let title = match d.zeta {
        Some(_) => format!(
            "D = {}: ζ = {}",
            d.disorder,
            super::format::pm(d.zeta, d.zeta_err_quoted, 3)
        ),
        None => format!("D = {}", d.disorder),
    };
    write_both(
        stem,
        |root| draw(root, &[d], &[], &title),
        |root| draw(root, &[d], &[], &title),
    )
}

/// Writes `{stem}.svg` and `{stem}.png` with the local-roughness panels of one disorder
/// ([`dh_panel`]).
pub fn plot_local(d: &DisorderReport, stem: &Path) -> Result<()> {
    write_sized(
        stem,
        (1300, 560),
        |root| dh_panel::draw(root, d),
        |root| dh_panel::draw(root, d),
    )
}

/// Writes `{stem}.svg` and `{stem}.png` with the burst-size distributions of one disorder
/// ([`burst_panel`]); nothing when no sample records bursts.
pub fn plot_bursts(d: &DisorderReport, stem: &Path) -> Result<()> {
    if d.fracture.iter().all(|s| s.bursts_displacement.bursts == 0) {
        return Ok(());
    }
    write_sized(
        stem,
        (1300, 560),
        |root| burst_panel::draw(root, d),
        |root| burst_panel::draw(root, d),
    )
}

/// Writes `{stem}.svg` and `{stem}.png` with p(Δh(ℓ)) of one disorder's largest size
/// ([`pdh_panel`]); nothing without distributions.
pub fn plot_differences(d: &DisorderReport, stem: &Path) -> Result<()> {
    if d.difference_distributions.is_empty() {
        return Ok(());
    }
    write_sized(
        stem,
        (820, 560),
        |root| pdh_panel::draw(root, d),
        |root| pdh_panel::draw(root, d),
    )
}

/// Writes `{stem}.svg` and `{stem}.png` with every disorder.
pub fn plot_all(ds: &[DisorderReport], stem: &Path) -> Result<()> {
    let refs: Vec<&DisorderReport> = ds.iter().collect();
    let names: Vec<String> = ds.iter().map(|d| format!("D = {}", d.disorder)).collect();
    plot_series(&refs, &names, "W(L), all disorders", stem)
}

/// Writes `{stem}.svg` and `{stem}.png` with several series in one figure, `names[i]`
/// naming `ds[i]` in both panels' legends (a disorder, or one disorder's model variant).
pub fn plot_series(
    ds: &[&DisorderReport],
    names: &[String],
    title: &str,
    stem: &Path,
) -> Result<()> {
    write_both(
        stem,
        |root| draw(root, ds, names, title),
        |root| draw(root, ds, names, title),
    )
}

/// The L range of the figure: every size, with a margin.
fn x_range(ds: &[&DisorderReport]) -> std::ops::Range<f64> {
    let ls = ds.iter().flat_map(|d| d.sizes.iter().map(|r| r.l as f64));
    let (lo, hi) = ls.fold((f64::INFINITY, 0.0f64), |(a, b), l| (a.min(l), b.max(l)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (1.0, 2.0) };
    (lo / 1.2)..(hi * 1.2)
}

/// The sizes of all disorders, sorted and distinct (the L axis' ticks).
fn all_sizes(ds: &[&DisorderReport]) -> Vec<f64> {
    let mut ls: Vec<usize> = ds
        .iter()
        .flat_map(|d| d.sizes.iter().map(|r| r.l))
        .collect();
    ls.sort_unstable();
    ls.dedup();
    ls.into_iter().map(|l| l as f64).collect()
}

/// A vertical error bar from `y0` to `y1` at `x` with small caps (multiplicative width on
/// the log L axis).
fn error_bar(x: f64, y0: f64, y1: f64) -> [Vec<(f64, f64)>; 3] {
    let cap = 1.025;
    [
        vec![(x, y0), (x, y1)],
        vec![(x / cap, y0), (x * cap, y0)],
        vec![(x / cap, y1), (x * cap, y1)],
    ]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_one_two_five_or_finer() {
        assert_eq!(log_ticks(0.3, 3.0), [0.5, 1.0, 2.0]);
        let fine = log_ticks(0.35, 0.9);
        assert_eq!(fine.len(), 6);
        for (t, want) in fine.iter().zip([0.4, 0.5, 0.6, 0.7, 0.8, 0.9]) {
            assert!((t - want).abs() < 1e-12);
        }
        let bar = error_bar(10.0, 1.0, 2.0);
        assert_eq!(bar[0], [(10.0, 1.0), (10.0, 2.0)]);
    }
}
