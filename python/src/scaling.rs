//! The finite-size analysis of the `scaling` crate on arrays of widths.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use scaling::{
    Settings, SizeWindow, correction_report, local_slopes, robust_report, size_stats, std_dev,
    window_fits,
};
use serde::Serialize;

use crate::errors::guarded;

/// One size's `W(L)` with its errors.
#[derive(Serialize)]
struct SizeOut {
    #[serde(rename = "L")]
    l: usize,
    samples: usize,
    w: f64,
    w_err: Option<f64>,
    w_err_bootstrap: Option<f64>,
}

/// Everything the analysis gives.
#[derive(Serialize)]
struct Analysis {
    disorder: f64,
    window: SizeWindow,
    resamples: usize,
    seed: u64,
    sizes: Vec<SizeOut>,
    local_slopes: Vec<scaling::LocalSlope>,
    windows: Vec<scaling::WindowFit>,
    correction: scaling::CorrectionReport,
    robust: scaling::RobustReport,
}

/// `W(L)`, local slopes, ζ over windows, the correction-to-scaling fit and the median of W
/// beside `⟨W²⟩^½` (`scaling::robust_report`, over the headline fit's sizes) of the samples'
/// widths `widths` (pairs of L and the W of each sample at that L), as JSON; the headline
/// window is `min_l..=max_l`, the bootstrap `resamples` from `seed` (streams named by
/// `disorder` and L, as in `cargo xtask report`).
#[pyfunction]
pub fn scaling_json(
    widths: Vec<(usize, Vec<f64>)>,
    disorder: f64,
    min_l: usize,
    max_l: usize,
    resamples: usize,
    seed: u64,
    correction_min_l: usize,
) -> PyResult<String> {
    guarded(|| {
        if min_l > max_l {
            return Err(PyValueError::new_err(format!(
                "window {min_l}..{max_l}: the smallest size exceeds the largest"
            )));
        }
        if !disorder.is_finite() {
            return Err(PyValueError::new_err(format!(
                "disorder must be a finite number, not {disorder}"
            )));
        }
        let mut widths = widths;
        widths.sort_by_key(|(l, _)| *l);
        if let Some(pair) = widths.windows(2).find(|p| p[0].0 == p[1].0) {
            return Err(PyValueError::new_err(format!(
                "size L = {} given twice",
                pair[0].0
            )));
        }
        let settings = Settings {
            resamples,
            seed,
            correction_min_l,
        };
        let mut sizes = Vec::new();
        let mut rows = Vec::new();
        for (l, w) in &widths {
            if let Some(bad) = w.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
                return Err(PyValueError::new_err(format!(
                    "L = {l}: a width of {bad}; widths are finite and ≥ 0"
                )));
            }
            let w2: Vec<f64> = w.iter().map(|w| w * w).collect();
            let stats = size_stats(disorder, *l, &w2, &settings)
                .map_err(|e| PyValueError::new_err(format!("L = {l}: {e}")))?;
            rows.push(SizeOut {
                l: *l,
                samples: w.len(),
                w: stats.w,
                w_err: stats.w_err,
                w_err_bootstrap: stats.boot.as_deref().and_then(std_dev),
            });
            sizes.push(stats);
        }
        let window = SizeWindow { min_l, max_l };
        let windows = window_fits(&sizes, window);
        // the sizes of the headline fit (none when it could not be made), as the report's
        let fitted = windows
            .iter()
            .find(|w| w.headline)
            .map_or(Vec::new(), |w| w.sizes.clone());
        let analysis = Analysis {
            disorder,
            window,
            resamples,
            seed,
            local_slopes: local_slopes(&sizes),
            windows,
            correction: correction_report(&sizes, correction_min_l, max_l),
            robust: robust_report(disorder, &widths, &fitted, &settings),
            sizes: rows,
        };
        serde_json::to_string(&analysis).map_err(|e| PyValueError::new_err(e.to_string()))
    })
}
