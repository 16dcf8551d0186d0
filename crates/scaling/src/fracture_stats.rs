//! The report's fracture statistics per disorder and size: peak force, burst-size
//! distributions and damage profiles (docs/model.md "Local roughness and fracture statistics"), from
//! each sample's [`SampleFracture`] (the numbers of `fracture::FractureStatistics`).
//!
//! Rules, fixed before any campaign data were read with them:
//! - **Peak force**: mean, standard deviation and standard error over every sample (all sample
//!   files have it).
//! - **Bursts**: sizes pooled over the samples of a size that record statistics (files written
//!   before 2026-12-20 do not: they are counted as missing, never as zero). Logarithmic bins
//!   `[2^k, 2^(k+1))`; the density is `count / (bursts · width)` with width the number of
//!   integers in the bin. τ of `P(s) ~ s^−τ`: unweighted least squares of ln density against
//!   ln of the bin's geometric centre `√(lo·(hi−1))`, over the bins from `s ≥ 2` (the single
//!   breaks of the first bin are lattice-scale) up to the last bin holding at least
//!   [`MIN_BIN_COUNT`] bursts, when that leaves at least three bins; error: the standard error
//!   of the slope from the residuals (n − 2 degrees of freedom).
//! - **Damage profile**: broken beams per plane at offset `z − c` from each sample's crack
//!   plane `c`, divided by L² (beams per node of the plane), averaged over the samples in
//!   whose lattice that offset exists.

use serde::Serialize;

use std::fmt::Write as _;

use roughness::{SizePoint, fit_power_law_unweighted};

use crate::input::{BreakStatistics, SampleFracture};

/// Fewest bursts a bin must hold to end the τ window.
pub const MIN_BIN_COUNT: usize = 10;

/// One logarithmic bin of a burst-size distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurstBin {
    /// Smallest size in the bin.
    pub s_min: usize,
    /// Largest size in the bin.
    pub s_max: usize,
    /// Bursts in the bin.
    pub count: usize,
    /// `count / (bursts · (s_max − s_min + 1))`.
    pub density: f64,
}

/// A fitted exponent with its window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Exponent {
    /// The exponent.
    pub value: f64,
    /// Standard error of the slope from the residuals.
    pub error: f64,
    /// Smallest burst size in the window.
    pub s_min: usize,
    /// Largest burst size in the window.
    pub s_max: usize,
}

/// The burst-size distribution of one size under one kind of control.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurstDistribution {
    /// Bursts pooled.
    pub bursts: usize,
    /// Largest burst.
    pub largest: usize,
    /// Logarithmic bins.
    pub bins: Vec<BurstBin>,
    /// τ of `P(s) ~ s^−τ`, when the window rule allows a fit.
    pub tau: Option<Exponent>,
}

impl BurstDistribution {
    /// The distribution of all bursts of `samples` (each a list of burst sizes).
    pub fn of<'a>(samples: impl IntoIterator<Item = &'a [usize]>) -> Self {
        let mut counts: Vec<usize> = Vec::new();
        let (mut bursts, mut largest) = (0, 0);
        for sizes in samples {
            for &s in sizes.iter().filter(|&&s| s > 0) {
                let bin = s.ilog2() as usize;
                if counts.len() <= bin {
                    counts.resize(bin + 1, 0);
                }
                counts[bin] += 1;
                bursts += 1;
                largest = largest.max(s);
            }
        }
        let bins: Vec<BurstBin> = counts
            .iter()
            .enumerate()
            .map(|(k, &count)| {
                let (lo, hi) = (1usize << k, (1usize << (k + 1)) - 1);
                BurstBin {
                    s_min: lo,
                    s_max: hi,
                    count,
                    density: count as f64 / (bursts as f64 * (hi - lo + 1) as f64),
                }
            })
            .collect();
        let tau = fit_tau(&bins);
        Self {
            bursts,
            largest,
            bins,
            tau,
        }
    }
}

/// τ over the window of the module rule.
fn fit_tau(bins: &[BurstBin]) -> Option<Exponent> {
    let last = bins.iter().rposition(|b| b.count >= MIN_BIN_COUNT)?;
    let window: Vec<&BurstBin> = bins[..=last]
        .iter()
        .filter(|b| b.s_min >= 2 && b.count > 0)
        .collect();
    if window.len() < 3 {
        return None;
    }
    // ln P against ln s: the roughness crate's unweighted power-law fit (slope −τ, its
    // standard error from the residuals).
    let points: Vec<SizePoint> = window
        .iter()
        .map(|b| SizePoint {
            l: ((b.s_min * b.s_max) as f64).sqrt(),
            w: b.density,
            w_err: None,
        })
        .collect();
    let fit = fit_power_law_unweighted(&points, ..).ok()?;
    Some(Exponent {
        value: -fit.zeta,
        error: fit.zeta_err?,
        s_min: window[0].s_min,
        s_max: window[window.len() - 1].s_max,
    })
}

