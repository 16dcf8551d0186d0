//! The constrained product in `f32`, eight nodes at a time in 256-bit registers
//! (AVX2; compiled only where the build targets it, as `.cargo/config.toml` does): the
//! [`OperatorF32`] of the V-cycle's fine level.
//!
//! The same sweep as the four-lane one (`sweep_f64x4`), in `f32`: each beam once, at its lower
//! node, the upper node's share passed on; the element coefficients rounded to `f32` once, and
//! every lane does the multiplications and additions of [`end_forces`](crate::end_forces) in
//! the same order, each row summed as `0 + x₊ + x₋ + y₊ + y₋ + z₊ + z₋`. Vectors are
//! component-major ([`solver::stride_f32`]), so component `c` of the eight nodes
//! `n .. n + 8` (lane `i` = node `n + i`, `n` a multiple of 8) is one plain load, and so are
//! those of their neighbours `n + s ..` along each axis: no transposes. A broken beam is
//! computed all the same and its forces cleared (a bitwise AND with its link mask).
//!
//! The upper ends' shares: along `x` those of the group itself shifted by one lane (a
//! `vpermps`), lane 0 from the previous group; along `y` and `z` a ring per axis, per
//! component a flat array of `R + 8` numbers (`R ≥ stride + 8`, a multiple of 8), a group's
//! shares stored at `k mod R` (`k` its place in the sweep) and mirrored at `R ..` when at 0,
//! so that the eight shares one stride below are one unaligned load that never wraps. Lanes
//! whose lower node lies before the sweep's start compute that beam afresh from the same two
//! displacements, so every row has the same bits however the nodes are split into sweeps, and
//! a sweep never reads the displacements of a node before its own group (what
//! [streaming](OperatorF32::apply_f32_streamed) relies on). The first plane of a sweep,
//! the groups whose neighbours may lie past the lattice and the last group take the careful
//! path (`EDGE`: loads lane by lane, zeros past the last node), every other group the
//! straight one. Padding lanes come out zero (no free DOF: their row is their `x`, zero).
//!
//! Wrap beams (periodic sides) are computed a z plane at a time in eight lanes and added to
//! each group's sums after its own beams, each row as `sweep + x wrap + y wrap`
//! (`wrap_planes`; `super` module docs, "Periodic sides"); a lattice without them runs the
//! groups without that step (`WRAP = false`).

use rayon::prelude::*;
use safe_arch::{
    blend_m256, blend_varying_m256, load_unaligned_m256, m256, m256i, shuffle_av_f32_all_m256,
    store_unaligned_m256, zeroed_m256,
};
use solver::{OperatorF32, PieceF32, stride_f32};

use lattice::NodeId;

use super::end_forces_wide::{Coefficients, add_to, forces};
use super::nodes_f32x8::{
    ALL_FREE8, LANES, Nodes8, V, bit_mask, lane_bytes, load, mask_free, store,
};
use super::wrap_planes::WrapRing;
use super::{LatticeOperator, MIN_SWEEP_NODES, RINGS, STREAM_NODES};

/// The shares an `f32` sweep passes on (see the module documentation).
#[derive(Debug, Default)]
pub(super) struct RingsF32x8 {
    /// The previous group's `+x` upper-end forces, shifted up by one lane (lane 0 = its last).
    carry: Nodes8,
    /// Along `y` and `z`: per component `R + 8` numbers.
    ring: [Vec<f32>; 2],
    /// Along `y` and `z`: `R`.
    len: [usize; 2],
    /// Along `y` and `z`: where the next piece of the sweep goes on (`Ring::at`, `Ring::below`).
    next: [(usize, usize); 2],
    /// The wrap beams' shares (periodic sides).
    wrap: WrapRing<f32>,
}

impl RingsF32x8 {
    /// Rings long enough for the strides (`≥ 8`).
    fn fit(&mut self, strides: [usize; 2]) {
        for a in 0..2 {
            let len = (strides[a] + LANES).next_multiple_of(LANES);
            if self.len[a] != len {
                self.len[a] = len;
                self.ring[a] = vec![0.0; 6 * (len + LANES)];
            }
        }
    }
}

/// The eight nodes from `first` of the component-major `x` (one slice per component), zeros
/// for the nodes outside `range`.
#[cold]
#[inline(never)]
fn nodes8_in(x: &[&[f32]; 6], first: isize, range: std::ops::Range<usize>) -> Nodes8 {
    let mut lanes = [[0.0; LANES]; 6];
    for i in 0..LANES {
        if let Ok(m) = usize::try_from(first + i as isize)
            && range.contains(&m)
        {
            for (lane, xc) in lanes.iter_mut().zip(x) {
                lane[i] = xc[m];
            }
        }
    }
    lanes.map(m256::from_array)
}

