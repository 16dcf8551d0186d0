//! The roughness (trace width) of one height map: W_x, W_y and W.

use serde::{Deserialize, Serialize};

use crate::along::Boundary;
use crate::error::RoughnessError;
use crate::height_map::HeightMap;
use crate::trace::{detrended_variance_by, periodic_variance_by};

/// Widths of one crack surface.
///
/// * `w_x²` = mean over the `ly` X traces `h(·, y)` of their detrended
///   population variance (paper Eq. 25),
/// * `w_y²` = the same over the `lx` Y traces `h(x, ·)`,
/// * `w² = (w_x² + w_y²) / 2`.
///
/// The fields hold the square roots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Roughness {
    /// Width along x (from the X traces `h(·, y)`).
    pub w_x: f64,
    /// Width along y (from the Y traces `h(x, ·)`).
    pub w_y: f64,
    /// Combined width, `sqrt((w_x² + w_y²) / 2)`.
    pub w: f64,
}

impl Roughness {
    /// Computes the widths of a height map (open traces: least-squares line removed).
    pub fn of(map: &HeightMap) -> Roughness {
        Roughness::from_squares(w_x_squared(map), w_y_squared(map))
    }

    /// The widths with the traces detrended as `boundary` says: [`Roughness::of`] for
    /// [`Boundary::Open`]; for [`Boundary::Periodic`] (a crack surface of a lattice with
    /// periodic sides) each trace has only its mean removed (docs/model.md "Model variants").
    ///
    /// ```
    /// use roughness::{Boundary, HeightMap, Roughness};
    /// // a tilted plane h = x: open traces along x have no width, periodic ones do
    /// let map = HeightMap::from_fn(4, 4, |x, _| x as f64).unwrap();
    /// assert_eq!(Roughness::of_traces(&map, Boundary::Open).w_x, 0.0);
    /// assert_eq!(Roughness::of_traces(&map, Boundary::Periodic).w_x, 1.25f64.sqrt());
    /// ```
    pub fn of_traces(map: &HeightMap, boundary: Boundary) -> Roughness {
        match boundary {
            Boundary::Open => Roughness::of(map),
            Boundary::Periodic => {
                let (lx, ly) = (map.lx(), map.ly());
                let v = map.values();
                let wx2 = (0..ly)
                    .map(|y| periodic_variance_by(lx, |x| v[x * ly + y]))
                    .sum::<f64>()
                    / ly as f64;
                let wy2 = (0..lx)
                    .map(|x| {
                        let t = map.y_trace(x);
                        periodic_variance_by(t.len(), |y| t[y])
                    })
                    .sum::<f64>()
                    / lx as f64;
                Roughness::from_squares(wx2, wy2)
            }
        }
    }

    /// The widths as [`Roughness::of_traces`], refused where a direction's traces are too
    /// short to have a width: a trace of fewer than [`Boundary::min_width_points`] points
    /// (1 point; 2 points of an open trace) has width 0 whatever its heights, so W_x, W_y
    /// and W would be a zero that measures nothing. [`Roughness::of_traces`] returns that
    /// zero; use this function on maps from outside (files, measured profiles).
    ///
    /// ```
    /// use roughness::{Boundary, HeightMap, Roughness};
    /// let one = HeightMap::new(1, 1, vec![5.0]).unwrap();
    /// assert!(Roughness::try_of_traces(&one, Boundary::Open).is_err());
    /// let map = HeightMap::from_fn(3, 3, |x, _| (x % 2) as f64).unwrap();
    /// assert_eq!(
    ///     Roughness::try_of_traces(&map, Boundary::Open),
    ///     Ok(Roughness::of_traces(&map, Boundary::Open))
    /// );
    /// ```
    ///
    /// # Errors
    /// [`RoughnessError::DegenerateTraces`] naming the first direction (x, then y) whose
    /// traces are too short.
    pub fn try_of_traces(map: &HeightMap, boundary: Boundary) -> Result<Roughness, RoughnessError> {
        let needed = boundary.min_width_points();
        for (along, len) in [("x", map.lx()), ("y", map.ly())] {
            if len < needed {
                return Err(RoughnessError::DegenerateTraces {
                    along,
                    len,
                    boundary: boundary.name(),
                    needed,
                });
            }
        }
        Ok(Roughness::of_traces(map, boundary))
    }

    /// Builds the widths from the squared directional widths `W_x²`, `W_y²`.
    pub fn from_squares(w_x2: f64, w_y2: f64) -> Roughness {
        Roughness {
            w_x: w_x2.sqrt(),
            w_y: w_y2.sqrt(),
            w: (0.5 * (w_x2 + w_y2)).sqrt(),
        }
    }

    /// `W_x²`.
    pub fn w_x_squared(&self) -> f64 {
        self.w_x * self.w_x
    }

    /// `W_y²`.
    pub fn w_y_squared(&self) -> f64 {
        self.w_y * self.w_y
    }

    /// `W² = (W_x² + W_y²) / 2`.
    pub fn w_squared(&self) -> f64 {
        0.5 * (self.w_x_squared() + self.w_y_squared())
    }
}

/// `W_x²`: mean over the X traces `h(·, y)` of their detrended population
/// variance (paper Eq. 25).
pub fn w_x_squared(map: &HeightMap) -> f64 {
    let (lx, ly) = (map.lx(), map.ly());
    let v = map.values();
    let total: f64 = (0..ly)
        .map(|y| detrended_variance_by(lx, |x| v[x * ly + y]))
        .sum();
    total / ly as f64
}

/// `W_y²`: mean over the Y traces `h(x, ·)` of their detrended population
/// variance.
pub fn w_y_squared(map: &HeightMap) -> f64 {
    let lx = map.lx();
    let total: f64 = (0..lx)
        .map(|x| {
            let t = map.y_trace(x);
            detrended_variance_by(t.len(), |y| t[y])
        })
        .sum();
    total / lx as f64
}
