//! Synthetic samples with known widths.

use roughness::{Boundary, HeightMap, Roughness};
use scaling::{BreakStatistics, DisorderSamples, Sample, SampleFracture, SizeSamples, SizeWindow};

/// Spread of the samples' W² around their mean: the same set at every size, so `√⟨W²⟩`
/// follows the amplitude exactly.
pub const FACTORS: [f64; 5] = [0.8, 1.3, 0.9, 1.1, 0.9];

/// `W(L)` of the synthetic disorder.
pub fn amplitude(l: usize, zeta: f64) -> f64 {
    0.3 * (l as f64).powf(zeta)
}

/// Sample `i` of size `l`: W² = amplitude² · factor, W_x = W_y, a crack surface of integer
/// heights (for the local measures), fracture statistics for even indices only.
pub fn sample(l: usize, i: usize, zeta: f64) -> Sample {
    let w = amplitude(l, zeta) * FACTORS[i % FACTORS.len()].sqrt();
    let heights =
        HeightMap::from_fn(l, l, |x, y| ((3 * x + 5 * y + 7 * i) % (2 + i % 3)) as f64).unwrap();
    let statistics = i.is_multiple_of(2).then(|| BreakStatistics {
        peak_step: 2,
        bursts_displacement: vec![1, 2, 3, 1],
        bursts_force: vec![1, 1],
        crack_plane: l / 2,
        damage_before_peak: vec![1; l],
        damage_whole_run: vec![2; l],
    });
    Sample {
        index: i,
        seed: 1000 + i as u64,
        widths: Roughness { w_x: w, w_y: w, w },
        heights,
        fracture: SampleFracture {
            peak_force: 1.0 + i as f64,
            broken: 10 * l,
            statistics,
        },
        wall_time_s: 2.0,
        cpu_time_s: 1.5,
    }
}

/// `n` samples at each of `sizes`, in the order given, indices listed in reverse (the
/// pictures must still be the lowest indices).
pub fn disorder(
    d: f64,
    sizes: &[usize],
    n: usize,
    zeta: f64,
    window: SizeWindow,
) -> DisorderSamples {
    DisorderSamples {
        disorder: d,
        window,
        sizes: sizes
            .iter()
            .map(|&l| SizeSamples {
                l,
                planned: n + 1,
                boundary: Boundary::Open,
                samples: (0..n).rev().map(|i| sample(l, i, zeta)).collect(),
            })
            .collect(),
    }
}
