//! The wrap beams of periodic sides in the sweeps in lanes, a z plane at a time (AVX2;
//! compiled only where the build targets it, as `.cargo/config.toml` does): part of the
//! four-node `f64` sweep (`sweep_f64x4`) and of the eight-node `f32` one (`sweep_f32x8`).
//! The sweeps import the ring and its steps from here; this module takes the lanes' loads
//! and masks from `nodes_f64x4` and `nodes_f32x8`, never anything from the sweeps.
//!
//! Every wrap beam lies in one z plane: the `L` X wraps from `(L−1, y)` to `(0, y)` and the
//! `L` Y wraps from `(x, L−1)` to `(x, 0)`. Before a sweep's group of nodes reaches into a
//! plane, that plane's `2L` wrap beams go through the element arithmetic of the lanes
//! ([`forces`]), four (`f64`) or eight (`f32`) beams at a time: the Y wraps' ends are `L`
//! consecutive nodes (plain loads, as the sweeps load a group), the X wraps' ends every
//! `L`-th node (gathered lane by lane). Both ends' shares go to a [`WrapRing`] at their
//! nodes' places, and each group adds those of its nodes to its sums after its own beams,
//! `x` wrap then `y` wrap, with two loads and two adds per component, before the rows of
//! constrained DOFs take their `x`. These are the rows of the node-by-node sweep and
//! `wrap_rows` (`super` module docs, "Periodic sides") bit for bit: the lanes do the
//! operations of [`end_forces`](crate::end_forces) in the same order, and a node without an
//! intact wrap beam adds a `+0.0` to a sum that starts at `+0.0` and so is never `−0.0`
//! (tested against `wrap_rows` and, in `f32`, a scalar sweep).
//!
//! The ring holds two planes, `R = 2L²` places per component and `W` more that mirror its
//! first `W` (the lanes: four or eight), so that the shares of a group's nodes are one
//! unaligned load, even for a group that straddles two planes; plane `z` writes the places
//! of its wrap ends in half `z mod 2`, the same places for every plane of that parity, so the
//! other places stay zero. A plane is computed when the first group that reaches into it is
//! swept: all its nodes lie past that group's first node, so a streamed sweep never reads the
//! displacements of a node it has handed out. The first plane of a sweep that starts inside
//! it is computed at the start, from the nodes before the start too, as the node-by-node
//! sweep computes a beam whose other end lies before the sweep afresh from the same two
//! displacements; so the rows have the same bits however the nodes are split into sweeps.
//!
//! Why: added node by node after every piece of the sweep, in scalar code, the wrap beams
//! cost a large share of the sweep, though they are `2L²` of its `3L³` beams
//! (`docs/benchmarks.md`, section 9).

use safe_arch::{load_unaligned_m256, load_unaligned_m256d, m256, m256d, store_unaligned_m256d};

use lattice::NodeId;

use super::end_forces_wide::{Coefficients, add_to, forces};
use super::nodes_f32x8::{self, Nodes8};
use super::nodes_f64x4::{self, Nodes4};
use super::{LatticeOperator, WRAP_X, WRAP_Y};

/// The shares of the wrap beams of the planes a sweep in lanes is in, at their nodes'
/// places (module docs); `f64` with four lanes or `f32` with eight.
#[derive(Debug, Default)]
pub(super) struct WrapRing<T> {
    /// The X wraps' shares: per component `R + W` numbers, node `n` at `n mod R`.
    x: Vec<T>,
    /// The Y wraps' shares, the same way.
    y: Vec<T>,
    /// `R = 2L²`.
    len: usize,
    /// The first plane whose shares are not in the ring yet.
    next: usize,
    /// The first node of that plane (`usize::MAX` past the last plane).
    limit: NodeId,
    /// The place of the sweep's current group.
    at: usize,
}

impl<T: Copy + Default> WrapRing<T> {
    /// Readies the ring for a sweep of `op` from node `start` in lanes of `W`.
    fn begin<const W: usize>(&mut self, op: &LatticeOperator, start: NodeId) {
        if !op.lattice.sides().is_periodic() {
            return;
        }
        let sz = op.strides[2];
        let len = 2 * sz;
        if self.len != len || self.x.len() != 6 * (len + W) {
            self.len = len;
            self.x = vec![T::default(); 6 * (len + W)];
            self.y = vec![T::default(); 6 * (len + W)];
        }
        self.next = start / sz;
        self.limit = self.next * sz;
        self.at = start % len;
    }

    /// Past plane `ring.next`, computed.
    fn computed(&mut self, l: usize) {
        self.next += 1;
        self.limit = if self.next < l {
            self.next * l * l
        } else {
            usize::MAX
        };
    }

