//! Sums over traces behind Δh(ℓ), w(ℓ), p(Δh) and S(k): the formulas of docs/model.md
//! "Local roughness and fracture statistics", one trace at a time.
//!
//! How the sums are pooled and which lags, windows and modes each trace gives: stated
//! on [`crate::LocalCurves`], the curves they become.

use std::cmp::Ordering;
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::along::Boundary;
use crate::dft::dft_power;
use crate::trace::detrend;

/// How an open trace is detrended before its spectrum is taken.
///
/// The convention (docs/model.md "Local roughness and fracture statistics", amended
/// 2026-12-23) is [`SpectrumDetrend::EndPoints`]: the DFT treats a trace as one
/// period of a periodic signal, and the least-squares line leaves a jump between
/// the trace's two ends, whose k⁻² spectrum caps the fitted ζ near 0.63 whatever
/// the surface (the crate docs' bias table, from fractional Brownian profiles).
/// Removing the line through the end points leaves no jump. The least-squares
/// variant stays for comparison. Δh and w are not affected by this choice, and
/// periodic traces ignore it (only their mean is removed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumDetrend {
    /// The least-squares line is removed, as for Δh, w and W (the model document's S(k)
    /// before 2026-12-23): its periodic continuation jumps, which adds a k⁻²
    /// spectrum; for comparison.
    LeastSquares,
    /// The line through the first and last point is removed, so the trace's
    /// periodic continuation has no jump (the default, the convention).
    #[default]
    EndPoints,
}

/// A wavenumber `k = 2π p/q` held as the reduced fraction `p/q = m/n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Wavenumber {
    p: u64,
    q: u64,
}

impl Wavenumber {
    pub(crate) fn new(m: usize, n: usize) -> Wavenumber {
        let (mut a, mut b) = (m as u64, n as u64);
        while b != 0 {
            (a, b) = (b, a % b);
        }
        Wavenumber {
            p: m as u64 / a,
            q: n as u64 / a,
        }
    }

    /// `k = 2π m/n`.
    pub(crate) fn k(self) -> f64 {
        2.0 * std::f64::consts::PI * self.p as f64 / self.q as f64
    }
}

impl Ord for Wavenumber {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.p as u128 * other.q as u128).cmp(&(other.p as u128 * self.q as u128))
    }
}

impl PartialOrd for Wavenumber {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A sum and the number of terms in it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Tally {
    pub(crate) sum: f64,
    pub(crate) count: u64,
}

/// Sums of one group of traces.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct LocalSums {
    /// Σ (h(i+ℓ) − h(i))², index ℓ.
    pub(crate) dh2: Vec<Tally>,
    /// Σ (h(i+ℓ) − h(i))⁴, index ℓ (same counts as `dh2`).
    pub(crate) dh4: Vec<f64>,
    /// Σ of window variances, index ℓ.
    pub(crate) windows: Vec<Tally>,
    /// Σ |F_m|²/n per wavenumber.
    pub(crate) spectrum: BTreeMap<Wavenumber, Tally>,
    /// Number of traces added.
    pub(crate) traces: u64,
}

fn grow<T: Clone + Default>(v: &mut Vec<T>, len: usize) {
    if v.len() < len {
        v.resize(len, T::default());
    }
}

impl LocalSums {
    /// Adds one trace (at least 4 points; the caller checks).
    pub(crate) fn add_trace(&mut self, h: &[f64], boundary: Boundary, detrend_s: SpectrumDetrend) {
        self.traces += 1;
        self.add_differences(h, boundary);
        self.add_windows(h, boundary);
        self.add_spectrum(h, boundary, detrend_s);
    }

    /// Adds every sum of `other`.
    pub(crate) fn merge(&mut self, other: &LocalSums) {
        grow(&mut self.dh2, other.dh2.len());
        grow(&mut self.dh4, other.dh4.len());
        grow(&mut self.windows, other.windows.len());
        for (a, b) in self.dh2.iter_mut().zip(&other.dh2) {
            a.sum += b.sum;
            a.count += b.count;
        }
        for (a, b) in self.dh4.iter_mut().zip(&other.dh4) {
            *a += b;
        }
        for (a, b) in self.windows.iter_mut().zip(&other.windows) {
            a.sum += b.sum;
            a.count += b.count;
        }
        for (k, b) in &other.spectrum {
            let a = self.spectrum.entry(*k).or_default();
            a.sum += b.sum;
            a.count += b.count;
        }
        self.traces += other.traces;
    }

    fn add_differences(&mut self, h: &[f64], boundary: Boundary) {
        let n = h.len();
        grow(&mut self.dh2, n / 2 + 1);
        grow(&mut self.dh4, n / 2 + 1);
        for l in 1..=n / 2 {
            let (mut s2, mut s4) = (0.0, 0.0);
            let mut add = |d: f64| {
                let d2 = d * d;
                s2 += d2;
                s4 += d2 * d2;
            };
            for i in 0..n - l {
                add(h[i + l] - h[i]);
            }
            let mut count = n - l;
            if boundary == Boundary::Periodic {
                for i in n - l..n {
                    add(h[i + l - n] - h[i]);
                }
                count = n;
            }
            self.dh2[l].sum += s2;
            self.dh2[l].count += count as u64;
            self.dh4[l] += s4;
        }
    }

