//! The sweep four nodes at a time, in 256-bit registers (AVX2; compiled only where the build
//! targets it, as `.cargo/config.toml` does).
//!
//! The same sweep as the node-by-node one ([`LatticeOperator::sweep`]): each beam once, at its
//! lower node, the upper node's share passed on; but four consecutive nodes go through the
//! arithmetic of [`end_forces`](crate::end_forces) together, lane `i` holding node `n + i`.
//! Displacements are turned from node-major to component-major on loading (a 4 × 6
//! transpose) and back on storing. A beam that is broken is computed all the same and its
//! forces cleared (a bitwise AND with its link mask), so no lane branches. Every lane does the
//! same multiplications and additions in the same order as the node-by-node sweep, and a row
//! adds a cleared `+0.0` where the node-by-node sweep adds nothing — which never changes a
//! sum that starts at `+0.0` — so the rows are bit-identical (tested).
//!
//! The upper ends' shares wait in rings of component-major slots of four nodes: along `x` the
//! previous slot (a lane shift), along `y` and `z` the last `stride / 4 + 2` slots (combined
//! from two slots by a lane shift when the stride is not a multiple of 4). The first plane of
//! a sweep computes its `−y`, `−z` (and its first `−x`) beams afresh when their lower nodes
//! lie before the sweep, as the node-by-node sweep does; that plane, the last one (whose
//! upper neighbours lie past the lattice) and a last group of fewer than four nodes take the
//! careful path (`EDGE`), every other group of four the straight one. A sweep in parts hands
//! its pieces in order from its first node, each a multiple of 4 nodes but the last. Wrap
//! beams (periodic sides) are computed a z plane at a time in four lanes and added to each
//! group's sums after its own beams (`wrap_planes`); a lattice without them runs the groups
//! without that step (`WRAP = false`).
//!
//! Why: the lanes cost the same per node at every size, while the node-by-node sweep's cost
//! per node grows with L, so the gain grows with L (`docs/benchmarks.md` 2c).

use safe_arch::{blend_varying_m256d, m256d, permute2z_m256d, shuffle_m256d, zeroed_m256d};

use lattice::NodeId;

use super::LatticeOperator;
use super::end_forces_wide::{Coefficients, add_to, forces};
use super::nodes_f64x4::{
    ALL_FREE4, Nodes4, V, byte_mask, mask_free, nodes4_at_the_ends, transpose_out, word_at_the_ends,
};
use super::wrap_planes::WrapRing;

/// The shares a sweep in lanes passes on (see the module documentation).
#[derive(Debug, Default)]
pub(super) struct RingsF64x4 {
    /// Upper-end forces of the previous four nodes' `+x` beams.
    carry: Nodes4,
    /// Along `y` and `z`: the [`Ring`] slots.
    ring: [Vec<Nodes4>; 2],
    /// Along `y` and `z`: where the next piece of the sweep goes on (`Ring::at`, `Ring::below`).
    next: [(usize, usize); 2],
    /// The wrap beams' shares (periodic sides).
    wrap: WrapRing<f64>,
}

impl RingsF64x4 {
    /// Rings long enough for the strides (`≥ 4`).
    fn fit(&mut self, strides: [usize; 2]) {
        for (ring, stride) in self.ring.iter_mut().zip(strides) {
            let slots = stride / 4 + 2;
            if ring.len() != slots {
                *ring = vec![[zeroed_m256d(); 6]; slots];
            }
        }
    }
}