    /// Entries per component.
    fn row(&self) -> usize {
        self.x.len() / 6
    }

    /// Moves on to the next group of `W` nodes; the place of the current one.
    #[inline(always)]
    fn advance<const W: usize>(&mut self) -> usize {
        let at = self.at;
        self.at = if at + W >= self.len {
            at + W - self.len
        } else {
            at + W
        };
        at
    }

    /// Writes lanes `0 .. count` of `v` (one register per component, `to_lanes` turning one
    /// into an array) to the places `p + step · j` of `to` (the `x` or the `y` shares).
    #[inline(always)]
    fn scatter<V: Copy, const W: usize>(
        to: &mut [T],
        row: usize,
        (p, step): (usize, usize),
        (v, to_lanes): (&[V; 6], impl Fn(V) -> [T; W]),
        count: usize,
    ) {
        for (c, &vc) in v.iter().enumerate() {
            let lanes = to_lanes(vc);
            let to = &mut to[c * row..][..row];
            for (j, &value) in lanes.iter().enumerate().take(count) {
                to[p + step * j] = value;
            }
        }
    }

    /// After a plane in the first half: its first `W` places mirrored past `R`.
    fn mirror<const W: usize>(&mut self) {
        let (row, len) = (self.row(), self.len);
        for v in [&mut self.x, &mut self.y] {
            for c in 0..6 {
                v.copy_within(c * row..c * row + W, c * row + len);
            }
        }
    }
}

/// The links word's bit `bit` in every byte of `N`.
const fn every_byte<const N: usize>(bit: u8) -> u64 {
    u64::from_le_bytes([bit; 8]) >> (8 * (8 - N))
}

impl LatticeOperator {
    /// Lane masks (all ones or zeros) of whether each of the nodes `nodes` has `bit` in its
    /// links, lanes `count ..` not: `f64` lanes.
    #[inline(always)]
    fn link_lanes4(&self, nodes: &[NodeId; 4], count: usize, bit: u8) -> m256d {
        let mut on = [0.0; 4];
        for j in 0..count {
            if self.links[nodes[j]] & bit != 0 {
                on[j] = f64::from_bits(u64::MAX);
            }
        }
        m256d::from_array(on)
    }

    /// [`link_lanes4`](Self::link_lanes4) in `f32` lanes.
    #[inline(always)]
    fn link_lanes8(&self, nodes: &[NodeId; 8], count: usize, bit: u8) -> m256 {
        let mut on = [0.0; 8];
        for j in 0..count {
            if self.links[nodes[j]] & bit != 0 {
                on[j] = f32::from_bits(u32::MAX);
            }
        }
        m256::from_array(on)
    }

    /// The nodes `first + step · j` of `count ≥ 1` lanes, the last repeated in the others.
    #[inline(always)]
    fn lane_nodes<const N: usize>(first: NodeId, step: usize, count: usize) -> [NodeId; N] {
        let mut nodes = [first; N];
        for (j, m) in nodes.iter_mut().enumerate() {
            *m = first + step * j.min(count - 1);
        }
        nodes
    }

    /// Readies `ring` for a sweep in `f64` lanes from `start` (at a sweep's first piece).
    pub(super) fn begin_wraps4(&self, ring: &mut WrapRing<f64>, start: NodeId) {
        ring.begin::<4>(self, start);
    }

    /// Readies `ring` for a sweep in `f32` lanes from `start` (at a sweep's first piece).
    pub(super) fn begin_wraps8(&self, ring: &mut WrapRing<f32>, start: NodeId) {
        ring.begin::<8>(self, start);
    }

    /// Computes the planes that the four nodes from `n` reach into (module docs), if not
    /// yet in `ring`.
    #[inline(always)]
    pub(super) fn wraps_ahead4<const MASKED: bool>(
        &self,
        ring: &mut WrapRing<f64>,
        (k, x): (&Coefficients<m256d>, &[f64]),
        n: NodeId,
    ) {
        while n + 4 > ring.limit {
            self.wrap_plane4::<MASKED>(ring, k, x);
        }
    }

    /// Adds the shares of the wrap beams at the sweep's current four nodes (their links word
    /// `links`; their planes computed by [`wraps_ahead4`](Self::wraps_ahead4)) to their
    /// sums `acc`, `x` wrap then `y` wrap, and moves the ring on.
    #[inline(always)]
    pub(super) fn wrap_four(ring: &mut WrapRing<f64>, links: i32, acc: &mut Nodes4) {
        let at = ring.advance::<4>();
        let row = ring.row();
        let load = |v: &[f64]| -> Nodes4 {
            std::array::from_fn(|c| {
                load_unaligned_m256d(v[c * row + at..][..4].try_into().expect("four"))
            })
        };
        let links = links as u32 as u64;
        if links & every_byte::<4>(WRAP_X) != 0 {
            add_to(acc, &load(&ring.x));
        }
        if links & every_byte::<4>(WRAP_Y) != 0 {
            add_to(acc, &load(&ring.y));
        }
    }

