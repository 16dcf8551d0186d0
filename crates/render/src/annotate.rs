//! Text, axis ticks and the colour bar, drawn with plotters on the finished RGB image. The
//! font is the bundled Ubuntu Light (`epaint_default_fonts`): no system fonts are needed.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::RenderError;
use crate::colormap::viridis;

/// Registers the bundled font (Ubuntu Light) as plotters' "sans-serif" family, once per
/// process; later calls return the first call's outcome. The pictures and [`crate::figures`]
/// call it; call it before drawing text with plotters outside this crate, so that no system
/// font is needed.
///
/// # Errors
/// [`RenderError::Font`] when plotters rejects the font.
pub fn register_font() -> Result<(), RenderError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok { Ok(()) } else { Err(RenderError::Font) }
}

/// A label to write: text, pixel position of its anchor, size, and which point of the text
/// sits on the anchor.
pub struct Label {
    pub text: String,
    pub at: (f64, f64),
    pub size: f64,
    pub anchor: (HPos, VPos),
}

/// A vertical colour bar of viridis from `lo` (bottom) to `hi` (top), with tick labels at
/// `ticks` and a `title` above it.
pub struct ColourBar {
    pub rect: (i32, i32, i32, i32),
    pub lo: f64,
    pub hi: f64,
    pub ticks: Vec<f64>,
    pub title: String,
}

/// Draws `labels` and `bar` on `rgb` (`width × height`, 3 bytes a pixel).
pub fn annotate(
    rgb: &mut [u8],
    (width, height): (u32, u32),
    labels: &[Label],
    bar: &ColourBar,
) -> Result<(), RenderError> {
    register_font()?;
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    let draw_err = |e: DrawingAreaErrorKind<_>| RenderError::Draw(format!("{e:?}"));
    let (left, top, w, h) = bar.rect;
    for row in 0..h {
        let t = 1.0 - (row as f64 + 0.5) / h as f64;
        let c = viridis(t).map(|v| (v * 255.0).round() as u8);
        root.draw(&Rectangle::new(
            [(left, top + row), (left + w, top + row + 1)],
            RGBColor(c[0], c[1], c[2]).filled(),
        ))
        .map_err(draw_err)?;
    }
    root.draw(&Rectangle::new(
        [(left, top), (left + w, top + h)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    let span = (bar.hi - bar.lo).max(1e-12);
    let tick_size = (h as f64 / 22.0).clamp(11.0, 18.0);
    for &v in &bar.ticks {
        let y = top + ((1.0 - (v - bar.lo) / span) * h as f64).round() as i32;
        root.draw(&PathElement::new(
            vec![(left + w, y), (left + w + 5, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_err)?;
        let style = TextStyle::from(("sans-serif", tick_size).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        root.draw(&Text::new(tick_text(v), (left + w + 8, y), style))
            .map_err(draw_err)?;
    }
    let title = TextStyle::from(("sans-serif", tick_size * 1.15).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    root.draw(&Text::new(
        bar.title.clone(),
        (left + w / 2, top - 8),
        title,
    ))
    .map_err(draw_err)?;
    for l in labels {
        let style = TextStyle::from(("sans-serif", l.size).into_font())
            .color(&BLACK)
            .pos(Pos::new(l.anchor.0, l.anchor.1));
        root.draw(&Text::new(
            l.text.clone(),
            (l.at.0.round() as i32, l.at.1.round() as i32),
            style,
        ))
        .map_err(draw_err)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// A tick value as text: integers without a decimal point.
pub fn tick_text(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v:.1}")
    }
}

/// Evenly spaced round values covering `[lo, hi]`, all inside it: the finest step of
/// 1, 2 or 5 × 10^k that gives at most `count + 1` intervals over the span.
pub fn nice_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let limit = (count + 1) as f64;
    let mut k = (span / limit).log10().floor() as i32 - 1;
    let step = loop {
        let mag = 10f64.powi(k);
        if let Some(s) = [1.0, 2.0, 5.0]
            .iter()
            .map(|m| m * mag)
            .find(|&s| span / s <= limit)
        {
            break s;
        }
        k += 1;
    };
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(nice_ticks(0.0, 15.0, 5), vec![0.0, 5.0, 10.0, 15.0]);
        assert_eq!(nice_ticks(0.0, 7.0, 5), vec![0.0, 2.0, 4.0, 6.0]);
        let fine: Vec<f64> = nice_ticks(3.0, 4.0, 5)
            .iter()
            .map(|v| (v * 1e9).round() / 1e9)
            .collect();
        assert_eq!(fine, vec![3.0, 3.2, 3.4, 3.6, 3.8, 4.0]);
        assert_eq!(
            nice_ticks(1.0, 1200.0, 5),
            vec![200.0, 400.0, 600.0, 800.0, 1000.0, 1200.0]
        );
        assert_eq!(tick_text(4.0), "4");
        assert_eq!(tick_text(3.2), "3.2");
    }
}