impl LatticeOperator {
    /// The upper-end forces at nodes `n .. n + 4` of their `−A` beams (lanes without one
    /// cleared), computed afresh from the lower nodes `n − s ..` (only for lower nodes before
    /// the sweep: rare, kept out of line).
    #[inline(never)]
    fn fresh_down<const A: usize, const MASKED: bool>(
        &self,
        k: &Coefficients<V>,
        x: &[f64],
        n: NodeId,
        xn: &Nodes4,
        links: i32,
    ) -> Nodes4 {
        if links & i32::from_le_bytes([2 << (2 * A); 4]) == 0 {
            return [zeroed_m256d(); 6]; // none of the four has a `−A` beam (a lattice face)
        }
        let total = self.lattice.node_count();
        let first = n as isize - self.strides[A] as isize;
        let below = nodes4_at_the_ends(x, first, total);
        let below = if MASKED {
            mask_free(below, word_at_the_ends(&self.free, first, total))
        } else {
            below
        };
        forces::<A, _>(k, &below, xn, byte_mask(links, 2 << (2 * A))).1
    }

    /// [`sweep`](LatticeOperator::sweep) four nodes at a time (same arguments, but its rings;
    /// `from` a multiple of 4 and the `y` stride at least 4).
    pub(super) fn sweep_lanes<const MASKED: bool>(
        &self,
        start: NodeId,
        (from, nodes): (usize, usize),
        x: &[f64],
        y: &mut [f64],
        rings: &mut RingsF64x4,
    ) {
        let [_, sy, sz] = self.strides;
        debug_assert!(
            from % 4 == 0 && sy >= 4,
            "sweep_f64x4: misaligned piece or tiny lattice"
        );
        rings.fit([sy, sz]);
        let k = Coefficients::new(&self.k);
        let end = start + nodes;
        let RingsF64x4 {
            carry,
            ring,
            next,
            wrap,
        } = rings;
        let [ring_y, ring_z] = ring;
        if from == 0 {
            *next = [Ring::start(ring_y.len(), sy), Ring::start(ring_z.len(), sz)];
            self.begin_wraps4(wrap, start);
        }
        let mut sweep = Sweep {
            k: &k,
            x,
            end,
            wrap,
            carry: *carry,
            rings: [
                Ring::new(ring_y, sy, next[0]),
                Ring::new(ring_z, sz, next[1]),
            ],
        };
        if self.lattice.sides().is_periodic() {
            self.groups4::<MASKED, true>(&mut sweep, (start, from), y);
        } else {
            self.groups4::<MASKED, false>(&mut sweep, (start, from), y);
        }
        *carry = sweep.carry;
        *next = sweep.rings.map(|r| (r.at, r.below));
    }

    /// The groups of four of [`sweep_lanes`](Self::sweep_lanes)'s part `from ..` (the sweep
    /// from `start`), into `y`; `WRAP` for a lattice with wrap beams.
    fn groups4<const MASKED: bool, const WRAP: bool>(
        &self,
        sweep: &mut Sweep<'_, '_>,
        (start, from): (NodeId, usize),
        y: &mut [f64],
    ) {
        let sz = self.strides[2];
        let total = self.lattice.node_count();
        for (j, rows) in y.chunks_mut(24).enumerate() {
            let kk = from + 4 * j;
            let n = start + kk;
            if WRAP {
                self.wraps_ahead4::<MASKED>(sweep.wrap, (sweep.k, sweep.x), n);
            }
            // the first plane of a sweep may need beams from before it, the last ones look
            // past the lattice's end, the last four nodes may be fewer
            if kk < sz || n + sz + 4 > total || rows.len() < 24 {
                self.four_nodes::<MASKED, true, WRAP>(sweep, (kk, n), rows);
            } else {
                self.four_nodes::<MASKED, false, WRAP>(sweep, (kk, n), rows);
            }
        }
    }

