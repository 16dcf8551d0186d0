//! The height differences behind p(Δh(ℓ)) (docs/model.md "Local roughness and fracture
//! statistics"): every δ = h(i+ℓ) − h(i) at one lag, for histograms and
//! collapses. [`LocalCurves::kurtosis`](crate::LocalCurves::kurtosis) already
//! gives the excess kurtosis of the same values; p(Δh) is the distribution of
//! δ / Δh(ℓ), with Δh(ℓ) the root mean square of the pooled δ (of the whole
//! ensemble when samples are pooled).

use crate::along::{Along, Boundary, check_traces, trace, trace_shape};
use crate::error::RoughnessError;
use crate::height_map::HeightMap;

/// Every height difference `h(i+ℓ) − h(i)` at lag `l` of the traces along
/// `along`, trace by trace in the order X traces (y = 0, 1, …) then Y traces
/// (x = 0, 1, …), `i` increasing within a trace. Open traces give the `n − ℓ`
/// pairs inside, periodic ones all `n` with `i + ℓ` taken mod `n`.
///
/// # Errors
/// [`RoughnessError::TraceTooShort`] as for the local measures, and
/// [`RoughnessError::InvalidLag`] unless `1 ≤ l ≤ ⌊n/2⌋` for every trace used.
pub fn height_differences(
    map: &HeightMap,
    along: Along,
    boundary: Boundary,
    l: usize,
) -> Result<Vec<f64>, RoughnessError> {
    check_traces(map, along)?;
    let mut out = Vec::new();
    for &axis in along.axes() {
        let (n, count) = trace_shape(map, axis);
        if l == 0 || l > n / 2 {
            return Err(RoughnessError::InvalidLag {
                l,
                along: axis.name(),
                len: n,
            });
        }
        for t in 0..count {
            let h = trace(map, axis, t);
            let pairs = if boundary == Boundary::Periodic {
                n
            } else {
                n - l
            };
            out.extend((0..pairs).map(|i| h[(i + l) % n] - h[i]));
        }
    }
    Ok(out)
}