/// The bytes of the eight nodes from `first` in `bytes` as one word, `0` for the nodes outside
/// `range`.
#[cold]
#[inline(never)]
fn word_in(bytes: &[u8], first: isize, range: std::ops::Range<usize>) -> u64 {
    u64::from_le_bytes(std::array::from_fn(|i| {
        usize::try_from(first + i as isize)
            .ok()
            .filter(|m| range.contains(m))
            .map_or(0, |m| bytes[m])
    }))
}

/// `b` in the lanes `i < count`, `a` in the others.
#[inline(always)]
fn first_lanes(a: &Nodes8, b: &Nodes8, count: usize) -> Nodes8 {
    let lanes = m256::from_array(std::array::from_fn(|i| {
        if i < count {
            f32::from_bits(u32::MAX)
        } else {
            0.0
        }
    }));
    std::array::from_fn(|c| blend_varying_m256(a[c], b[c], lanes))
}

/// The state of one `f32` sweep.
struct Sweep<'a> {
    k: &'a Coefficients<V>,
    /// `x`, one slice of `stride` numbers per component.
    x: [&'a [f32]; 6],
    /// The sweep's first node.
    start: NodeId,
    /// The wrap beams' shares (periodic sides).
    wrap: &'a mut WrapRing<f32>,
    /// See [`RingsF32x8::carry`].
    carry: Nodes8,
    /// Along `y` and `z`.
    rings: [Ring<'a>; 2],
}

/// One axis's ring of an `f32` sweep (see the module documentation).
struct Ring<'a> {
    /// Per component `len + 8` numbers.
    data: &'a mut [f32],
    /// `R`.
    len: usize,
    /// Where the current group's shares go (`k mod R`).
    at: usize,
    /// Where the shares of the nodes one stride below the current group are (`(k − s) mod R`).
    below: usize,
}

impl Ring<'_> {
    /// The upper-end forces waiting for the current eight nodes (those of their lower nodes
    /// if these were swept).
    #[inline(always)]
    fn below(&self) -> Nodes8 {
        let row = self.len + LANES;
        std::array::from_fn(|c| load(&self.data[c * row + self.below..]))
    }

    /// Leaves `hi` for the nodes one stride above and moves on by eight nodes.
    #[inline(always)]
    fn push(&mut self, hi: &Nodes8) {
        let row = self.len + LANES;
        for (c, &v) in hi.iter().enumerate() {
            store(&mut self.data[c * row + self.at..], v);
        }
        if self.at == 0 {
            for (c, &v) in hi.iter().enumerate() {
                store(&mut self.data[c * row + self.len..], v);
            }
        }
        self.at += LANES;
        if self.at == self.len {
            self.at = 0;
        }
        self.below += LANES;
        if self.below >= self.len {
            self.below -= self.len;
        }
    }
}

impl LatticeOperator {
    /// Whether the `f32` product is compiled in and fits the lattice (`L ≥ 8`).
    pub(super) fn has_f32(&self) -> bool {
        self.lattice.size() >= LANES
    }

    /// The bytes of nodes `first .. first + 8` in `bytes` as one word, `0` for the nodes
    /// past the lattice.
    #[inline(always)]
    fn word8<const EDGE: bool>(&self, bytes: &[u8], first: NodeId) -> u64 {
        let total = self.lattice.node_count();
        if !EDGE || first + LANES <= total {
            u64::from_le_bytes(bytes[first..first + LANES].try_into().expect("8"))
        } else {
            word_in(bytes, first as isize, 0..total)
        }
    }

    /// The displacements of nodes `first .. first + 8` (zeros for nodes past the lattice).
    #[inline(always)]
    fn nodes8<const EDGE: bool>(&self, x: &[&[f32]; 6], first: NodeId) -> Nodes8 {
        let total = self.lattice.node_count();
        if !EDGE || first + LANES <= total {
            std::array::from_fn(|c| load(&x[c][first..]))
        } else {
            nodes8_in(x, first as isize, 0..total)
        }
    }

    /// [`nodes8`](Self::nodes8) masked by the nodes' free DOFs.
    #[inline(always)]
    fn masked8<const EDGE: bool>(&self, x: &[&[f32]; 6], first: NodeId) -> Nodes8 {
        mask_free(
            self.nodes8::<EDGE>(x, first),
            self.word8::<EDGE>(&self.free, first),
        )
    }