    /// The rows of the four nodes from `n`, the `kk`-th of the sweep; `EDGE` for nodes that
    /// may need beams from before the sweep or nodes past the lattice's or the sweep's end;
    /// `WRAP` adds the wrap beams' shares (`wrap_planes`).
    #[inline(always)]
    fn four_nodes<const MASKED: bool, const EDGE: bool, const WRAP: bool>(
        &self,
        sweep: &mut Sweep<'_, '_>,
        (kk, n): (usize, NodeId),
        rows: &mut [f64],
    ) {
        let (k, x) = (sweep.k, sweep.x);
        let total = self.lattice.node_count();
        let links = Self::word::<EDGE>(&self.links, n, sweep.end);
        let raw = self.nodes4::<false, EDGE>(x, n);
        let free = if MASKED {
            Self::word::<EDGE>(&self.free, n, total)
        } else {
            ALL_FREE4
        };
        let xn = if MASKED { mask_free(raw, free) } else { raw };
        let mut acc = [zeroed_m256d(); 6];
        // x: the upper ends of the previous lanes' beams, shifted by one lane
        let up = self.nodes4::<MASKED, EDGE>(x, n + 1);
        let (lo, hi) = forces::<0, _>(k, &xn, &up, byte_mask(links, 1));
        add_to(&mut acc, &lo);
        let down = if EDGE && kk == 0 {
            self.fresh_down::<0, MASKED>(k, x, n, &xn, links)
        } else {
            std::array::from_fn(|c| {
                // [carry₃, hi₀, hi₁, hi₂]
                let t = permute2z_m256d::<0x03>(hi[c], sweep.carry[c]);
                shuffle_m256d::<0b0101>(t, hi[c])
            })
        };
        add_to(&mut acc, &down);
        sweep.carry = hi;
        self.ring_axis::<1, MASKED, EDGE>(sweep, (kk, n), &xn, links, &mut acc);
        self.ring_axis::<2, MASKED, EDGE>(sweep, (kk, n), &xn, links, &mut acc);
        if WRAP {
            Self::wrap_four(sweep.wrap, links, &mut acc);
        }
        let out = if free == ALL_FREE4 {
            acc
        } else {
            std::array::from_fn(|c| blend_varying_m256d(raw[c], acc[c], byte_mask(free, 1 << c)))
        };
        if EDGE && rows.len() < 24 {
            let mut all = [0.0; 24];
            transpose_out(&out, &mut all);
            rows.copy_from_slice(&all[..rows.len()]);
        } else {
            transpose_out(&out, rows);
        }
    }

    /// Adds the forces of the `±A` beams (`A` = 1 or 2) at the four nodes from `n` (the
    /// `kk`-th of the sweep): the `+A` beams computed now, their upper ends' share put in the
    /// ring, the `−A` beams' share taken from it (or computed afresh for lower nodes before
    /// the sweep).
    #[inline(always)]
    fn ring_axis<const A: usize, const MASKED: bool, const EDGE: bool>(
        &self,
        sweep: &mut Sweep<'_, '_>,
        (kk, n): (usize, NodeId),
        xn: &Nodes4,
        links: i32,
        acc: &mut Nodes4,
    ) {
        let s = self.strides[A];
        let up = self.nodes4::<MASKED, EDGE>(sweep.x, n + s);
        let (lo, hi) = forces::<A, _>(sweep.k, xn, &up, byte_mask(links, 1 << (2 * A)));
        add_to(acc, &lo);
        let ring = &mut sweep.rings[A - 1];
        let down = if EDGE && kk < s {
            let fresh = self.fresh_down::<A, MASKED>(sweep.k, sweep.x, n, xn, links);
            if kk + 4 <= s {
                fresh
            } else {
                // lanes whose lower node was swept take its forces from the ring: a streamed
                // sweep may have handed that node's displacements out already
                let before = m256d::from_array(std::array::from_fn(|i| {
                    f64::from_bits(if kk + i < s { u64::MAX } else { 0 })
                }));
                let below = ring.below();
                std::array::from_fn(|c| blend_varying_m256d(below[c], fresh[c], before))
            }
        } else {
            ring.below()
        };
        add_to(acc, &down);
        ring.push(&hi);
    }
}

