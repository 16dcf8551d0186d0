//! The report's local roughness per disorder and size: Δh(ℓ), the kurtosis of p(Δh(ℓ)),
//! S(k), and the local exponents ζ_loc beside the global ζ of W(L) (docs/model.md "Local roughness
//! and fracture statistics"; [`roughness::LocalEnsemble`]).
//!
//! Rules, fixed before any campaign data were read with them: every X and Y trace of every
//! sample's crack surface (open sides: least-squares line removed for Δh; for S(k) the line
//! through the trace's end points, the crate's default since the convention was amended on
//! 2026-12-23 — until then the least-squares line, which caps S's ζ near 0.63), pooled per size; ζ_loc by
//! the roughness crate's default windows for traces of L points
//! ([`roughness::FitWindow::default_for`]: Δh over 1 ≤ ℓ ≤ L/4, S over 2π/k from min(8, L/6)
//! to L/4), with the crate's delete-one jackknife error over samples. The disorder's ζ_loc is
//! that of its largest size with at least 8 samples. With L ≤ 24 these windows hold 3–6 lags:
//! the crate docs ("Biases") measure what such short windows do.

use std::fmt::Write as _;

use roughness::{
    Along, Boundary, HeightMap, LocalCurves, LocalEnsemble, LocalOptions, Measure, ZetaFit,
    height_differences,
};
use serde::Serialize;

/// Fewest samples for a size to give the disorder's ζ_loc.
pub const MIN_SAMPLES_FOR_ZETA: usize = 8;

/// The local roughness of one size.
#[derive(Debug, Clone, Serialize)]
pub struct SizeLocal {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Samples pooled.
    pub samples: usize,
    /// Δh, w, kurtosis and S curves.
    pub curves: LocalCurves,
    /// ζ_loc from Δh(ℓ) (`null` if the window is too small).
    pub zeta_dh: Option<ZetaFit>,
    /// ζ_loc from S(k).
    pub zeta_spectrum: Option<ZetaFit>,
}

impl SizeLocal {
    /// The local roughness of the crack surfaces `maps` of size `l`, traces detrended as
    /// `boundary` says (periodic for samples with periodic sides); `None` if they are too
    /// small for any local measure (L < 4).
    pub fn of(l: usize, maps: &[HeightMap], boundary: Boundary) -> Option<Self> {
        let options = LocalOptions {
            boundary,
            ..LocalOptions::along(Along::Both)
        };
        let mut ensemble = LocalEnsemble::new(options);
        for m in maps {
            ensemble.push_map(m).ok()?;
        }
        let curves = ensemble.curves().ok()?;
        Some(Self {
            l,
            samples: ensemble.samples(),
            curves,
            zeta_dh: ensemble.zeta_default(Measure::Dh).ok(),
            zeta_spectrum: ensemble.zeta_default(Measure::Spectrum).ok(),
        })
    }
}

/// The disorder's ζ_loc.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LocalHeadline {
    /// The size it comes from.
    #[serde(rename = "L")]
    pub l: usize,
    /// From Δh(ℓ).
    pub dh: Option<ZetaFit>,
    /// From S(k).
    pub spectrum: Option<ZetaFit>,
}

/// The disorder's ζ_loc from Δh and from S: those of the largest size with at least
/// [`MIN_SAMPLES_FOR_ZETA`] samples.
pub fn local_headline(sizes: &[SizeLocal]) -> Option<LocalHeadline> {
    sizes
        .iter()
        .rev()
        .find(|s| s.samples >= MIN_SAMPLES_FOR_ZETA)
        .map(|s| LocalHeadline {
            l: s.l,
            dh: s.zeta_dh,
            spectrum: s.zeta_spectrum,
        })
}

/// `0.52 ± 0.03 (1–4)`.
pub(crate) fn show(z: &Option<ZetaFit>) -> String {
    z.map_or("—".to_string(), |z| {
        let err = z.error.map_or(String::new(), |e| format!(" ± {e:.2}"));
        format!("{:.2}{err} ({}–{})", z.value, lag(z.l_min), lag(z.l_max))
    })
}

/// A lag as written: an integer as such, else one decimal.
fn lag(l: f64) -> String {
    if l.fract() == 0.0 {
        format!("{l}")
    } else {
        format!("{l:.1}")
    }
}

/// Value of a curve at lag `l` (exact match), if present.
fn at(curve: &roughness::Curve, l: f64) -> Option<f64> {
    curve.l.iter().position(|&x| x == l).map(|i| curve.value[i])
}

/// The Markdown table of one disorder: ζ_loc per size and the kurtosis of p(Δh(ℓ)).
pub(crate) fn markdown(sizes: &[SizeLocal]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| L | samples | ζ_loc Δh (window ℓ) | ζ_loc S (window 2π/k) | Δh(1) | kurtosis ℓ = 1 | kurtosis ℓ = L/4 |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for s in sizes {
        let quarter = (s.l / 4).max(1) as f64;
        let k = |l| at(&s.curves.kurtosis, l).map_or("—".to_string(), |v| format!("{v:.2}"));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} |",
            s.l,
            s.samples,
            show(&s.zeta_dh),
            show(&s.zeta_spectrum),
            at(&s.curves.dh, 1.0).map_or("—".to_string(), |v| format!("{v:.3}")),
            k(1.0),
            k(quarter),
        );
    }
    out
}