    /// `down` (the upper-end forces at nodes `n .. n + 8` of their `−A` beams, the `kk`-th of
    /// the sweep, `kk < stride`) with those of the lanes whose lower node lies before the
    /// sweep's start computed afresh (rare: kept out of line).
    #[inline(never)]
    fn fresh_down_f32<const A: usize>(
        &self,
        sweep: &Sweep<'_>,
        (kk, n): (usize, NodeId),
        xn: &Nodes8,
        links: u64,
        down: &Nodes8,
    ) -> Nodes8 {
        let s = self.strides[A];
        if links & u64::from_le_bytes([2 << (2 * A); 8]) == 0 {
            // none of the eight has a `−A` beam (a lattice face)
            return first_lanes(down, &[zeroed_m256(); 6], s - kk);
        }
        let first = n as isize - s as isize;
        let before = 0..sweep.start;
        let below = mask_free(
            nodes8_in(&sweep.x, first, before.clone()),
            word_in(&self.free, first, before),
        );
        let links = bit_mask(lane_bytes(links), 2 << (2 * A));
        let fresh = forces::<A, _>(sweep.k, &below, xn, links).1;
        first_lanes(down, &fresh, s - kk)
    }

    /// Rows of the constrained product in `f32`, in one sweep over consecutive
    /// nodes from `start` (a multiple of 8), or a part of it: `out` (one slice per component,
    /// all of one length) receives the rows of the sweep's nodes `from .. from + len` (`from`
    /// a multiple of 8; a sweep in parts continues with the same `rings`, its parts in order,
    /// all but the last a multiple of 8 long). Rows of padding nodes past the lattice are
    /// zero. Reads `x` (component-major, [`stride_f32`]) of no node before the part's
    /// first but those before `start`.
    pub(super) fn sweep_f32(
        &self,
        start: NodeId,
        from: usize,
        x: &[f32],
        out: [&mut [f32]; 6],
        rings: &mut RingsF32x8,
    ) {
        let [_, sy, sz] = self.strides;
        let total = self.lattice.node_count();
        let stride = stride_f32(total);
        debug_assert!(
            start.is_multiple_of(LANES) && from.is_multiple_of(LANES) && sy >= LANES,
            "sweep_f32x8: misaligned sweep or tiny lattice"
        );
        assert_eq!(x.len(), 6 * stride, "x has the wrong length");
        rings.fit([sy, sz]);
        let k = Coefficients::new(&self.k);
        let RingsF32x8 {
            carry,
            ring,
            len,
            next,
            wrap,
        } = rings;
        if from == 0 {
            *next = [(0, len[0] - sy), (0, len[1] - sz)];
            self.begin_wraps8(wrap, start);
        }
        let [ring_y, ring_z] = ring;
        let mut xs = x.chunks_exact(stride);
        let mut sweep = Sweep {
            k: &k,
            x: std::array::from_fn(|_| xs.next().expect("six components")),
            start,
            wrap,
            carry: *carry,
            rings: [
                Ring {
                    data: ring_y,
                    len: len[0],
                    at: next[0].0,
                    below: next[0].1,
                },
                Ring {
                    data: ring_z,
                    len: len[1],
                    at: next[1].0,
                    below: next[1].1,
                },
            ],
        };
        let mut out = out;
        assert!(
            out.iter().all(|o| o.len() == out[0].len()),
            "components of different lengths"
        );
        if self.lattice.sides().is_periodic() {
            self.groups8::<true>(&mut sweep, (start, from), &mut out);
        } else {
            self.groups8::<false>(&mut sweep, (start, from), &mut out);
        }
        *carry = sweep.carry;
        *next = sweep.rings.map(|r| (r.at, r.below));
    }

    /// The groups of eight of [`sweep_f32`](Self::sweep_f32)'s part `from ..` (the
    /// sweep from `start`), into `out`; `WRAP` for a lattice with wrap beams.
    fn groups8<const WRAP: bool>(
        &self,
        sweep: &mut Sweep<'_>,
        (start, from): (NodeId, usize),
        out: &mut [&mut [f32]; 6],
    ) {
        let sz = self.strides[2];
        let total = self.lattice.node_count();
        let rows = out[0].len();
        let groups = rows.div_ceil(LANES);
        let mut j = 0;
        while j < groups {
            let kk = from + LANES * j;
            let n = start + kk;
            // the first plane of a sweep may need beams from before it, the last ones look
            // past the lattice's end, the last eight nodes may be fewer; the groups between
            // go straight, as one run
            let run = if kk < sz || n + sz + LANES > total {
                0
            } else {
                ((total - sz - LANES - n) / LANES + 1).min(rows / LANES - j)
            };
            if run > 0 {
                self.straight_run::<WRAP>(sweep, (kk, n), run, out, LANES * j);
                j += run;
                continue;
            }
            if WRAP {
                self.wraps_ahead8(sweep.wrap, (sweep.k, &sweep.x), n);
            }
            let x = sweep.x;
            let v = self.eight_nodes::<true, WRAP>(sweep, (kk, n), &Edge { op: self, x, n });
            let at = LANES * j;
            if at + LANES <= rows {
                for (y, v) in out.iter_mut().zip(v) {
                    store(&mut y[at..], v);
                }
            } else {
                for (y, v) in out.iter_mut().zip(v) {
                    y[at..].copy_from_slice(&v.to_array()[..rows - at]);
                }
            }
            j += 1;
        }
    }