/// Mean broken beams per node of a plane, by offset from the crack plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamagePoint {
    /// `z − c`.
    pub offset: i64,
    /// Before the break of peak force.
    pub before_peak: f64,
    /// Over the whole run.
    pub whole_run: f64,
    /// Samples whose lattice has this offset.
    pub samples: usize,
}

/// The damage profile of one size (module rule).
pub fn damage_profile(l: usize, stats: &[&BreakStatistics]) -> Vec<DamagePoint> {
    if stats.is_empty() || l == 0 {
        return Vec::new();
    }
    let span = l as i64 - 1;
    let area = (l * l) as f64;
    (-span..=span)
        .filter_map(|offset| {
            let (mut before, mut whole, mut n) = (0.0, 0.0, 0usize);
            for s in stats {
                let z = s.crack_plane as i64 + offset;
                if (0..l as i64).contains(&z) {
                    before += s.damage_before_peak[z as usize] as f64 / area;
                    whole += s.damage_whole_run[z as usize] as f64 / area;
                    n += 1;
                }
            }
            (n > 0).then(|| DamagePoint {
                offset,
                before_peak: before / n as f64,
                whole_run: whole / n as f64,
                samples: n,
            })
        })
        .collect()
}

/// Mean, standard deviation (divisor n − 1) and standard error; `None` for the spreads with
/// one value.
pub fn mean_spread(values: &[f64]) -> (f64, Option<f64>, Option<f64>) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, None, None);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, Some(var.sqrt()), Some((var / n).sqrt()))
}

/// The fracture statistics of one size.
#[derive(Debug, Clone, Serialize)]
pub struct SizeFracture {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Samples of this size.
    pub samples: usize,
    /// Of which record fracture statistics (the others are missing, not zero).
    pub with_statistics: usize,
    /// Mean peak force over all samples.
    pub peak_force_mean: f64,
    /// Its sample standard deviation (`null` with one sample).
    pub peak_force_sd: Option<f64>,
    /// Its standard error.
    pub peak_force_se: Option<f64>,
    /// Mean fraction of the breaks that came before the peak (samples with statistics).
    pub pre_peak_fraction: Option<f64>,
    /// Bursts under displacement control (whole run).
    pub bursts_displacement: BurstDistribution,
    /// Bursts under force control (before the peak).
    pub bursts_force: BurstDistribution,
    /// Damage per plane around the crack.
    pub damage: Vec<DamagePoint>,
}

impl SizeFracture {
    /// The statistics of the samples of size `l`.
    pub fn of(l: usize, samples: &[&SampleFracture]) -> Self {
        let forces: Vec<f64> = samples.iter().map(|s| s.peak_force).collect();
        let (peak_force_mean, peak_force_sd, peak_force_se) = mean_spread(&forces);
        let with: Vec<(&SampleFracture, &BreakStatistics)> = samples
            .iter()
            .filter_map(|s| s.statistics.as_ref().map(|f| (*s, f)))
            .collect();
        let stats: Vec<&BreakStatistics> = with.iter().map(|w| w.1).collect();
        let pre_peak_fraction = (!with.is_empty()).then(|| {
            with.iter()
                .map(|(s, f)| (f.peak_step - 1) as f64 / s.broken as f64)
                .sum::<f64>()
                / with.len() as f64
        });
        Self {
            l,
            samples: samples.len(),
            with_statistics: stats.len(),
            peak_force_mean,
            peak_force_sd,
            peak_force_se,
            pre_peak_fraction,
            bursts_displacement: BurstDistribution::of(
                stats.iter().map(|f| &f.bursts_displacement[..]),
            ),
            bursts_force: BurstDistribution::of(stats.iter().map(|f| &f.bursts_force[..])),
            damage: damage_profile(l, &stats),
        }
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.digits$}"))
}

fn tau(e: &Option<Exponent>) -> String {
    e.map_or("—".to_string(), |t| {
        format!("{:.2} ± {:.2} ({}–{})", t.value, t.error, t.s_min, t.s_max)
    })
}

