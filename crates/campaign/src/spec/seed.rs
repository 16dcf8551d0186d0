//! The seed of every sample, from the campaign's base seed and the sample's (D, L, index).
//!
//! Sample `index` (0-based) of disorder `D` at size `L` gets
//! `s = m(m(m(m(base_seed) ^ bits(D)) ^ L) ^ index)`, with `m` the SplitMix64 step
//! (add `0x9e3779b97f4a7c15`, then its finaliser) and `bits(D)` the IEEE-754 bits of D
//! (−0 taken as +0). Different (D, L) thus never share a threshold stream.

use fracture::splitmix64;

/// Name of the seed rule (part of the hash).
pub const SEED_RULE: &str =
    "splitmix64(splitmix64(splitmix64(splitmix64(base_seed) ^ bits(D)) ^ L) ^ index)";

/// Seed of sample `index` of disorder `d` at size `l` (module docs; `m` is
/// [`fracture::splitmix64`], the step of the threshold streams).
pub fn sample_seed(base_seed: u64, d: f64, l: usize, index: usize) -> u64 {
    let d = if d == 0.0 { 0.0 } else { d };
    let h = splitmix64(base_seed);
    let h = splitmix64(h ^ d.to_bits());
    let h = splitmix64(h ^ l as u64);
    splitmix64(h ^ index as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_across_disorders_and_sizes() {
        let a = sample_seed(1, 2.0, 8, 0);
        assert_ne!(a, sample_seed(1, 4.0, 8, 0));
        assert_ne!(a, sample_seed(1, 2.0, 9, 0));
        assert_ne!(a, sample_seed(1, 2.0, 8, 1));
        assert_eq!(sample_seed(1, 0.0, 8, 0), sample_seed(1, -0.0, 8, 0));
    }
}
