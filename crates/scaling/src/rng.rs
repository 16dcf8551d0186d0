//! The hash that derives the bootstrap's seeds: SplitMix64's output function.
//!
//! Contract: [`splitmix64`] is the finaliser of Steele, Lea & Flood's SplitMix64 (2014),
//! bit for bit the function the campaign store derives its sample seeds with, so the
//! bootstrap seeds of every report written so far stay what they were. It is a copy of
//! `fracture::splitmix64` on purpose: this crate analyses W(L) from any source and depends
//! on no simulation code. The integration test `seeds` (where `fracture` is a
//! dev-dependency) checks that the two copies agree.

/// SplitMix64's output function of `z` (its increment added first).
pub(crate) fn splitmix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of SplitMix64 seeded with 0 (the reference sequence of Vigna's
    /// `splitmix64.c`: state 0, 0x9e37…, 2·0x9e37…, each through the output function).
    #[test]
    fn reference_sequence() {
        let gamma = 0x9e37_79b9_7f4a_7c15u64;
        let first: Vec<u64> = (0..3u64)
            .map(|i| splitmix64(i.wrapping_mul(gamma)))
            .collect();
        assert_eq!(
            first,
            [
                0xe220_a839_7b1d_cdaf,
                0x6e78_9e6a_a1b9_65f4,
                0x06c4_5d18_8009_454f
            ]
        );
    }
}
