//! Figures of a finite-size analysis ([`scaling::Report`]) like the paper's Figs. 3–6, as SVG
//! text and PNG bytes in memory: per disorder, for all disorders, and for model variants side by
//! side; beside them the local-roughness, p(Δh) and burst-size figures of one disorder.
//!
//! Each figure has two panels: W against L on log-log axes (upper, `w_panel.rs`) and the local
//! slopes between successive sizes (lower, `slope_panel.rs`), on the same logarithmic L axis.
//! In the upper panel filled circles are the sizes in the headline fit, open circles the
//! others, with ±1 standard-error bars (delta method); the solid line is the headline fit over
//! its sizes; in the one-disorder figure the dotted green curve is the fit with a correction
//! to scaling and the dashed blue line has the paper's slope, drawn through our fitted line at
//! the geometric middle of the fitted sizes so the two slopes compare by eye. In the lower
//! panel each local slope sits at the geometric mean of its two sizes, with its bootstrap
//! error (the delta-method one when there is no bootstrap); horizontal lines mark our ζ, the
//! corrected ζ and the paper's. Text uses the bundled Ubuntu Light font that
//! [`crate::register_font`] registers with plotters' `ab_glyph` backend: no system fonts.
//!
//! Each function draws the same picture twice, with plotters' SVG backend into a string and
//! with its bitmap backend into an RGB buffer encoded by [`Image::to_png`]; the caller writes
//! the bytes where it wants them.

mod burst_panel;
mod dh_panel;
mod pdh_panel;
mod slope_panel;
mod w_panel;

use plotters::coord::Shift;
use plotters::prelude::*;
use scaling::DisorderReport;

use crate::{Image, RenderError};

/// What the figure functions return.
type Result<T> = std::result::Result<T, RenderError>;

/// One figure, drawn twice.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The SVG document.
    pub svg: String,
    /// The PNG file's bytes (8-bit RGB).
    pub png: Vec<u8>,
}

/// Figure size in pixels.
const SIZE: (u32, u32) = (820, 1000);
/// Height of the upper panel.
const UPPER: u32 = 620;

/// A drawing error as a [`RenderError::Draw`].
fn fail<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> RenderError + '_ {
    move |e| RenderError::Draw(format!("plot {what}: {e:?}"))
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

