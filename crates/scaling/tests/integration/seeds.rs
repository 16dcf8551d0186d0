//! The bootstrap's seeds are derived with the same SplitMix64 as the thresholds and campaign
//! seeds (`fracture::splitmix64`), of which `scaling` keeps its own copy.

use scaling::size_seed;

/// `size_seed` is SplitMix64 applied to the seed, the disorder's bits and L, with
/// `fracture::splitmix64`: the two copies agree, on ordinary and extreme inputs.
#[test]
fn size_seeds_are_fracture_splitmix64() {
    let mix = fracture::splitmix64;
    for seed in [0, 1, scaling::DEFAULT_SEED, u64::MAX] {
        for d in [1.0, 2.0, 4.0, -4.0, 0.5] {
            for l in [4usize, 10, 25, 32, 1000] {
                let expected = mix(mix(mix(seed) ^ f64::to_bits(d)) ^ l as u64);
                assert_eq!(
                    size_seed(seed, d, l),
                    expected,
                    "seed {seed}, D = {d}, L = {l}"
                );
            }
        }
    }
    // -0.0 counts as 0.0
    assert_eq!(
        size_seed(7, -0.0, 8),
        mix(mix(mix(7) ^ 0.0f64.to_bits()) ^ 8)
    );
}