/// The state of one sweep in lanes.
struct Sweep<'a, 'r> {
    k: &'a Coefficients<V>,
    x: &'a [f64],
    /// End of the sweep's nodes.
    end: NodeId,
    /// The wrap beams' shares (periodic sides).
    wrap: &'r mut WrapRing<f64>,
    /// Upper-end forces of the previous four nodes' `+x` beams.
    carry: Nodes4,
    /// Along `y` and `z`.
    rings: [Ring<'r>; 2],
}

/// One axis's ring of a sweep in lanes: the upper-end forces of the last nodes' `+A` beams,
/// four nodes a slot, at the current four nodes.
struct Ring<'a> {
    slots: &'a mut [Nodes4],
    /// Slot of the current four nodes.
    at: usize,
    /// Slot holding the node one stride below the current first one, and that node's lane.
    below: usize,
    lane: usize,
}

impl<'a> Ring<'a> {
    /// Where a sweep starts in a ring of `len` slots: `(at, below)` for its first four nodes
    /// (no division: the ring is read only after it has been written).
    fn start(len: usize, stride: usize) -> (usize, usize) {
        (0, (4 * len - stride) / 4)
    }

    /// The ring at `(at, below)` (from [`start`](Self::start) or the last piece of the sweep).
    fn new(slots: &'a mut [Nodes4], stride: usize, (at, below): (usize, usize)) -> Self {
        Self {
            at,
            below,
            lane: (4 - stride % 4) % 4,
            slots,
        }
    }

    /// The upper-end forces waiting for the current four nodes.
    #[inline(always)]
    fn below(&self) -> Nodes4 {
        let a = &self.slots[self.below];
        if self.lane == 0 {
            return *a;
        }
        let b = &self.slots[if self.below + 1 == self.slots.len() {
            0
        } else {
            self.below + 1
        }];
        std::array::from_fn(|c| {
            let (a, b) = (a[c], b[c]);
            let mid = permute2z_m256d::<0x21>(a, b); // [a₂, a₃, b₀, b₁]
            match self.lane {
                1 => shuffle_m256d::<0b0101>(a, mid), // [a₁, a₂, a₃, b₀]
                2 => mid,
                _ => shuffle_m256d::<0b0101>(mid, b), // [a₃, b₀, b₁, b₂]
            }
        })
    }

    /// Leaves `hi` for the nodes one stride above and moves on by four nodes.
    #[inline(always)]
    fn push(&mut self, hi: &Nodes4) {
        self.slots[self.at] = *hi;
        let len = self.slots.len();
        self.at = if self.at + 1 == len { 0 } else { self.at + 1 };
        self.below = if self.below + 1 == len {
            0
        } else {
            self.below + 1
        };
    }
}

#[cfg(test)]
pub(super) mod tests {
    use lattice::{IntactBeams, Lattice, Sides};
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    use super::*;
    use crate::BeamParams;
    use crate::operator::WrapSlots;

    /// A damaged operator (open or periodic sides) with some nodes constrained, wholly or in
    /// part, and a displacement vector of random numbers.
    pub(in crate::operator) fn case_with(
        l: usize,
        seed: u64,
        sides: Sides,
    ) -> (LatticeOperator, Vec<f64>) {
        let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
        let lat = Lattice::with_sides(l, sides).unwrap();
        let mut intact = IntactBeams::all(&lat);
        for b in lat.beams() {
            if r.random_bool(0.3) {
                intact.remove(b).unwrap();
            }
        }
        let mut op = LatticeOperator::new(&lat, &BeamParams::default(), &intact).unwrap();
        // the loaded planes fixed, some nodes fixed wholly (floating), some in part
        let mut free = vec![true; lat.dof_count()];
        for (n, f) in free.chunks_exact_mut(6).enumerate() {
            let (_, _, z) = lat.coords(n);
            let fixed: u8 = match r.random_range(0..10) {
                _ if z == 0 || z == l - 1 => 0x3f,
                0 => 0x3f,
                1 => r.random_range(1..0x3f),
                _ => 0,
            };
            for (c, f) in f.iter_mut().enumerate() {
                *f = fixed & (1 << c) == 0;
            }
        }
        op.set_free_dofs(&free).unwrap();
        let x = (0..lat.dof_count())
            .map(|_| r.random_range(-1.0..1.0))
            .collect();
        (op, x)
    }