    /// The displacements of the four `nodes` (node-major `x`), masked by their free DOFs
    /// when `MASKED`.
    fn gather4<const MASKED: bool>(&self, x: &[f64], nodes: &[NodeId; 4]) -> Nodes4 {
        let mut four = [0.0; 24];
        let mut free = [0; 4];
        for j in 0..4 {
            let m = nodes[j];
            four[6 * j..6 * j + 6].copy_from_slice(&x[6 * m..6 * m + 6]);
            free[j] = self.free[m];
        }
        let v = nodes_f64x4::transpose_in(&four);
        if MASKED {
            nodes_f64x4::mask_free(v, i32::from_le_bytes(free))
        } else {
            v
        }
    }

    /// The wrap beams of plane `ring.next` into `ring` in `f64`, four at a time.
    #[inline(never)]
    fn wrap_plane4<const MASKED: bool>(
        &self,
        ring: &mut WrapRing<f64>,
        k: &Coefficients<m256d>,
        x: &[f64],
    ) {
        let l = self.lattice.size();
        let (z, sz) = (ring.next, l * l);
        let (n0, half, row) = (z * sz, (z % 2) * sz, ring.row());
        let lanes = |v: m256d| v.to_array();
        for i in (0..l).step_by(4) {
            let count = (l - i).min(4);
            // X wraps of the rows `i ..`: lower ends at x = L−1, upper ends at x = 0
            let upper = Self::lane_nodes::<4>(n0 + i * l, l, count);
            let lower = Self::lane_nodes::<4>(n0 + i * l + l - 1, l, count);
            let on = self.link_lanes4(&upper, count, WRAP_X);
            let (lo, hi) = forces::<0, _>(
                k,
                &self.gather4::<MASKED>(x, &lower),
                &self.gather4::<MASKED>(x, &upper),
                on,
            );
            let p = half + i * l;
            WrapRing::scatter(&mut ring.x, row, (p, l), (&hi, lanes), count);
            WrapRing::scatter(&mut ring.x, row, (p + l - 1, l), (&lo, lanes), count);
            // Y wraps of the columns `i ..`: lower ends at y = L−1, upper ends at y = 0,
            // consecutive nodes
            let upper = Self::lane_nodes::<4>(n0 + i, 1, count);
            let lower = Self::lane_nodes::<4>(n0 + i + sz - l, 1, count);
            let on = self.link_lanes4(&upper, count, WRAP_Y);
            let p = half + i;
            if count == 4 {
                let (lo, hi) = forces::<1, _>(
                    k,
                    &self.nodes4::<MASKED, false>(x, lower[0]),
                    &self.nodes4::<MASKED, false>(x, upper[0]),
                    on,
                );
                for c in 0..6 {
                    let to = &mut ring.y[c * row..][..row];
                    store_unaligned_m256d((&mut to[p..p + 4]).try_into().expect("4"), hi[c]);
                    let q = p + sz - l;
                    store_unaligned_m256d((&mut to[q..q + 4]).try_into().expect("4"), lo[c]);
                }
            } else {
                let (lo, hi) = forces::<1, _>(
                    k,
                    &self.gather4::<MASKED>(x, &lower),
                    &self.gather4::<MASKED>(x, &upper),
                    on,
                );
                WrapRing::scatter(&mut ring.y, row, (p, 1), (&hi, lanes), count);
                WrapRing::scatter(&mut ring.y, row, (p + sz - l, 1), (&lo, lanes), count);
            }
        }
        if z % 2 == 0 {
            ring.mirror::<4>();
        }
        ring.computed(l);
    }

    /// [`wraps_ahead4`](Self::wraps_ahead4) for groups of eight of an `f32` sweep
    /// (`x` one slice per component).
    #[inline(always)]
    pub(super) fn wraps_ahead8(
        &self,
        ring: &mut WrapRing<f32>,
        (k, x): (&Coefficients<m256>, &[&[f32]; 6]),
        n: NodeId,
    ) {
        if n + 8 > ring.limit {
            self.wrap_planes8(ring, (k, x), n);
        }
    }

    /// [`wraps_ahead8`](Self::wraps_ahead8) out of line.
    #[cold]
    #[inline(never)]
    fn wrap_planes8(
        &self,
        ring: &mut WrapRing<f32>,
        (k, x): (&Coefficients<m256>, &[&[f32]; 6]),
        n: NodeId,
    ) {
        while n + 8 > ring.limit {
            self.wrap_plane8(ring, k, x);
        }
    }