/// The figure at the default size, drawing each backend with `draw` and `draw_png`.
fn both(
    draw: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<Figure> {
    sized(SIZE, draw, draw_png)
}

/// [`both`] at another size.
fn sized(
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<Figure> {
    crate::register_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(fail("svg"))?;
    }
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_png(&root)?;
        root.present().map_err(fail("png"))?;
    }
    let png = Image {
        width: size.0,
        height: size.1,
        rgb,
    }
    .to_png()?;
    Ok(Figure { svg, png })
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

/// W(L) and the local slopes of one disorder, with its fits and the paper's slope.
pub fn disorder_figure(d: &DisorderReport) -> Result<Figure> {
    let title = match d.zeta {
        Some(_) => format!(
            "D = {}: ζ = {}",
            d.disorder,
            scaling::format::pm(d.zeta, d.zeta_err_quoted, 3)
        ),
        None => format!("D = {}", d.disorder),
    };
    both(
        |root| draw(root, &[d], &[], &title),
        |root| draw(root, &[d], &[], &title),
    )
}

/// The local-roughness panels of one disorder (`dh_panel.rs`).
pub fn local_figure(d: &DisorderReport) -> Result<Figure> {
    sized(
        (1300, 560),
        |root| dh_panel::draw(root, d),
        |root| dh_panel::draw(root, d),
    )
}

/// The burst-size distributions of one disorder (`burst_panel.rs`); `None` when no sample
/// records bursts.
pub fn bursts_figure(d: &DisorderReport) -> Result<Option<Figure>> {
    if d.fracture.iter().all(|s| s.bursts_displacement.bursts == 0) {
        return Ok(None);
    }
    sized(
        (1300, 560),
        |root| burst_panel::draw(root, d),
        |root| burst_panel::draw(root, d),
    )
    .map(Some)
}

/// p(Δh(ℓ)) of one disorder's largest size (`pdh_panel.rs`); `None` without distributions.
pub fn differences_figure(d: &DisorderReport) -> Result<Option<Figure>> {
    if d.difference_distributions.is_empty() {
        return Ok(None);
    }
    sized(
        (820, 560),
        |root| pdh_panel::draw(root, d),
        |root| pdh_panel::draw(root, d),
    )
    .map(Some)
}

/// W(L) and the local slopes of every disorder in one figure.
pub fn all_disorders_figure(ds: &[DisorderReport]) -> Result<Figure> {
    let refs: Vec<&DisorderReport> = ds.iter().collect();
    let names: Vec<String> = ds.iter().map(|d| format!("D = {}", d.disorder)).collect();
    series_figure(&refs, &names, "W(L), all disorders")
}

/// Several series in one figure, `names[i]` naming `ds[i]` in both panels' legends (a
/// disorder, or one disorder's model variant).
pub fn series_figure(ds: &[&DisorderReport], names: &[String], title: &str) -> Result<Figure> {
    both(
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
    use roughness::{Boundary, HeightMap, Roughness};
    use scaling::{
        DisorderSamples, Sample, SampleFracture, Settings, SizeSamples, SizeWindow, disorder_report,
    };

    /// Three samples at each of three sizes, W ∝ L^0.6, no burst statistics.
    fn disorder() -> DisorderReport {
        let sizes = [8, 10, 12]
            .iter()
            .map(|&l| SizeSamples {
                l,
                planned: 3,
                boundary: Boundary::Open,
                samples: (0..3)
                    .map(|i| {
                        let w = 0.3 * (l as f64).powf(0.6) * (0.9 + 0.1 * i as f64);
                        Sample {
                            index: i,
                            seed: i as u64,
                            widths: Roughness { w_x: w, w_y: w, w },
                            heights: HeightMap::from_fn(l, l, |x, y| ((x + 2 * y + i) % 3) as f64)
                                .unwrap(),
                            fracture: SampleFracture {
                                peak_force: 1.0,
                                broken: 10,
                                statistics: None,
                            },
                            wall_time_s: 1.0,
                            cpu_time_s: 1.0,
                        }
                    })
                    .collect(),
            })
            .collect();
        let input = DisorderSamples {
            disorder: 2.0,
            window: SizeWindow {
                min_l: 8,
                max_l: 12,
            },
            sizes,
        };
        let settings = Settings {
            resamples: 20,
            ..Settings::default()
        };
        disorder_report(&input, None, &settings).unwrap()
    }

    /// Width and height from a PNG's IHDR chunk.
    fn png_size(png: &[u8]) -> (u32, u32) {
        assert_eq!(&png[1..4], b"PNG");
        let be = |k: usize| u32::from_be_bytes(png[k..k + 4].try_into().unwrap());
        (be(16), be(20))
    }

    #[test]
    fn figures_are_svg_text_and_png_bytes_of_their_size() {
        let d = disorder();
        let f = disorder_figure(&d).unwrap();
        assert!(f.svg.starts_with("<svg") && f.svg.contains("D = 2: ζ = 0.600"));
        assert_eq!(png_size(&f.png), SIZE);
        let all = all_disorders_figure(std::slice::from_ref(&d)).unwrap();
        assert!(all.svg.contains("W(L), all disorders"));
        assert_eq!(png_size(&local_figure(&d).unwrap().png), (1300, 560));
        // No sample records bursts: no burst figure; the largest size has p(Δh).
        assert!(bursts_figure(&d).unwrap().is_none());
        let p = differences_figure(&d).unwrap().unwrap();
        assert_eq!(png_size(&p.png), (820, 560));
    }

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
