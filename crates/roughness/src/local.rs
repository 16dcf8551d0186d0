//! Local roughness of height maps and profile sets, alone or over an
//! ensemble of samples: Δh(ℓ), w(ℓ), the kurtosis of p(Δh(ℓ)) and S(k)
//! (docs/model.md "Local roughness and fracture statistics").
//!
//! A [`LocalEnsemble`] collects the sums of `local_sums.rs` over every
//! trace of every sample pushed; [`LocalEnsemble::curves`] turns the pooled
//! sums into the measures (means of squares over all traces of all samples,
//! square-rooted at the end) and [`LocalEnsemble::zeta`] fits ζ with a
//! jackknife error (see `local_fit.rs`). The curves themselves, the vocabulary this
//! file and the fit share, are in `curves.rs`.
//!
//! Each sample's traces are kept in [`STRIPS_PER_SAMPLE`] contiguous strips
//! (strip `s` holds the X traces of the `s`-th band of `y` and the Y traces of
//! the `s`-th band of `x`), the units of the jackknife when there are fewer
//! than [`MIN_SAMPLES_TO_JACKKNIFE_SAMPLES`] samples; with more, whole samples
//! are the units.

use serde::{Deserialize, Serialize};

use crate::along::{Along, Boundary, check_traces, trace, trace_shape};
use crate::curves::LocalCurves;
use crate::error::RoughnessError;
use crate::height_map::HeightMap;
use crate::local_fit::{FitWindow, Measure, ZetaFit, fit_zeta};
use crate::local_sums::{LocalSums, SpectrumDetrend};

/// Strips per sample (contiguous bands of traces) for the jackknife error of
/// a single map or a few samples. Eight leave-one-out estimates give a usable
/// error (relative uncertainty of the error ≈ 1/√(2·7) ≈ 27 %) while each strip
/// of a 64-trace map still holds 8 traces.
pub const STRIPS_PER_SAMPLE: usize = 8;

/// From this many samples on, whole samples (independent) are the jackknife
/// units instead of strips (neighbouring strips of one map are correlated).
pub const MIN_SAMPLES_TO_JACKKNIFE_SAMPLES: usize = 8;

/// Which traces, and how they are detrended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LocalOptions {
    /// The traces used (default [`Along::Both`]).
    pub along: Along,
    /// Open (default) or periodic traces.
    pub boundary: Boundary,
    /// Detrending of open traces before S(k) (default: the line through the end points,
    /// the convention; see [`SpectrumDetrend`]).
    pub spectrum_detrend: SpectrumDetrend,
}

impl LocalOptions {
    /// Options for these traces, open boundaries, the spectrum of the convention.
    pub fn along(along: Along) -> LocalOptions {
        LocalOptions {
            along,
            ..LocalOptions::default()
        }
    }

    /// The same options with periodic traces.
    pub fn periodic(self) -> LocalOptions {
        LocalOptions {
            boundary: Boundary::Periodic,
            ..self
        }
    }
}

/// ζ from each local measure: the fit, or why there is none
/// ([`LocalEnsemble::zetas`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LocalZetas {
    /// From Δh(ℓ).
    pub dh: Result<ZetaFit, RoughnessError>,
    /// From w(ℓ).
    pub w_local: Result<ZetaFit, RoughnessError>,
    /// From S(k), ℓ = 2π/k.
    pub spectrum: Result<ZetaFit, RoughnessError>,
}

impl LocalZetas {
    /// The outcome for one measure.
    pub fn get(&self, measure: Measure) -> &Result<ZetaFit, RoughnessError> {
        match measure {
            Measure::Dh => &self.dh,
            Measure::WLocal => &self.w_local,
            Measure::Spectrum => &self.spectrum,
        }
    }
}

/// Local-roughness sums of one or more samples.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocalEnsemble {
    options: LocalOptions,
    /// Per sample, its strips.
    samples: Vec<Vec<LocalSums>>,
    shortest: Option<usize>,
}