/// The Markdown section of one disorder (tables of peak force, bursts and damage).
pub(crate) fn markdown(sizes: &[SizeFracture]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| L | samples | with statistics | peak force (mean ± sd) | breaks before the peak | \
         bursts (displacement) | largest | τ displacement (window) | bursts (force) | τ force (window) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for s in sizes {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.4} ± {} | {} | {} | {} | {} | {} | {} |",
            s.l,
            s.samples,
            s.with_statistics,
            s.peak_force_mean,
            opt(s.peak_force_sd, 4),
            s.pre_peak_fraction
                .map_or("—".to_string(), |f| format!("{:.0} %", 100.0 * f)),
            s.bursts_displacement.bursts,
            s.bursts_displacement.largest,
            tau(&s.bursts_displacement.tau),
            s.bursts_force.bursts,
            tau(&s.bursts_force.tau),
        );
    }
    let with: Vec<&SizeFracture> = sizes.iter().filter(|s| !s.damage.is_empty()).collect();
    if !with.is_empty() {
        let _ = writeln!(
            out,
            "\nDamage profile: broken beams per node of the plane at offset z − c from the \
             crack plane (whole run / before the peak), mean over the samples with statistics.\n"
        );
        let _ = write!(out, "| z − c |");
        for s in &with {
            let _ = write!(out, " L = {} |", s.l);
        }
        let _ = writeln!(out);
        let _ = writeln!(out, "|---|{}", "---|".repeat(with.len()));
        for offset in -3..=3 {
            let _ = write!(out, "| {offset:+} |");
            for s in &with {
                match s.damage.iter().find(|d| d.offset == offset) {
                    Some(d) => {
                        let _ = write!(out, " {:.3} / {:.3} |", d.whole_run, d.before_peak);
                    }
                    None => out.push_str(" — |"),
                }
            }
            let _ = writeln!(out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_powers_of_two_and_densities_normalise() {
        // Sizes 1, 2, 3, 4, 7, 8: bins [1], [2, 3], [4, 7], [8, 15].
        let d = BurstDistribution::of([&[1usize, 2, 3][..], &[4, 7, 8][..]]);
        let counts: Vec<_> = d.bins.iter().map(|b| (b.s_min, b.s_max, b.count)).collect();
        assert_eq!(counts, vec![(1, 1, 1), (2, 3, 2), (4, 7, 2), (8, 15, 1)]);
        assert_eq!((d.bursts, d.largest), (6, 8));
        // Σ density · width = 1.
        let total: f64 = d
            .bins
            .iter()
            .map(|b| b.density * (b.s_max - b.s_min + 1) as f64)
            .sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert!(d.tau.is_none()); // no bin holds 10 bursts
    }

    #[test]
    fn tau_of_an_exact_power_law() {
        // Bin k (sizes 2^k … 2^(k+1) − 1, width w = 2^k, geometric centre c) gets
        // round(C · w · c^−2) bursts, so that density = count / (bursts · w) ∝ c^−2: τ = 2 up
        // to the rounding of the counts (relative 1e-4 at most here).
        let mut sizes = Vec::new();
        for k in 0..8u32 {
            let (w, lo, hi) = (1usize << k, 1usize << k, (2usize << k) - 1);
            let c2 = (lo * hi) as f64;
            let count = (1e6 * w as f64 / c2).round() as usize;
            sizes.extend(std::iter::repeat_n(lo, count));
        }
        let d = BurstDistribution::of([&sizes[..]]);
        let tau = d.tau.unwrap();
        assert_eq!((tau.s_min, tau.s_max), (2, 255));
        assert!((tau.value - 2.0).abs() < 1e-3, "τ = {}", tau.value);
        assert!(tau.error < 1e-3);
        // Dropping the last bins below MIN_BIN_COUNT shortens the window.
        let few: Vec<usize> = sizes
            .iter()
            .copied()
            .filter(|&s| s < 64)
            .chain([64; 3])
            .collect();
        assert_eq!(BurstDistribution::of([&few[..]]).tau.unwrap().s_max, 63);
    }

    #[test]
    fn damage_is_aligned_on_the_crack_plane() {
        let a = BreakStatistics {
            peak_step: 1,
            crack_plane: 1,
            damage_before_peak: vec![0, 4, 0],
            damage_whole_run: vec![1, 8, 0],
            ..BreakStatistics::default()
        };
        let b = BreakStatistics {
            crack_plane: 2,
            damage_before_peak: vec![0, 0, 2],
            damage_whole_run: vec![0, 0, 6],
            ..a.clone()
        };
        let p = damage_profile(3, &[&a, &b]);
        let at = |o: i64| p.iter().find(|q| q.offset == o).unwrap();
        // Offset 0: a's plane 1 (8 beams), b's plane 2 (6 beams), per 9 nodes.
        assert_eq!(at(0).samples, 2);
        assert!((at(0).whole_run - 7.0 / 9.0).abs() < 1e-12);
        assert!((at(0).before_peak - 3.0 / 9.0).abs() < 1e-12);
        // Offset −2 exists only in b (plane 0).
        assert_eq!(at(-2).samples, 1);
        // Offset +1 exists only in a (plane 2).
        assert_eq!((at(1).samples, at(1).whole_run), (1, 0.0));
        assert_eq!(p.len(), 4); // offsets −2 … +1
    }

    #[test]
    fn spreads_need_two_values() {
        assert_eq!(mean_spread(&[2.0]), (2.0, None, None));
        let (m, sd, se) = mean_spread(&[1.0, 3.0]);
        assert_eq!(m, 2.0);
        assert!((sd.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((se.unwrap() - 1.0).abs() < 1e-12);
    }
}
