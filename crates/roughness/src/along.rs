//! Which traces of a height map a local measure uses, and how each is
//! detrended.
//!
//! docs/model.md "Crack surface and roughness": for each `y` the *X trace* is
//! `h(·, y)` (length `lx`), for each `x` the *Y trace* is `h(x, ·)` (length
//! `ly`). In the CSV layout (line `x` holds `h(x, 0 … ly−1)`) a Y trace is one
//! line and an X trace is one column, so a file of measured 1-D profiles, one
//! per line, is analysed [`Along::Y`].

use serde::{Deserialize, Serialize};

use crate::error::RoughnessError;
use crate::height_map::HeightMap;

/// The traces a local measure is taken over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Along {
    /// The X traces `h(·, y)`: one per `y`, each `lx` long (CSV columns).
    X,
    /// The Y traces `h(x, ·)`: one per `x`, each `ly` long (CSV lines).
    Y,
    /// Both sets together (the default).
    #[default]
    Both,
}

impl Along {
    /// The directions this choice takes traces along.
    pub fn axes(self) -> &'static [Along] {
        match self {
            Along::X => &[Along::X],
            Along::Y => &[Along::Y],
            Along::Both => &[Along::X, Along::Y],
        }
    }

    /// The name used in messages and JSON: `x`, `y` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Along::X => "x",
            Along::Y => "y",
            Along::Both => "both",
        }
    }
}

/// How a trace is detrended (docs/model.md "Local roughness and fracture statistics").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// Open sides: the least-squares line is removed; lags stay inside the trace.
    #[default]
    Open,
    /// Periodic sides: only the mean is removed; lags and windows wrap modulo `n`.
    Periodic,
}

impl Boundary {
    /// The name used in messages and JSON: `open` or `periodic`.
    pub fn name(self) -> &'static str {
        match self {
            Boundary::Open => "open",
            Boundary::Periodic => "periodic",
        }
    }

    /// The fewest points of a trace whose width is not zero by construction: 3 for open
    /// traces (the least-squares line passes through any two points), 2 for periodic ones
    /// (only the mean is removed). Shorter traces make the width of
    /// [`Roughness::try_of_traces`](crate::Roughness::try_of_traces) refused.
    pub fn min_width_points(self) -> usize {
        match self {
            Boundary::Open => 3,
            Boundary::Periodic => 2,
        }
    }
}

/// The fewest points a trace of a local measure may have: Δh then has lags
/// 1 and 2, w(ℓ) windows of 3 and 4 points, S(k) modes m = 1, 2.
pub const MIN_TRACE_POINTS: usize = 4;

/// Length and number of the traces along one direction (`Along::X` or `Along::Y`).
pub(crate) fn trace_shape(map: &HeightMap, axis: Along) -> (usize, usize) {
    match axis {
        Along::X => (map.lx(), map.ly()),
        _ => (map.ly(), map.lx()),
    }
}

/// Checks that every direction used has traces of at least [`MIN_TRACE_POINTS`].
///
/// # Errors
/// [`RoughnessError::TraceTooShort`].
pub fn check_traces(map: &HeightMap, along: Along) -> Result<(), RoughnessError> {
    for &axis in along.axes() {
        let (len, _) = trace_shape(map, axis);
        if len < MIN_TRACE_POINTS {
            return Err(RoughnessError::TraceTooShort {
                along: axis.name(),
                len,
                needed: MIN_TRACE_POINTS,
            });
        }
    }
    Ok(())
}

/// Trace `index` along `axis` (`Along::X`: `h(·, index)`; `Along::Y`: `h(index, ·)`).
pub(crate) fn trace(map: &HeightMap, axis: Along, index: usize) -> Vec<f64> {
    match axis {
        Along::X => map.x_trace(index).collect(),
        _ => map.y_trace(index).to_vec(),
    }
}
