//! The displacements of four nodes in `f64` lanes (AVX2; compiled only where the build
//! targets it, as `.cargo/config.toml` does): one 256-bit register per DOF component, lane `i`
//! holding node `n + i`, loaded from node-major vectors by a 4 × 6 transpose and stored back
//! by its inverse, and masked by the nodes' free DOFs.
//!
//! The vocabulary of the four-node `f64` sweep (`sweep_f64x4`) and of its wrap beams
//! (`wrap_planes`), which both import it and nothing of each other's but the ring of wrap
//! shares (`wrap_planes::WrapRing`).

use safe_arch::{
    bitand_m256d, bitand_m256i, cast_to_m256d_from_m256i, cmp_eq_mask_i64_m256i,
    convert_to_i64_m256i_from_lower4_i8_m128i, load_unaligned_m256d, m256d, permute2z_m256d,
    set_i32_m128i_s, set_splat_i64_m256i, store_unaligned_m256d, unpack_hi_m256d, unpack_lo_m256d,
};

use super::{ALL_FREE, LatticeOperator};

/// Four lanes of `f64`.
pub(super) type V = m256d;
/// One vector per DOF component (`ux, uy, uz, rx, ry, rz`) of four nodes.
pub(super) type Nodes4 = [V; 6];

/// The free bytes of four fully free nodes, as one word.
pub(super) const ALL_FREE4: i32 = i32::from_le_bytes([ALL_FREE; 4]);

#[inline(always)]
fn load(s: &[f64]) -> V {
    load_unaligned_m256d(s[..4].try_into().expect("four values"))
}

/// The displacements of the four nodes at the start of `x` (node-major), component-major.
#[inline(always)]
pub(super) fn transpose_in(x: &[f64]) -> Nodes4 {
    let x = &x[..24];
    let r: [V; 6] = std::array::from_fn(|j| load(&x[4 * j..]));
    // r[0] = n0 c0..c3, r[1] = n0 c4 c5 n1 c0 c1, r[2] = n1 c2..c5, r[3..6] the same for n2, n3
    let t01 = permute2z_m256d::<0x20>(r[0], r[3]);
    let u01 = permute2z_m256d::<0x31>(r[1], r[4]);
    let t23 = permute2z_m256d::<0x31>(r[0], r[3]);
    let u23 = permute2z_m256d::<0x20>(r[2], r[5]);
    let t45 = permute2z_m256d::<0x20>(r[1], r[4]);
    let u45 = permute2z_m256d::<0x31>(r[2], r[5]);
    [
        unpack_lo_m256d(t01, u01),
        unpack_hi_m256d(t01, u01),
        unpack_lo_m256d(t23, u23),
        unpack_hi_m256d(t23, u23),
        unpack_lo_m256d(t45, u45),
        unpack_hi_m256d(t45, u45),
    ]
}

/// The inverse of [`transpose_in`]: four nodes' rows, node-major, into `y[..24]`.
#[inline(always)]
pub(super) fn transpose_out(c: &Nodes4, y: &mut [f64]) {
    let (a, b) = (unpack_lo_m256d(c[0], c[1]), unpack_hi_m256d(c[0], c[1]));
    let (d, e) = (unpack_lo_m256d(c[2], c[3]), unpack_hi_m256d(c[2], c[3]));
    let (f, g) = (unpack_lo_m256d(c[4], c[5]), unpack_hi_m256d(c[4], c[5]));
    let rows = [
        permute2z_m256d::<0x20>(a, d),
        permute2z_m256d::<0x20>(f, b),
        permute2z_m256d::<0x20>(e, g),
        permute2z_m256d::<0x31>(a, d),
        permute2z_m256d::<0x31>(f, b),
        permute2z_m256d::<0x31>(e, g),
    ];
    for (j, r) in rows.into_iter().enumerate() {
        store_unaligned_m256d(
            (&mut y[4 * j..4 * j + 4]).try_into().expect("four values"),
            r,
        );
    }
}

/// [`transpose_in`] for four nodes not all in `0 .. total` (zeros for those outside).
#[cold]
#[inline(never)]
pub(super) fn nodes4_at_the_ends(x: &[f64], first: isize, total: usize) -> Nodes4 {
    let mut lanes = [[0.0; 4]; 6];
    for i in 0..4 {
        if let Ok(m) = usize::try_from(first + i as isize)
            && m < total
        {
            for (c, lane) in lanes.iter_mut().enumerate() {
                lane[i] = x[6 * m + c];
            }
        }
    }
    lanes.map(m256d::from_array)
}

/// [`LatticeOperator::word`] for four nodes not all in `0 .. end` (`0` for those outside).
#[cold]
#[inline(never)]
pub(super) fn word_at_the_ends(bytes: &[u8], first: isize, end: usize) -> i32 {
    i32::from_le_bytes(std::array::from_fn(|i| {
        usize::try_from(first + i as isize)
            .ok()
            .filter(|&m| m < end)
            .map_or(0, |m| bytes[m])
    }))
}

/// Lane masks (all ones or all zeros) of the lanes whose byte in `word` has `bit` set.
#[inline(always)]
pub(super) fn byte_mask(word: i32, bit: u8) -> V {
    let bytes = convert_to_i64_m256i_from_lower4_i8_m128i(set_i32_m128i_s(word));
    let b = set_splat_i64_m256i(i64::from(bit));
    cast_to_m256d_from_m256i(cmp_eq_mask_i64_m256i(bitand_m256i(bytes, b), b))
}

/// `v` with the DOFs that are not free (per lane, the free byte in `free`) set to `+0.0`.
#[inline(always)]
pub(super) fn mask_free(v: Nodes4, free: i32) -> Nodes4 {
    if free == ALL_FREE4 {
        v
    } else {
        std::array::from_fn(|c| bitand_m256d(v[c], byte_mask(free, 1 << c)))
    }
}

impl LatticeOperator {
    /// The bytes of nodes `first .. first + 4` in `bytes` as one word; `0` for the nodes
    /// outside `.. end`.
    #[inline(always)]
    pub(super) fn word<const EDGE: bool>(bytes: &[u8], first: usize, end: usize) -> i32 {
        if !EDGE || first + 4 <= end {
            i32::from_le_bytes(bytes[first..first + 4].try_into().expect("4"))
        } else {
            word_at_the_ends(bytes, first as isize, end)
        }
    }

    /// The displacements of nodes `first .. first + 4` (zeros for nodes past the lattice),
    /// masked by their free DOFs when `MASKED`.
    #[inline(always)]
    pub(super) fn nodes4<const MASKED: bool, const EDGE: bool>(
        &self,
        x: &[f64],
        first: usize,
    ) -> Nodes4 {
        let total = self.lattice.node_count();
        let v = if !EDGE || first + 4 <= total {
            transpose_in(&x[6 * first..])
        } else {
            nodes4_at_the_ends(x, first as isize, total)
        };
        if MASKED {
            mask_free(v, Self::word::<EDGE>(&self.free, first, total))
        } else {
            v
        }
    }
}
