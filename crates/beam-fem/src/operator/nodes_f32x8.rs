//! The displacements of eight nodes in `f32` lanes (AVX2; compiled only where the build
//! targets it, as `.cargo/config.toml` does): one 256-bit register per DOF component, lane `i`
//! holding node `n + i`, loaded from and stored to component-major vectors as they are, and
//! masked by the nodes' free DOFs.
//!
//! The vocabulary of the eight-node `f32` sweep (`sweep_f32x8`) and of its wrap beams
//! (`wrap_planes`), which both import it and nothing of each other's but the ring of wrap
//! shares (`wrap_planes::WrapRing`).

use safe_arch::{
    bitand_m256, bitand_m256i, cast_to_m256_from_m256i, cmp_eq_mask_i32_m256i,
    convert_to_i32_m256i_from_lower8_i8_m128i, load_unaligned_m256, m256, m256i, set_i64_m128i_s,
    set_splat_i32_m256i, store_unaligned_m256,
};

use super::ALL_FREE;

/// Eight lanes of `f32`.
pub(super) type V = m256;
/// One vector per DOF component (`ux, uy, uz, rx, ry, rz`) of eight nodes.
pub(super) type Nodes8 = [V; 6];

/// Nodes per group (lanes of a register).
pub(super) const LANES: usize = 8;

/// The free bytes of eight fully free nodes, as one word.
pub(super) const ALL_FREE8: u64 = u64::from_le_bytes([ALL_FREE; 8]);

#[inline(always)]
pub(super) fn load(s: &[f32]) -> V {
    load_unaligned_m256(s[..LANES].try_into().expect("eight values"))
}

#[inline(always)]
pub(super) fn store(s: &mut [f32], v: V) {
    store_unaligned_m256((&mut s[..LANES]).try_into().expect("eight values"), v);
}

/// The bytes of `word`, one per `i32` lane.
#[inline(always)]
pub(super) fn lane_bytes(word: u64) -> m256i {
    convert_to_i32_m256i_from_lower8_i8_m128i(set_i64_m128i_s(word as i64))
}

/// Lane masks (all ones or all zeros) of the lanes whose byte in `bytes` has `bit` set.
#[inline(always)]
pub(super) fn bit_mask(bytes: m256i, bit: u8) -> V {
    let b = set_splat_i32_m256i(i32::from(bit));
    cast_to_m256_from_m256i(cmp_eq_mask_i32_m256i(bitand_m256i(bytes, b), b))
}

/// `v` with the DOFs that are not free (per lane, the free byte in `free`) set to `+0.0`.
#[inline(always)]
pub(super) fn mask_free(v: Nodes8, free: u64) -> Nodes8 {
    if free == ALL_FREE8 {
        v
    } else {
        let bytes = lane_bytes(free);
        std::array::from_fn(|c| bitand_m256(v[c], bit_mask(bytes, 1 << c)))
    }
}