/// p(Δh(ℓ)) at one lag: the pooled height differences δ of every X and Y trace of every
/// sample in units of their root mean square Δh(ℓ). Crack heights are integers, so δ takes
/// integer values and u = δ/Δh the values k/Δh: each is one bin, of width 1/Δh, and the
/// density is `count / (N / Δh)`, to compare with the unit Gaussian.
#[derive(Debug, Clone, Serialize)]
pub struct DifferenceDistribution {
    /// The lag ℓ.
    pub l: usize,
    /// Δh(ℓ), the root mean square of the δ.
    pub dh: f64,
    /// Differences pooled.
    pub count: usize,
    /// `(u, density)` for every value of δ met, in increasing u.
    pub density: Vec<(f64, f64)>,
}

/// p(Δh(ℓ)) of the maps of one size at ℓ = 1, 2, 4 and L/4 (those with ℓ ≤ L/2), lags
/// wrapping around for periodic traces.
pub fn difference_distributions(
    l: usize,
    maps: &[HeightMap],
    boundary: Boundary,
) -> Vec<DifferenceDistribution> {
    let mut lags = vec![1, 2, 4, l / 4];
    lags.retain(|&x| x >= 1 && x <= l / 2);
    lags.sort_unstable();
    lags.dedup();
    lags.into_iter()
        .filter_map(|lag| {
            let mut deltas = Vec::new();
            for m in maps {
                deltas.extend(height_differences(m, Along::Both, boundary, lag).ok()?);
            }
            let n = deltas.len();
            let dh = (deltas.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt();
            if n == 0 || dh == 0.0 {
                return None;
            }
            let mut counts: std::collections::BTreeMap<i64, usize> = Default::default();
            for d in &deltas {
                *counts.entry(d.round() as i64).or_default() += 1;
            }
            let density = counts
                .into_iter()
                .map(|(k, c)| (k as f64 / dh, c as f64 * dh / n as f64))
                .collect();
            Some(DifferenceDistribution {
                l: lag,
                dh,
                count: n,
                density,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tilted_plane_has_differences_linear_in_the_lag() {
        // h = x + 2y on L = 8: Δh(ℓ) pools as many X pairs (difference ℓ) as Y pairs (2ℓ):
        // √((ℓ² + 4ℓ²)/2) = ℓ √2.5, so ζ_loc(Δh) = 1 exactly.
        let maps: Vec<HeightMap> = (0..8)
            .map(|_| HeightMap::from_fn(8, 8, |x, y| (x + 2 * y) as f64).unwrap())
            .collect();
        let s = SizeLocal::of(8, &maps, Boundary::Open).unwrap();
        assert_eq!(s.samples, 8);
        assert!((at(&s.curves.dh, 3.0).unwrap() - 3.0 * 2.5f64.sqrt()).abs() < 1e-12);
        let z = s.zeta_dh.unwrap();
        assert!((z.value - 1.0).abs() < 1e-12);
        let h = local_headline(&[s]).unwrap();
        assert_eq!(h.l, 8);
        assert!(h.dh.is_some());
    }

    #[test]
    fn difference_densities_integrate_to_one_in_units_of_dh() {
        // h = x mod 3 along X, constant along Y: δ at ℓ = 1 along X is +1 or −2.
        let maps = vec![HeightMap::from_fn(8, 8, |x, _| (x % 3) as f64).unwrap()];
        let p = difference_distributions(8, &maps, Boundary::Open);
        assert_eq!(p.iter().map(|d| d.l).collect::<Vec<_>>(), vec![1, 2, 4]);
        let d1 = &p[0];
        // X pairs: 7 per trace (δ = 1, 1, −2, 1, 1, −2, 1), Y pairs: 7 zeros per trace.
        assert_eq!(d1.count, 2 * 8 * 7);
        let ms = (8.0 * (5.0 * 1.0 + 2.0 * 4.0)) / d1.count as f64;
        assert!((d1.dh - ms.sqrt()).abs() < 1e-12);
        // Σ density · (1/Δh) = 1.
        let total: f64 = d1.density.iter().map(|(_, p)| p / d1.dh).sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert_eq!(d1.density.len(), 3); // δ = −2, 0, 1
    }

    #[test]
    fn too_few_samples_give_no_headline() {
        let maps = vec![HeightMap::from_fn(8, 8, |x, y| ((x * y) % 3) as f64).unwrap()];
        let s = SizeLocal::of(8, &maps, Boundary::Open).unwrap();
        assert!(local_headline(&[s]).is_none());
        assert!(
            SizeLocal::of(
                3,
                &[HeightMap::from_fn(3, 3, |_, _| 0.0).unwrap()],
                Boundary::Open
            )
            .is_none()
        );
    }
}