    /// [`wrap_four`](Self::wrap_four) for the eight nodes of an `f32` sweep.
    #[inline(always)]
    pub(super) fn wrap_eight(ring: &mut WrapRing<f32>, links: u64, acc: &mut Nodes8) {
        let at = ring.advance::<8>();
        let row = ring.row();
        let load = |v: &[f32]| -> Nodes8 {
            std::array::from_fn(|c| {
                load_unaligned_m256(v[c * row + at..][..8].try_into().expect("eight"))
            })
        };
        if links & every_byte::<8>(WRAP_X) != 0 {
            add_to(acc, &load(&ring.x));
        }
        if links & every_byte::<8>(WRAP_Y) != 0 {
            add_to(acc, &load(&ring.y));
        }
    }

    /// The masked displacements of the eight `nodes`, from the component-major `x`.
    fn gather8(&self, x: &[&[f32]; 6], nodes: &[NodeId; 8]) -> Nodes8 {
        let mut lanes = [[0.0; 8]; 6];
        let mut free = [0; 8];
        for j in 0..8 {
            let m = nodes[j];
            for c in 0..6 {
                lanes[c][j] = x[c][m];
            }
            free[j] = self.free[m];
        }
        let mut v = [m256::default(); 6];
        for c in 0..6 {
            v[c] = m256::from_array(lanes[c]);
        }
        nodes_f32x8::mask_free(v, u64::from_le_bytes(free))
    }

    /// The masked displacements of the eight consecutive nodes from `first` (all in the
    /// lattice), from the component-major `x`.
    fn consecutive8(&self, x: &[&[f32]; 6], first: NodeId) -> Nodes8 {
        let v = std::array::from_fn(|c| nodes_f32x8::load(&x[c][first..]));
        let free = u64::from_le_bytes(self.free[first..first + 8].try_into().expect("8"));
        nodes_f32x8::mask_free(v, free)
    }

    /// The wrap beams of plane `ring.next` into `ring` in `f32`, eight at a time.
    #[inline(always)]
    fn wrap_plane8(&self, ring: &mut WrapRing<f32>, k: &Coefficients<m256>, x: &[&[f32]; 6]) {
        let l = self.lattice.size();
        let (z, sz) = (ring.next, l * l);
        let (n0, half, row) = (z * sz, (z % 2) * sz, ring.row());
        let lanes = |v: m256| v.to_array();
        for i in (0..l).step_by(8) {
            let count = (l - i).min(8);
            // X wraps of the rows `i ..`: lower ends at x = L−1, upper ends at x = 0
            let upper = Self::lane_nodes::<8>(n0 + i * l, l, count);
            let lower = Self::lane_nodes::<8>(n0 + i * l + l - 1, l, count);
            let on = self.link_lanes8(&upper, count, WRAP_X);
            let (lo, hi) =
                forces::<0, _>(k, &self.gather8(x, &lower), &self.gather8(x, &upper), on);
            let p = half + i * l;
            WrapRing::scatter(&mut ring.x, row, (p, l), (&hi, lanes), count);
            WrapRing::scatter(&mut ring.x, row, (p + l - 1, l), (&lo, lanes), count);
            // Y wraps of the columns `i ..`: lower ends at y = L−1, upper ends at y = 0,
            // consecutive nodes
            let upper = Self::lane_nodes::<8>(n0 + i, 1, count);
            let lower = Self::lane_nodes::<8>(n0 + i + sz - l, 1, count);
            let on = self.link_lanes8(&upper, count, WRAP_Y);
            let p = half + i;
            if count == 8 {
                let (lo, hi) = forces::<1, _>(
                    k,
                    &self.consecutive8(x, lower[0]),
                    &self.consecutive8(x, upper[0]),
                    on,
                );
                for c in 0..6 {
                    let to = &mut ring.y[c * row..][..row];
                    nodes_f32x8::store(&mut to[p..], hi[c]);
                    nodes_f32x8::store(&mut to[p + sz - l..], lo[c]);
                }
            } else {
                let (lo, hi) =
                    forces::<1, _>(k, &self.gather8(x, &lower), &self.gather8(x, &upper), on);
                WrapRing::scatter(&mut ring.y, row, (p, 1), (&hi, lanes), count);
                WrapRing::scatter(&mut ring.y, row, (p + sz - l, 1), (&lo, lanes), count);
            }
        }
        if z % 2 == 0 {
            ring.mirror::<8>();
        }
        ring.computed(l);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_byte_has_the_bit_in_each_of_the_lanes_bytes() {
        assert_eq!(every_byte::<4>(WRAP_X), 0x4040_4040);
        assert_eq!(every_byte::<8>(WRAP_Y), 0x8080_8080_8080_8080);
    }
}