    fn add_windows(&mut self, h: &[f64], boundary: Boundary) {
        let n = h.len();
        grow(&mut self.windows, n + 1);
        match boundary {
            Boundary::Open => {
                // A window's detrended variance does not change when any line is
                // added to the trace, so the trace's own line is removed first:
                // smaller numbers in the running sums, less cancellation.
                let r = detrend(h);
                let sums = PrefixSums::new(&r);
                for l in 3..=n {
                    let lf = l as f64;
                    // Σ (x − x̄)² over x = 0 … l−1.
                    let sxx = lf * (lf * lf - 1.0) / 12.0;
                    let half = 0.5 * (lf - 1.0);
                    let mut rss_total = 0.0;
                    for a in 0..=n - l {
                        let (s, sx, ss) = sums.window(a, l);
                        let sxy = sx - half * s;
                        let rss = (ss - s * s / lf) - sxy * sxy / sxx;
                        rss_total += rss.max(0.0);
                    }
                    self.windows[l].sum += rss_total / lf;
                    self.windows[l].count += (n - l + 1) as u64;
                }
            }
            Boundary::Periodic => {
                let mean = h.iter().sum::<f64>() / n as f64;
                let mut r: Vec<f64> = h.iter().map(|v| v - mean).collect();
                r.extend_from_within(..n - 1);
                let sums = PrefixSums::new(&r);
                for l in 3..=n {
                    let positions = if l == n { 1 } else { n };
                    let lf = l as f64;
                    let mut rss_total = 0.0;
                    for a in 0..positions {
                        let (s, _, ss) = sums.window(a, l);
                        rss_total += (ss - s * s / lf).max(0.0);
                    }
                    self.windows[l].sum += rss_total / lf;
                    self.windows[l].count += positions as u64;
                }
            }
        }
    }

    fn add_spectrum(&mut self, h: &[f64], boundary: Boundary, detrend_s: SpectrumDetrend) {
        let n = h.len();
        let h_tilde: Vec<f64> = match (boundary, detrend_s) {
            (Boundary::Periodic, _) => {
                let mean = h.iter().sum::<f64>() / n as f64;
                h.iter().map(|v| v - mean).collect()
            }
            (Boundary::Open, SpectrumDetrend::LeastSquares) => detrend(h),
            (Boundary::Open, SpectrumDetrend::EndPoints) => {
                let slope = (h[n - 1] - h[0]) / (n - 1) as f64;
                h.iter()
                    .enumerate()
                    .map(|(i, v)| v - h[0] - slope * i as f64)
                    .collect()
            }
        };
        for (i, p) in dft_power(&h_tilde).into_iter().enumerate() {
            let t = self.spectrum.entry(Wavenumber::new(i + 1, n)).or_default();
            t.sum += p / n as f64;
            t.count += 1;
        }
    }
}

/// Compensated running sums of `r(i)`, `i r(i)` and `r(i)²` (each as a
/// leading part and its accumulated rounding error), so that any window's
/// sums come out to about the rounding of the window's own sums.
struct PrefixSums {
    hi: [Vec<f64>; 3],
    lo: [Vec<f64>; 3],
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

impl PrefixSums {
    fn new(r: &[f64]) -> PrefixSums {
        let mut hi: [Vec<f64>; 3] = Default::default();
        let mut lo: [Vec<f64>; 3] = Default::default();
        for k in 0..3 {
            let (mut h, mut l) = (0.0, 0.0);
            hi[k].reserve(r.len() + 1);
            lo[k].reserve(r.len() + 1);
            hi[k].push(h);
            lo[k].push(l);
            for (i, &v) in r.iter().enumerate() {
                let term = match k {
                    0 => v,
                    1 => i as f64 * v,
                    _ => v * v,
                };
                let (s, e) = two_sum(h, term);
                h = s;
                l += e;
                hi[k].push(h);
                lo[k].push(l);
            }
        }
        PrefixSums { hi, lo }
    }

    #[inline]
    fn range(&self, k: usize, a: usize, b: usize) -> f64 {
        (self.hi[k][b] - self.hi[k][a]) + (self.lo[k][b] - self.lo[k][a])
    }

    /// `(Σ r, Σ (i − a) r, Σ r²)` over the window `a … a + l − 1`, the
    /// abscissa local to the window: `Σ i r − a Σ r`.
    #[inline]
    fn window(&self, a: usize, l: usize) -> (f64, f64, f64) {
        let s = self.range(0, a, a + l);
        let six = self.range(1, a, a + l);
        (s, six - a as f64 * s, self.range(2, a, a + l))
    }
}
