//! The local measures as curves: Δh(ℓ), w(ℓ), the kurtosis of p(Δh(ℓ)) against the
//! lag, S(k) against the wavenumber.
//!
//! The vocabulary shared by the ensemble that computes them (`local.rs`) and the
//! fit of ζ on them (`local_fit.rs`), in a file of its own so that both depend on it
//! and neither on the other.

use serde::{Deserialize, Serialize};

/// A measure against the lag ℓ: `value[i]` at `l[i]`, ℓ increasing.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Lags ℓ (window lengths for w).
    pub l: Vec<f64>,
    /// The measure at each lag.
    pub value: Vec<f64>,
}

/// The power spectrum: `value[i] = S(k[i])`, k increasing.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SpectrumCurve {
    /// Wavenumbers k = 2πm/n.
    pub k: Vec<f64>,
    /// S(k).
    pub value: Vec<f64>,
}

/// All local measures of an ensemble.
///
/// # How the means are pooled
///
/// Every measure is a mean over *all* pairs, windows or traces that have the
/// lag ℓ (wavenumber k), pooled over traces and samples: the sums and counts
/// of the traces are added, and the square root is taken only at the end
/// ([`LocalEnsemble::curves`](crate::LocalEnsemble::curves)). For traces of one length this equals the
/// mean over traces of each trace's own mean; for traces of different lengths
/// (a rectangular map along both directions) each pair/window/trace counts once.
///
/// * Δh: lags ℓ = 1 … ⌊n/2⌋ of the heights as given (a difference does not see
///   the mean; docs/model.md writes Δh with `h`, not `h̃`); open traces use the `n − ℓ`
///   pairs inside the trace, periodic ones all `n` pairs with `i + ℓ` mod `n`.
///   The second and fourth moments about zero are kept for the kurtosis.
/// * w: windows of ℓ = 3 … n consecutive points; open traces: the `n − ℓ + 1`
///   windows inside, each with its own least-squares line removed; periodic
///   traces: the `n` wrapped windows (one for ℓ = n), each with its mean
///   removed (the periodic rule of docs/model.md applied per window, so w(n) = W).
/// * S: `|Σ_j h̃(j) e^(−2πi jm/n)|² / n` of the detrended trace, m = 1 … ⌊n/2⌋,
///   keyed by the reduced fraction m/n so traces of different lengths meet at
///   equal k.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LocalCurves {
    /// Δh(ℓ) = √⟨(h(i+ℓ) − h(i))²⟩, ℓ = 1 … ⌊n/2⌋.
    pub dh: Curve,
    /// w(ℓ) = √⟨variance of a detrended window of ℓ points⟩, ℓ = 3 … n.
    pub w_local: Curve,
    /// Excess kurtosis of p(Δh(ℓ)), `⟨δ⁴⟩/⟨δ²⟩² − 3` with δ = h(i+ℓ) − h(i)
    /// (moments about zero, as Δh itself); lags where Δh = 0 are left out.
    pub kurtosis: Curve,
    /// S(k) = ⟨|Σ_j h̃(j) e^(−2πi jm/n)|²⟩ / n.
    pub spectrum: SpectrumCurve,
}