    /// The first entry where `a` and `b` differ in their bits, if any.
    fn first_difference(a: &[f64], b: &[f64]) -> Option<(usize, f64, f64)> {
        assert_eq!(a.len(), b.len());
        (0..a.len())
            .find(|&i| a[i].to_bits() != b[i].to_bits())
            .map(|i| (i, a[i], b[i]))
    }

    fn node_by_node<const MASKED: bool>(
        op: &LatticeOperator,
        x: &[f64],
        start: usize,
        nodes: usize,
    ) -> Vec<f64> {
        let [_, sy, sz] = op.strides;
        let mut y = vec![0.0; 6 * nodes];
        op.sweep::<MASKED>(
            start,
            (0, nodes),
            x,
            &mut y,
            &mut vec![[0.0; 6]; 1 + sy + sz],
        );
        op.wrap_rows::<MASKED>(start, 0, x, &mut y, &mut WrapSlots::default());
        y
    }

    fn in_lanes<const MASKED: bool>(
        op: &LatticeOperator,
        x: &[f64],
        start: usize,
        nodes: usize,
        piece: usize,
    ) -> Vec<f64> {
        let mut y = vec![0.0; 6 * nodes];
        let mut rings = RingsF64x4::default();
        for (i, rows) in y.chunks_mut(6 * piece).enumerate() {
            op.sweep_lanes::<MASKED>(start, (i * piece, nodes), x, rows, &mut rings);
        }
        y
    }

    /// Every row of the sweep in lanes has the bits of the node-by-node sweep: masked or
    /// not, whole or in pieces, from any start (as the parallel sweeps begin), for lattice
    /// sizes that are and are not multiples of 4, with stale rings from another lattice; on
    /// periodic lattices too, the wrap beams in lanes a plane at a time (`wrap_planes`)
    /// against those added node by node (`wrap_rows`), broken ones among them.
    #[test]
    fn lanes_give_the_rows_of_the_node_by_node_sweep_bit_for_bit() {
        let mut stale = RingsF64x4::default();
        let cases = [(4, 1), (5, 2), (6, 3), (7, 4), (9, 5), (12, 6)]
            .into_iter()
            .flat_map(|(l, seed)| Sides::ALL.map(|s| (l, seed, s)));
        for (l, seed, sides) in cases {
            let (op, x) = case_with(l, seed, sides);
            let total = l * l * l;
            let starts = [
                (0, total),
                (l * l, total - l * l),
                (2 * l * l, l * l + 3),
                (l * l + l + 1, 2 * l * l), // inside a plane: wrap ends before the start
            ];
            for (start, nodes) in starts {
                let nodes = nodes.min(total - start);
                let masked = node_by_node::<true>(&op, &x, start, nodes);
                let plain = node_by_node::<false>(&op, &x, start, nodes);
                for piece in [4, 8, 64, nodes.next_multiple_of(4)] {
                    let what = format!(
                        "L = {l}, {sides}, start {start}, {nodes} nodes, pieces of {piece}"
                    );
                    let lanes = in_lanes::<true>(&op, &x, start, nodes, piece);
                    assert_eq!(first_difference(&lanes, &masked), None, "{what}, masked");
                    let lanes = in_lanes::<false>(&op, &x, start, nodes, piece);
                    assert_eq!(first_difference(&lanes, &plain), None, "{what}");
                }
                let mut y = vec![0.0; 6 * nodes];
                op.sweep_lanes::<true>(start, (0, nodes), &x, &mut y, &mut stale);
                assert_eq!(first_difference(&y, &masked), None, "L = {l}, stale rings");
            }
        }
    }
}
