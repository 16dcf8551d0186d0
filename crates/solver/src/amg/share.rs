//! One stored copy of equal blocks of values: blocks that are equal bit for bit (the
//! smoother's `D⁻¹` blocks, the row groups of the transfer matrices) are kept once in a
//! flat vector and referred to by their start. On a regular lattice most blocks repeat.

use std::collections::HashMap;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

/// A value whose bit pattern identifies it.
pub(crate) trait Bits: Copy {
    fn bits(self) -> u64;
}

impl Bits for f64 {
    fn bits(self) -> u64 {
        self.to_bits()
    }
}

impl Bits for f32 {
    fn bits(self) -> u64 {
        u64::from(self.to_bits())
    }
}

/// Starts of the stored blocks, by hash of their bits.
pub(crate) type Shared = HashMap<u64, Vec<usize>>;

/// The start of a stored block equal, bit for bit, to `values[base..]`, the block just
/// appended: an earlier copy (and the new one dropped) or `base` (then remembered).
pub(crate) fn share_tail<T: Bits>(values: &mut Vec<T>, shared: &mut Shared, base: usize) -> usize {
    let block = &values[base..];
    let mut h = DefaultHasher::new();
    block.len().hash(&mut h);
    for v in block {
        v.bits().hash(&mut h);
    }
    let candidates = shared.entry(h.finish()).or_default();
    let found = candidates.iter().copied().find(|&start| {
        start + block.len() <= base
            && values[start..start + block.len()]
                .iter()
                .zip(block)
                .all(|(a, b)| a.bits() == b.bits())
    });
    match found {
        Some(start) => {
            values.truncate(base);
            start
        }
        None => {
            candidates.push(base);
            base
        }
    }
}

/// The start of a stored block equal, bit for bit, to `block`, appending it if new.
pub(crate) fn intern<T: Bits>(values: &mut Vec<T>, shared: &mut Shared, block: &[T]) -> usize {
    let base = values.len();
    values.extend_from_slice(block);
    share_tail(values, shared, base)
}