    /// The rows of the eight nodes from `n`, the `kk`-th of the sweep; `EDGE` for nodes that
    /// may need beams from before the sweep or nodes past the lattice's end; `WRAP` adds the
    /// wrap beams' shares (`wrap_planes`).
    #[inline(always)]
    fn eight_nodes<const EDGE: bool, const WRAP: bool>(
        &self,
        sweep: &mut Sweep<'_>,
        (kk, n): (usize, NodeId),
        src: &impl Source,
    ) -> Nodes8 {
        let k = sweep.k;
        let (raw, free, links) = src.own();
        let xn = mask_free(raw, free);
        let link_bytes = lane_bytes(links);
        let mut acc = [zeroed_m256(); 6];
        // x: the upper ends of the group's beams, shifted by one lane, lane 0 from the last
        let up = src.up(0);
        let (lo, hi) = forces::<0, _>(k, &xn, &up, bit_mask(link_bytes, 1));
        add_to(&mut acc, &lo);
        let rotate = m256i::from([7, 0, 1, 2, 3, 4, 5, 6]);
        let shifted: Nodes8 = std::array::from_fn(|c| shuffle_av_f32_all_m256(hi[c], rotate));
        let mut down: Nodes8 = std::array::from_fn(|c| blend_m256::<1>(shifted[c], sweep.carry[c]));
        if EDGE && kk == 0 {
            down = self.fresh_down_f32::<0>(sweep, (kk, n), &xn, links, &down);
        }
        add_to(&mut acc, &down);
        sweep.carry = shifted;
        let up = src.up(1);
        self.ring_axis_f32::<1, EDGE>(sweep, (kk, n), (&xn, &up), links, &mut acc);
        let up = src.up(2);
        self.ring_axis_f32::<2, EDGE>(sweep, (kk, n), (&xn, &up), links, &mut acc);
        if WRAP {
            Self::wrap_eight(sweep.wrap, links, &mut acc);
        }
        if free == ALL_FREE8 {
            acc
        } else {
            let free = lane_bytes(free);
            std::array::from_fn(|c| blend_varying_m256(raw[c], acc[c], bit_mask(free, 1 << c)))
        }
    }

    /// Adds the forces of the `±A` beams (`A` = 1 or 2) at the eight nodes from `n` (the
    /// `kk`-th of the sweep): the `+A` beams computed now, their upper ends' share put in the
    /// ring, the `−A` beams' share taken from it (or computed afresh for lower nodes before
    /// the sweep).
    #[inline(always)]
    fn ring_axis_f32<const A: usize, const EDGE: bool>(
        &self,
        sweep: &mut Sweep<'_>,
        (kk, n): (usize, NodeId),
        (xn, up): (&Nodes8, &Nodes8),
        links: u64,
        acc: &mut Nodes8,
    ) {
        let s = self.strides[A];
        let (lo, hi) = forces::<A, _>(sweep.k, xn, up, bit_mask(lane_bytes(links), 1 << (2 * A)));
        add_to(acc, &lo);
        let mut down = sweep.rings[A - 1].below();
        if EDGE && kk < s {
            down = self.fresh_down_f32::<A>(sweep, (kk, n), xn, links, &down);
        }
        add_to(acc, &down);
        sweep.rings[A - 1].push(&hi);
    }
}

/// Where a group's displacements and bytes come from.
trait Source {
    /// The group's displacements (not masked), free word and links word.
    fn own(&self) -> (Nodes8, u64, u64);
    /// The masked displacements of the nodes one stride above along axis `a`.
    fn up(&self, a: usize) -> Nodes8;
}

/// A group on the careful path: loads lane by lane where they reach past the lattice.
struct Edge<'a> {
    op: &'a LatticeOperator,
    x: [&'a [f32]; 6],
    n: NodeId,
}

impl Source for Edge<'_> {
    #[inline(always)]
    fn own(&self) -> (Nodes8, u64, u64) {
        let op = self.op;
        (
            op.nodes8::<true>(&self.x, self.n),
            op.word8::<true>(&op.free, self.n),
            op.word8::<true>(&op.links, self.n),
        )
    }

    #[inline(always)]
    fn up(&self, a: usize) -> Nodes8 {
        self.op
            .masked8::<true>(&self.x, self.n + self.op.strides[a])
    }
}