impl LocalEnsemble {
    /// An empty ensemble.
    pub fn new(options: LocalOptions) -> LocalEnsemble {
        LocalEnsemble {
            options,
            ..LocalEnsemble::default()
        }
    }

    /// The local roughness of one map.
    ///
    /// # Errors
    /// As [`LocalEnsemble::push_map`].
    pub fn of(map: &HeightMap, options: LocalOptions) -> Result<LocalEnsemble, RoughnessError> {
        let mut e = LocalEnsemble::new(options);
        e.push_map(map)?;
        Ok(e)
    }

    /// The local roughness of a set of 1-D profiles of equal length, each one
    /// trace (they become the Y traces of a map with one row per profile).
    ///
    /// # Errors
    /// The errors of [`HeightMap::from_nested`] (ragged, empty, non-finite)
    /// and of [`LocalEnsemble::push_map`].
    pub fn of_profiles<R: AsRef<[f64]>>(
        profiles: &[R],
        boundary: Boundary,
    ) -> Result<LocalEnsemble, RoughnessError> {
        let options = LocalOptions {
            boundary,
            ..LocalOptions::along(Along::Y)
        };
        LocalEnsemble::of(&HeightMap::from_nested(profiles)?, options)
    }

    /// The options the ensemble was made with.
    pub fn options(&self) -> LocalOptions {
        self.options
    }

    /// Adds one sample: every trace of the map along the chosen directions.
    ///
    /// # Errors
    /// [`RoughnessError::TraceTooShort`] if a direction used has fewer than
    /// [`MIN_TRACE_POINTS`](crate::MIN_TRACE_POINTS) points (nothing is added).
    pub fn push_map(&mut self, map: &HeightMap) -> Result<(), RoughnessError> {
        let along = self.options.along;
        check_traces(map, along)?;
        let most = along
            .axes()
            .iter()
            .map(|&a| trace_shape(map, a).1)
            .max()
            .unwrap_or(1);
        let strips = STRIPS_PER_SAMPLE.min(most).max(1);
        let mut parts = vec![LocalSums::default(); strips];
        for &axis in along.axes() {
            let (len, count) = trace_shape(map, axis);
            for t in 0..count {
                let h = trace(map, axis, t);
                parts[t * strips / count].add_trace(
                    &h,
                    self.options.boundary,
                    self.options.spectrum_detrend,
                );
            }
            self.shortest = Some(self.shortest.map_or(len, |s| s.min(len)));
        }
        self.samples.push(parts);
        Ok(())
    }

    /// Number of samples pushed.
    pub fn samples(&self) -> usize {
        self.samples.len()
    }

    /// Number of traces over all samples.
    pub fn traces(&self) -> u64 {
        self.samples.iter().flatten().map(|p| p.traces).sum()
    }

    /// Length of the shortest trace used (`None` if empty); default fit
    /// windows follow it.
    pub fn shortest_trace(&self) -> Option<usize> {
        self.shortest
    }

    /// The pooled measures.
    ///
    /// # Errors
    /// [`RoughnessError::EmptyEnsemble`] if no sample was pushed.
    pub fn curves(&self) -> Result<LocalCurves, RoughnessError> {
        if self.samples.is_empty() {
            return Err(RoughnessError::EmptyEnsemble);
        }
        Ok(curves_of(&self.total()))
    }

    /// ζ from one measure over a window of ℓ (for the spectrum ℓ = 2π/k),
    /// with its jackknife error.
    ///
    /// # Errors
    /// [`RoughnessError::EmptyEnsemble`], and those of the fit
    /// ([`RoughnessError::InvalidWindow`], [`RoughnessError::TooFewLags`],
    /// [`RoughnessError::NonPositiveLocal`]).
    pub fn zeta(&self, measure: Measure, window: FitWindow) -> Result<ZetaFit, RoughnessError> {
        if self.samples.is_empty() {
            return Err(RoughnessError::EmptyEnsemble);
        }
        let units = self.jackknife_units();
        let leave_one_out: Vec<LocalCurves> = leave_one_out(&units).iter().map(curves_of).collect();
        fit_zeta(&curves_of(&self.total()), &leave_one_out, measure, window)
    }