/// A group on the straight path: per component its own eight numbers and those one stride
/// above along each axis (`[own, +x, +y, +z]`), and the free bytes of the same nodes.
struct Straight<'a> {
    x: [[&'a [f32; LANES]; 4]; 6],
    free: [&'a [u8; LANES]; 4],
    links: &'a [u8; LANES],
}

impl Straight<'_> {
    #[inline(always)]
    fn nodes(&self, which: usize) -> Nodes8 {
        std::array::from_fn(|c| load_unaligned_m256(self.x[c][which]))
    }
}

impl Source for Straight<'_> {
    #[inline(always)]
    fn own(&self) -> (Nodes8, u64, u64) {
        (
            self.nodes(0),
            u64::from_le_bytes(*self.free[0]),
            u64::from_le_bytes(*self.links),
        )
    }

    #[inline(always)]
    fn up(&self, a: usize) -> Nodes8 {
        mask_free(self.nodes(1 + a), u64::from_le_bytes(*self.free[1 + a]))
    }
}

/// The first `len` whole groups of eight of `s` from its entry `from`.
#[inline(always)]
fn groups_of<T>(s: &[T], from: usize, len: usize) -> std::slice::Iter<'_, [T; LANES]> {
    s[from..].as_chunks::<LANES>().0[..len].iter()
}

/// The first `len` whole groups of eight of `s`.
#[inline(always)]
fn groups_of_mut(s: &mut [f32], len: usize) -> std::slice::IterMut<'_, [f32; LANES]> {
    s.as_chunks_mut::<LANES>().0[..len].iter_mut()
}

impl LatticeOperator {
    /// `run` groups on the straight path from node `n` (the `kk`-th of the sweep), their rows
    /// into `out` from entry `at`. The groups' slices are zipped, so that the loads need no
    /// bounds checks.
    fn straight_run<const WRAP: bool>(
        &self,
        sweep: &mut Sweep<'_>,
        (kk, n): (usize, NodeId),
        run: usize,
        out: &mut [&mut [f32]; 6],
        at: usize,
    ) {
        use std::iter::zip;
        let x = sweep.x;
        let [_, sy, sz] = self.strides;
        let comp = |c: usize| {
            let g = |m: usize| groups_of(x[c], m, run);
            zip(zip(g(n), g(n + 1)), zip(g(n + sy), g(n + sz)))
        };
        let xs = zip(
            zip(zip(comp(0), comp(1)), zip(comp(2), comp(3))),
            zip(comp(4), comp(5)),
        );
        let free = |m: usize| groups_of(&self.free, m, run);
        let bytes = zip(
            zip(free(n), free(n + 1)),
            zip(
                zip(free(n + sy), free(n + sz)),
                groups_of(&self.links, n, run),
            ),
        );
        let [o0, o1, o2, o3, o4, o5] = out.each_mut().map(|o| &mut o[at..]);
        let o = |o| groups_of_mut(o, run);
        let outs = zip(zip(zip(o(o0), o(o1)), zip(o(o2), o(o3))), zip(o(o4), o(o5)));
        let four = |((a, b), (c, d))| [a, b, c, d];
        for (i, ((xs, bytes), outs)) in zip(zip(xs, bytes), outs).enumerate() {
            let (((x0, x1), (x2, x3)), (x4, x5)) = xs;
            let ((f0, f1), ((f2, f3), links)) = bytes;
            let group = Straight {
                x: [four(x0), four(x1), four(x2), four(x3), four(x4), four(x5)],
                free: [f0, f1, f2, f3],
                links,
            };
            let d = LANES * i;
            if WRAP {
                self.wraps_ahead8(sweep.wrap, (sweep.k, &sweep.x), n + d);
            }
            let v = self.eight_nodes::<false, WRAP>(sweep, (kk + d, n + d), &group);
            let (((y0, y1), (y2, y3)), (y4, y5)) = outs;
            for (y, v) in [y0, y1, y2, y3, y4, y5].into_iter().zip(v) {
                store_unaligned_m256(y, v);
            }
        }
    }
}

/// The six components of an `f32` vector of `stride` numbers per component.
fn components(v: &mut [f32], stride: usize) -> [&mut [f32]; 6] {
    assert_eq!(v.len(), 6 * stride, "vector of the wrong length");
    let mut it = v.chunks_exact_mut(stride);
    std::array::from_fn(|_| it.next().expect("six components"))
}

impl OperatorF32 for LatticeOperator {
    fn blocks(&self) -> usize {
        self.lattice.node_count()
    }

    /// Sweeps of whole z planes (rounded up to whole groups of 8 nodes) in parallel, one sweep
    /// on one thread; the same bits either way.
    fn apply_f32(&self, x: &[f32], y: &mut [f32]) {
        let total = self.lattice.node_count();
        let stride = stride_f32(total);
        assert_eq!(x.len(), 6 * stride, "x has the wrong length");
        let sz = self.strides[2];
        let l = self.lattice.size();
        let planes = if rayon::current_num_threads() == 1 {
            l
        } else {
            l.div_ceil(4).max(MIN_SWEEP_NODES.div_ceil(sz))
        };
        let chunk = (planes * sz).next_multiple_of(LANES);
        // the sweeps write the groups of the lattice's nodes; the padding past them is zero
        let [y0, y1, y2, y3, y4, y5] = components(y, stride).map(|c| {
            let (rows, padding) = c.split_at_mut(total.next_multiple_of(LANES));
            padding.fill(0.0);
            rows
        });
        (
            y0.par_chunks_mut(chunk),
            y1.par_chunks_mut(chunk),
            y2.par_chunks_mut(chunk),
            y3.par_chunks_mut(chunk),
            y4.par_chunks_mut(chunk),
            y5.par_chunks_mut(chunk),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(ci, (y0, y1, y2, y3, y4, y5))| {
                RINGS.with_borrow_mut(|rings| {
                    let out = [y0, y1, y2, y3, y4, y5];
                    self.sweep_f32(ci * chunk, 0, x, out, &mut rings.f32x8);
                });
            });
    }