    /// ζ over the documented default window of the measure
    /// ([`FitWindow::default_for`] of the shortest trace).
    ///
    /// # Errors
    /// As [`LocalEnsemble::zeta`].
    pub fn zeta_default(&self, measure: Measure) -> Result<ZetaFit, RoughnessError> {
        let n = self.shortest.ok_or(RoughnessError::EmptyEnsemble)?;
        self.zeta(measure, FitWindow::default_for(measure, n))
    }

    /// ζ from each of the three measures, each fitted over `window` (`None`: each
    /// measure's default window, as [`LocalEnsemble::zeta_default`]), or the reason it
    /// could not be.
    ///
    /// One measure that the traces are too short (or too flat) for does not take the others
    /// with it: traces of 8 points give ζ from Δh and w but have too few modes for a fit of
    /// S(k) (the default windows hold [`MIN_FIT_POINTS`](crate::MIN_FIT_POINTS) lags of
    /// every measure only from n = 12 on).
    pub fn zetas(&self, window: Option<FitWindow>) -> LocalZetas {
        let fit = |m: Measure| match window {
            Some(w) => self.zeta(m, w),
            None => self.zeta_default(m),
        };
        LocalZetas {
            dh: fit(Measure::Dh),
            w_local: fit(Measure::WLocal),
            spectrum: fit(Measure::Spectrum),
        }
    }

    fn total(&self) -> LocalSums {
        let mut total = LocalSums::default();
        for part in self.samples.iter().flatten() {
            total.merge(part);
        }
        total
    }

    /// Whole samples when there are enough of them, else every non-empty strip.
    fn jackknife_units(&self) -> Vec<LocalSums> {
        if self.samples.len() >= MIN_SAMPLES_TO_JACKKNIFE_SAMPLES {
            self.samples
                .iter()
                .map(|strips| {
                    let mut s = LocalSums::default();
                    for p in strips {
                        s.merge(p);
                    }
                    s
                })
                .collect()
        } else {
            self.samples
                .iter()
                .flatten()
                .filter(|p| p.traces > 0)
                .cloned()
                .collect()
        }
    }
}

/// For each unit, the sums of all the others (prefix + suffix, no subtraction).
fn leave_one_out(units: &[LocalSums]) -> Vec<LocalSums> {
    let g = units.len();
    if g < 2 {
        return Vec::new();
    }
    let mut suffix = vec![LocalSums::default(); g + 1];
    for u in (0..g).rev() {
        let mut s = suffix[u + 1].clone();
        s.merge(&units[u]);
        suffix[u] = s;
    }
    let mut prefix = LocalSums::default();
    let mut out = Vec::with_capacity(g);
    for u in 0..g {
        let mut s = prefix.clone();
        s.merge(&suffix[u + 1]);
        out.push(s);
        prefix.merge(&units[u]);
    }
    out
}

fn curves_of(s: &LocalSums) -> LocalCurves {
    let mut c = LocalCurves::default();
    for (l, t) in s.dh2.iter().enumerate() {
        if t.count == 0 {
            continue;
        }
        let mean2 = t.sum / t.count as f64;
        c.dh.l.push(l as f64);
        c.dh.value.push(mean2.sqrt());
        if t.sum > 0.0 {
            c.kurtosis.l.push(l as f64);
            c.kurtosis
                .value
                .push(t.count as f64 * s.dh4[l] / (t.sum * t.sum) - 3.0);
        }
    }
    for (l, t) in s.windows.iter().enumerate() {
        if t.count > 0 {
            c.w_local.l.push(l as f64);
            c.w_local.value.push((t.sum / t.count as f64).sqrt());
        }
    }
    for (k, t) in &s.spectrum {
        c.spectrum.k.push(k.k());
        c.spectrum.value.push(t.sum / t.count as f64);
    }
    c
}