    /// One sweep over all nodes, handed out 64 nodes at a time: a node's displacements are
    /// read at its own group and by the groups below it, never after (no sweep but the one
    /// from node 0, so no beam is computed afresh). Not on several threads.
    fn apply_f32_streamed(&self, x: &mut [f32], finish: &mut PieceF32<'_>) -> bool {
        if rayon::current_num_threads() > 1 {
            return false;
        }
        let total = self.lattice.node_count();
        assert_eq!(x.len(), 6 * stride_f32(total), "x has the wrong length");
        // out of the thread-local cell while `finish` runs, which may use it
        let mut rings = RINGS.with_borrow_mut(|r| std::mem::take(&mut r.f32x8));
        let mut rows = [0.0; 6 * STREAM_NODES];
        for from in (0..total).step_by(STREAM_NODES) {
            let end = (from + STREAM_NODES).min(total);
            let rows = &mut rows[..6 * (end - from)];
            self.sweep_f32(0, from, x, components(rows, end - from), &mut rings);
            finish(from..end, x, rows);
        }
        RINGS.with_borrow_mut(|r| r.f32x8 = rings);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operator::WRAP_X;
    use crate::operator::sweep_f64x4::tests::case_with;
    use crate::{ElementStiffness, element::global_component};
    use lattice::{IntactBeams, Lattice, Sides};
    use solver::{LinearOperator, to_f32};

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|a| a.to_bits()).collect()
    }

    /// The first entry where `a` and `b` differ in their bits: `(component, node, a, b)`.
    fn first_difference(a: &[f32], b: &[f32], stride: usize) -> Option<(usize, usize, f32, f32)> {
        assert_eq!(a.len(), b.len());
        (0..a.len())
            .find(|&i| a[i].to_bits() != b[i].to_bits())
            .map(|i| (i / stride, i % stride, a[i], b[i]))
    }

    /// [`end_forces`](crate::end_forces) in `f32`, turned to global components, one beam at a
    /// time: `(lower node's 6, upper node's 6)`.
    fn forces32(k: &ElementStiffness, a: usize, ui: &[f32; 6], uj: &[f32; 6]) -> [[f32; 6]; 2] {
        let (axial, torsion, transverse, coupling, own, far) = (
            k.axial as f32,
            k.torsion as f32,
            k.transverse as f32,
            k.coupling as f32,
            k.own_moment as f32,
            k.far_moment as f32,
        );
        let (c0, c1, c2) = (
            global_component(a, 0),
            global_component(a, 1),
            global_component(a, 2),
        );
        let du0 = ui[c0] - uj[c0];
        let dv = ui[c1] - uj[c1];
        let dw = ui[c2] - uj[c2];
        let twist = ui[3 + c0] - uj[3 + c0];
        let (rzi, rzj) = (ui[3 + c2], uj[3 + c2]);
        let (ryi, ryj) = (ui[3 + c1], uj[3 + c1]);
        let n1 = axial * du0;
        let vy1 = transverse * dv + coupling * (rzi + rzj);
        let vz1 = transverse * dw - coupling * (ryi + ryj);
        let t1 = torsion * twist;
        let my1 = -coupling * dw + own * ryi + far * ryj;
        let mz1 = coupling * dv + own * rzi + far * rzj;
        let my2 = -coupling * dw + far * ryi + own * ryj;
        let mz2 = coupling * dv + far * rzi + own * rzj;
        let mut f = [[0.0; 6]; 2];
        (f[0][c0], f[0][c1], f[0][c2]) = (n1, vy1, vz1);
        (f[0][3 + c0], f[0][3 + c1], f[0][3 + c2]) = (t1, my1, mz1);
        (f[1][c0], f[1][c1], f[1][c2]) = (-n1, -vy1, -vz1);
        (f[1][3 + c0], f[1][3 + c1], f[1][3 + c2]) = (-t1, my2, mz2);
        f
    }

    /// The `f32` product node by node, in plain scalar `f32` arithmetic, each row
    /// summed in the order of the module documentation: what the sweeps must give bit for bit.
    fn scalar_rows(op: &LatticeOperator, x: &[f32]) -> Vec<f32> {
        let total = op.lattice.node_count();
        let stride = stride_f32(total);
        let masked = |m: usize| -> [f32; 6] {
            std::array::from_fn(|c| {
                if op.free[m] & (1 << c) != 0 {
                    x[c * stride + m]
                } else {
                    0.0
                }
            })
        };
        let mut y = vec![0.0; 6 * stride];
        for n in 0..total {
            let xn = masked(n);
            let mut acc = [0.0f32; 6];
            for a in 0..3 {
                let s = op.strides[a];
                if op.links[n] & (1 << (2 * a)) != 0 {
                    let [lo, _] = forces32(&op.k, a, &xn, &masked(n + s));
                    acc.iter_mut().zip(lo).for_each(|(r, f)| *r += f);
                }
                if op.links[n] & (2 << (2 * a)) != 0 {
                    let [_, hi] = forces32(&op.k, a, &masked(n - s), &xn);
                    acc.iter_mut().zip(hi).for_each(|(r, f)| *r += f);
                }
            }
            // wrap beams (periodic sides) after the sweep, x then y (free DOFs: the others
            // take their `x` below)
            let l = op.lattice.size();
            for a in 0..2 {
                if op.links[n] & (WRAP_X << a) == 0 {
                    continue;
                }
                let (s, c) = (op.strides[a], (n / op.strides[a]) % l);
                let f = if c == 0 {
                    forces32(&op.k, a, &masked(n + (l - 1) * s), &xn)[1]
                } else {
                    forces32(&op.k, a, &xn, &masked(n - (l - 1) * s))[0]
                };
                acc.iter_mut().zip(f).for_each(|(r, f)| *r += f);
            }
            for (c, &r) in acc.iter().enumerate() {
                let free = op.free[n] & (1 << c) != 0;
                y[c * stride + n] = if free { r } else { x[c * stride + n] };
            }
        }
        y
    }

    /// A sweep from `start` over `nodes` nodes in parts of `piece`, with `rings`: its rows,
    /// component-major with stride `nodes`.
    fn swept(
        op: &LatticeOperator,
        x: &[f32],
        (start, nodes, piece): (usize, usize, usize),
        rings: &mut RingsF32x8,
    ) -> Vec<f32> {
        let mut y = vec![f32::NAN; 6 * nodes];
        let mut buf = vec![f32::NAN; 6 * piece];
        for from in (0..nodes).step_by(piece) {
            let len = piece.min(nodes - from);
            let rows = &mut buf[..6 * len];
            op.sweep_f32(start, from, x, components(rows, len), rings);
            for c in 0..6 {
                y[c * nodes + from..][..len].copy_from_slice(&rows[c * len..][..len]);
            }
        }
        y
    }

    /// The rows `start .. start + nodes` of a whole product `y`, component-major with stride
    /// `nodes`.
    fn rows_of(y: &[f32], stride: usize, start: usize, nodes: usize) -> Vec<f32> {
        (0..6)
            .flat_map(|c| y[c * stride + start..][..nodes].iter().copied())
            .collect()
    }

    fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }

    /// The product is the constrained `f64` one to `f32` accuracy; constrained DOFs and nodes
    /// without a free DOF give exactly their `x`, padding exactly zero.
    #[test]
    fn f32_product_is_the_f64_product_to_f32_accuracy() {
        let cases = [(8, 1), (9, 2), (12, 3), (13, 4), (16, 5)]
            .into_iter()
            .flat_map(|(l, seed)| Sides::ALL.map(|s| (l, seed, s)));
        for (l, seed, sides) in cases {
            let (op, x) = case_with(l, seed, sides);
            let total = l * l * l;
            let stride = stride_f32(total);
            let mut y64 = vec![0.0; x.len()];
            op.apply(&x, &mut y64);
            let xs = to_f32(&x);
            let mut ys = vec![f32::NAN; xs.len()];
            op.operator_f32().expect("L ≥ 8").apply_f32(&xs, &mut ys);
            let global = y64.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut worst = 0.0f64;
            for n in 0..total {
                let row = &y64[6 * n..6 * n + 6];
                let scale = row.iter().fold(1e-3 * global, |m, v| m.max(v.abs()));
                for c in 0..6 {
                    let got = ys[c * stride + n];
                    if op.free[n] & (1 << c) == 0 {
                        assert_eq!(
                            got.to_bits(),
                            xs[c * stride + n].to_bits(),
                            "L = {l}, node {n}, DOF {c} constrained"
                        );
                    } else {
                        let err = (f64::from(got) - row[c]).abs() / scale;
                        assert!(
                            err < 1e-5,
                            "L = {l}, node {n}, DOF {c}: {got} against {} (scale {scale})",
                            row[c]
                        );
                        worst = worst.max(err);
                    }
                }
            }
            assert!(
                worst > 0.0,
                "L = {l}: some rounding (the product really is in f32)"
            );
            for c in 0..6 {
                assert!(
                    ys[c * stride + total..(c + 1) * stride]
                        .iter()
                        .all(|&v| v.to_bits() == 0),
                    "L = {l}: padding"
                );
            }
        }
    }

    /// Every row has the bits of the scalar `f32` rows, whatever the split: one sweep or
    /// parallel ones on 2 and 3 threads, streamed, or sweeps from other starts in other
    /// pieces with stale rings; streaming never reads the `x` of a piece it has handed out.
    #[test]
    fn f32_rows_are_bit_identical_however_the_sweeps_are_split() {
        let mut stale = RingsF32x8::default();
        let cases = [(8, 11), (9, 12), (12, 13), (13, 14), (16, 15)]
            .into_iter()
            .flat_map(|(l, seed)| Sides::ALL.map(|s| (l, seed, s)));
        for (l, seed, sides) in cases {
            let (op, x) = case_with(l, seed, sides);
            let (_, other) = case_with(l, seed + 100, sides);
            let total = l * l * l;
            let stride = stride_f32(total);
            let (xs, other) = (to_f32(&x), to_f32(&other));
            let expected = scalar_rows(&op, &xs);
            for threads in [1, 2, 3] {
                let mut y = vec![f32::NAN; xs.len()];
                on_threads(threads, || {
                    // first another vector, so that nothing left over from `x` can pass
                    op.apply_f32(&other, &mut y);
                    op.apply_f32(&xs, &mut y);
                });
                assert_eq!(
                    first_difference(&y, &expected, stride),
                    None,
                    "L = {l}, {sides}, {threads} threads"
                );
            }
            // streamed, every handed-out piece of x overwritten
            let mut streamed = xs.clone();
            let mut y = vec![f32::NAN; xs.len()];
            let mut next = 0;
            let done = on_threads(1, || {
                op.apply_f32_streamed(&mut streamed, &mut |nodes, x, rows| {
                    assert_eq!(nodes.start, next, "pieces in order");
                    let len = nodes.len();
                    assert!(nodes.start % LANES == 0 && (len % LANES == 0 || nodes.end == total));
                    assert_eq!(rows.len(), 6 * len);
                    for c in 0..6 {
                        y[c * stride + nodes.start..][..len]
                            .copy_from_slice(&rows[c * len..][..len]);
                        x[c * stride + nodes.start..][..len].fill(f32::NAN);
                    }
                    next = nodes.end;
                })
            });
            assert!(done, "one thread streams");
            assert_eq!(next, total);
            for c in 0..6 {
                y[c * stride + total..(c + 1) * stride].fill(0.0);
            }
            assert_eq!(
                first_difference(&y, &expected, stride),
                None,
                "L = {l}, {sides}, streamed"
            );
            let mut untouched = xs.clone();
            assert!(!on_threads(2, || op
                .apply_f32_streamed(&mut untouched, &mut |_, _, _| panic!(
                    "called"
                ))));
            assert_eq!(bits(&untouched), bits(&xs));
            // sweeps from other starts (whole, in the middle of planes), in other pieces
            let sz = l * l;
            for start in [
                0,
                8,
                sz.next_multiple_of(8),
                (sz + l).next_multiple_of(8),
                3 * sz / 8 * 8,
            ] {
                for nodes in [total - start, (2 * sz + 5).min(total - start), 24] {
                    let nodes = if start + nodes < total {
                        nodes.next_multiple_of(8)
                    } else {
                        nodes
                    };
                    let nodes = nodes.min(total - start);
                    let want = rows_of(&expected, stride, start, nodes);
                    for piece in [8, 16, 64, nodes.next_multiple_of(8)] {
                        let got = swept(&op, &xs, (start, nodes, piece), &mut stale);
                        assert_eq!(
                            first_difference(&got, &want, nodes),
                            None,
                            "L = {l}, {sides}, start {start}, {nodes} nodes, pieces of {piece}"
                        );
                    }
                }
            }
        }
    }

    /// Below L = 8 there is no `f32` product (a y stride below one group).
    #[test]
    fn no_f32_product_below_eight() {
        for l in [2, 4, 7] {
            let lat = Lattice::new(l).unwrap();
            let op =
                LatticeOperator::new(&lat, &crate::BeamParams::default(), &IntactBeams::all(&lat))
                    .unwrap();
            assert!(op.operator_f32().is_none(), "L = {l}");
        }
        let lat = Lattice::new(8).unwrap();
        let op = LatticeOperator::new(&lat, &crate::BeamParams::default(), &IntactBeams::all(&lat))
            .unwrap();
        assert_eq!(op.operator_f32().map(OperatorF32::blocks), Some(512));
    }
}
