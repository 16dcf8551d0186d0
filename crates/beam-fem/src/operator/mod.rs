//! The matrix-free lattice operator: the fast `y = K_ff x` of the breaking loop.
//!
//! Every beam of one direction has the same element matrix, so nothing is stored per beam but
//! one bit: per node a byte of intact incident beams and a byte of free DOFs. `apply` sweeps
//! over the nodes in index order and computes each node's row from its own and its
//! neighbours' displacements with the few non-zero couplings of
//! [`end_forces`](crate::end_forces) (about a third of a dense 12×12): each beam once, at its
//! lower node, which passes the upper node's share on (a small ring per axis). Sweeps of whole
//! z planes run in parallel; every row is summed in a fixed order from the same numbers
//! however the sweeps are split, so the result is bit-identical for any number of threads.
//! Where the build targets AVX2 (as `.cargo/config.toml` does) and `L ≥ 4`, the sweep takes
//! four nodes at a time in 256-bit registers (`sweep_f64x4`): the same rows, bit for bit, and
//! faster the larger the lattice (`docs/benchmarks.md` 2c). Breaking a beam
//! clears two bits. On one thread the product can also be
//! [streamed](LinearOperator::apply_streamed): handed out 64 nodes at a time as the sweep
//! goes, for the V-cycle's smoother to consume while the vectors are in cache. Where the build
//! targets AVX2 and `L ≥ 8` it also has a
//! [`f32`](LinearOperator::operator_f32) product on component-major vectors
//! (`sweep_f32x8`: the same sweep in `f32`, eight nodes at a time, no transposes), for the
//! V-cycle's fine level; deterministic too, but not the rounded `f64` rows.
//!
//! # Periodic sides
//! With periodic sides ([`lattice::Sides::Periodic`]) the X and Y beams of the last column
//! wrap around to `x = 0` (`y = 0`). Their far node comes *before* them in the sweep, so the
//! sweeps leave them out of the beams they pass on: a wrap beam has a link bit of its own
//! (`WRAP_X`, `WRAP_Y`) at both ends, and its forces are added to the two rows after the
//! node's own beams, each row as `sweep + x wrap + y wrap`, the same operations on every
//! path. The node-by-node sweep adds them after each piece (`wrap_rows`): computed once, at
//! the wrap beam's node at `x = 0` (`y = 0`), the one met first, the other end's share
//! waiting in a slot until its turn (one slot along `x`, `L` along `y`); an end whose partner
//! lies before the sweep computes them afresh from the same two displacements. The sweeps in
//! lanes (`f64` and `f32`) compute a z plane's wrap beams in lanes when their groups first
//! reach into it and add the shares inside each group's sum (`wrap_planes`). Either way a
//! sweep never reads the displacements of a node it has handed out (streaming) and the rows
//! have the same bits however the sweeps are split, on every path alike (tested). The element
//! is that of every other X (Y) beam: the wrap is topological.
//!
//! As a [`LinearOperator`] it is the *constrained* operator: rows and columns of DOFs that are
//! not free (prescribed, or on floating nodes) are identity, so CG solves `K_ff u_f = b_f`
//! on the full-length vector without any re-assembly. [`Stiffness::apply_stiffness`] is the
//! plain `K`.
//!
//! # Files
//! This file holds the operator, the node-by-node sweep and the dispatch. The AVX2 files:
//! `end_forces_wide` (the element arithmetic in lanes), `nodes_f64x4` and `nodes_f32x8` (four
//! or eight nodes' displacements in lanes: loads, stores, masks), `wrap_planes` (the wrap
//! beams a z plane at a time, on top of those two), `sweep_f64x4` and `sweep_f32x8` (the
//! sweeps, on top of all of them). Imports between them run one way, in that order; each
//! adds methods to [`LatticeOperator`], whose state and per-thread rings live here.

use lattice::{BeamId, IntactBeams, Lattice, NodeId};
use rayon::prelude::*;
use solver::{FinishPiece, LinearOperator, OperatorF32};

use crate::{
    BeamParams, ElementStiffness, FemError, Stiffness,
    assembly::{ElementBlocks, element_blocks},
    element::nodal_forces,
};

/// Nodes per piece of [`LatticeOperator::apply_streamed`].
const STREAM_NODES: usize = 64;

/// Fewest nodes per parallel work item of an apply.
const MIN_SWEEP_NODES: usize = 256;
const ALL_FREE: u8 = 0x3f;
/// Link bit of an intact X wrap beam (periodic sides), at both its ends.
const WRAP_X: u8 = 1 << 6;
/// Link bit of an intact Y wrap beam (periodic sides), at both its ends.
const WRAP_Y: u8 = 1 << 7;

#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod end_forces_wide;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod nodes_f32x8;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod nodes_f64x4;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod sweep_f32x8;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod sweep_f64x4;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod wrap_planes;

/// The forces a sweep passes on from lower to upper nodes: node by node
/// ([`LatticeOperator::sweep`]) or in lanes.
#[derive(Debug, Default)]
struct Rings {
    nodes: Vec<[f64; 6]>,
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    f64x4: sweep_f64x4::RingsF64x4,
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    f32x8: sweep_f32x8::RingsF32x8,
    /// The wrap beams of the node-by-node sweep.
    wrap: WrapSlots,
}

/// The shares of the wrap beams that wait for their node at `x = L−1` (`y = L−1`) in the
/// node-by-node sweep: one slot along `x`, one per `x` along `y` (module docs, "Periodic
/// sides").
#[derive(Debug, Default)]
struct WrapSlots {
    x: [f64; 6],
    y: Vec<[f64; 6]>,
}

impl WrapSlots {
    /// Slots for a lattice of size `l`.
    fn fit(&mut self, l: usize) {
        if self.y.len() != l {
            self.y = vec![[0.0; 6]; l];
        }
    }
}

thread_local! {
    /// Per thread, the rings of [`LatticeOperator`] sweeps (allocated on first use).
    static RINGS: std::cell::RefCell<Rings> = std::cell::RefCell::new(Rings::default());
}

/// Matrix-free stiffness operator of the intact beams with constrained DOFs.
#[derive(Debug, Clone)]
pub struct LatticeOperator {
    lattice: Lattice,
    k: ElementStiffness,
    blocks: ElementBlocks,
    /// Per node: bit `2a` = intact beam to the `+a` neighbour, bit `2a+1` = to the `−a` one;
    /// wrap beams (periodic sides) set [`WRAP_X`] or [`WRAP_Y`] at both ends instead.
    links: Vec<u8>,
    /// Per node: bit `c` set when DOF `c` is free.
    free: Vec<u8>,
    strides: [usize; 3],
}

impl LatticeOperator {
    /// The operator of the given intact beams, every DOF free.
    pub fn new(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
    ) -> Result<Self, FemError> {
        params.validate()?;
        let l = lattice.size();
        let mut links = vec![0u8; lattice.node_count()];
        for b in intact.iter() {
            let (lo, hi) = lattice.beam_ends(b);
            let a = b % 3;
            if lattice.is_wrap_beam(b) {
                links[lo] |= WRAP_X << a;
                links[hi] |= WRAP_X << a;
            } else {
                links[lo] |= 1 << (2 * a);
                links[hi] |= 1 << (2 * a + 1);
            }
        }
        Ok(Self {
            lattice: *lattice,
            k: params.stiffness(),
            blocks: element_blocks(params),
            links,
            free: vec![ALL_FREE; lattice.node_count()],
            strides: [1, l, l * l],
        })
    }

    /// Sets which DOFs are free (one flag per DOF).
    pub fn set_free_dofs(&mut self, free: &[bool]) -> Result<(), FemError> {
        check_len(self.dim(), free.len())?;
        for (n, f) in self.free.iter_mut().enumerate() {
            *f = (0..6).fold(0u8, |m, c| m | (u8::from(free[6 * n + c]) << c));
        }
        Ok(())
    }

    /// Constrains every DOF of `nodes` (newly floating nodes).
    pub fn constrain_nodes(&mut self, nodes: &[NodeId]) {
        for &n in nodes {
            self.free[n] = 0;
        }
    }

    /// Whether beam `b` is intact in this operator.
    pub fn is_intact(&self, b: BeamId) -> bool {
        self.lattice.beam_exists(b) && {
            let (lo, a) = self.lattice.beam_origin(b);
            let bit = if self.lattice.is_wrap_beam(b) {
                WRAP_X << a.index()
            } else {
                1 << (2 * a.index())
            };
            self.links[lo] & bit != 0
        }
    }

    /// The link bits of node `n` with its wrap beams (if any) in the places of the beams
    /// they stand for: `+a` at `x = L−1` (`y = L−1`), `−a` at `x = 0` (`y = 0`).
    fn links_with_wraps(&self, n: NodeId) -> u8 {
        let links = self.links[n];
        let mut out = links & 0x3f;
        let l = self.lattice.size();
        for a in 0..2 {
            if links & (WRAP_X << a) != 0 {
                let c = (n / self.strides[a]) % l;
                out |= if c == 0 { 2 << (2 * a) } else { 1 << (2 * a) };
            }
        }
        out
    }

    /// Adds the forces of the wrap beams (periodic sides) to the rows `y` of the sweep's
    /// nodes `from .. from + y.len() / 6` (the sweep from `start`, as in
    /// [`sweep`](Self::sweep)): after the sweep, `x` wrap then `y` wrap, on free DOFs only
    /// (module docs, "Periodic sides"). Nothing for open sides.
    fn wrap_rows<const MASKED: bool>(
        &self,
        start: NodeId,
        from: usize,
        x: &[f64],
        y: &mut [f64],
        slots: &mut WrapSlots,
    ) {
        if !self.lattice.sides().is_periodic() {
            return;
        }
        let l = self.lattice.size();
        slots.fit(l);
        for (j, row) in y.chunks_exact_mut(6).enumerate() {
            let k = from + j;
            let n = start + k;
            let links = self.links[n];
            if links & (WRAP_X | WRAP_Y) == 0 {
                continue;
            }
            let fm = if MASKED { self.free[n] } else { ALL_FREE };
            let xn = mask(load(x, n), fm);
            let cx = n % l;
            for a in 0..2 {
                if links & (WRAP_X << a) == 0 {
                    continue;
                }
                let s = self.strides[a];
                let far = (l - 1) * s;
                let slot = if a == 0 {
                    &mut slots.x
                } else {
                    &mut slots.y[cx]
                };
                let f = if (n / s).is_multiple_of(l) {
                    // the upper end: its lower node `n + far` comes later in the sweep
                    let (lo, hi) =
                        nodal_forces(&self.k, a, &self.neighbour::<MASKED>(x, n + far), &xn);
                    *slot = lo;
                    hi
                } else if k >= far {
                    *slot
                } else {
                    nodal_forces(&self.k, a, &xn, &self.neighbour::<MASKED>(x, n - far)).0
                };
                for c in 0..6 {
                    if fm & (1 << c) != 0 {
                        row[c] += f[c];
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn neighbour<const MASKED: bool>(&self, x: &[f64], m: NodeId) -> [f64; 6] {
        let xm = load(x, m);
        if MASKED { mask(xm, self.free[m]) } else { xm }
    }

    /// Rows (6 entries each) of `K x` (`MASKED = false`) or of the constrained operator, in
    /// one sweep over the `nodes` consecutive nodes from `start`, or a part of it: `y` holds
    /// the rows of the sweep's nodes `from .. from + y.len() / 6` (a sweep in parts continues
    /// with the same `rings`). Each beam's end forces are computed once, at its lower node,
    /// and the upper node's share waits in
    /// `rings` (per axis `a`, the last `min(strides[a], nodes)` nodes' `+a` beams: at least
    /// `1 + min(l, nodes) + min(l², nodes)` slots) until that node's turn. A node computes
    /// the forces of its `−a` beams itself when their lower node lies before `start`: the
    /// same function of the same two displacements, so every row has the same bits however
    /// the nodes are split into sweeps.
    fn sweep<const MASKED: bool>(
        &self,
        start: NodeId,
        (from, nodes): (usize, usize),
        x: &[f64],
        y: &mut [f64],
        rings: &mut [[f64; 6]],
    ) {
        let [_, sy, sz] = self.strides;
        let (ring_x, rest) = rings.split_at_mut(1);
        let (ring_y, ring_z) = rest.split_at_mut(sy.min(nodes));
        let (mut py, mut pz) = (from % sy, from % sz);
        for (j, yn) in y.chunks_exact_mut(6).enumerate() {
            let k = from + j;
            let n = start + k;
            let fm = if MASKED { self.free[n] } else { ALL_FREE };
            let xn = load(x, n);
            let xn_m = mask(xn, fm);
            let links = self.links[n];
            let mut acc = [0.0; 6];
            self.sweep_axis::<0, MASKED>(n, k, x, &xn_m, links, fm != 0, &mut acc, &mut ring_x[0]);
            self.sweep_axis::<1, MASKED>(n, k, x, &xn_m, links, fm != 0, &mut acc, &mut ring_y[py]);
            self.sweep_axis::<2, MASKED>(n, k, x, &xn_m, links, fm != 0, &mut acc, &mut ring_z[pz]);
            if fm == ALL_FREE {
                yn.copy_from_slice(&acc);
            } else {
                for c in 0..6 {
                    yn[c] = if fm & (1 << c) != 0 { acc[c] } else { xn[c] };
                }
            }
            py = if py + 1 == sy { 0 } else { py + 1 };
            pz = if pz + 1 == sz { 0 } else { pz + 1 };
        }
    }

    /// Adds the forces at node `n` (the `k`-th of its sweep) of its intact beams along `±A`
    /// (nothing if the node has no free DOF, `free = false`). `slot` holds the upper-end
    /// forces of the `−A` beam if its lower node was swept (`k ≥ stride`) and receives those
    /// of the `+A` beam.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn sweep_axis<const A: usize, const MASKED: bool>(
        &self,
        n: NodeId,
        k: usize,
        x: &[f64],
        xn: &[f64; 6],
        links: u8,
        free: bool,
        acc: &mut [f64; 6],
        slot: &mut [f64; 6],
    ) {
        let s = self.strides[A];
        let up = (links & (1 << (2 * A)) != 0).then(|| {
            let xm = self.neighbour::<MASKED>(x, n + s);
            nodal_forces(&self.k, A, xn, &xm)
        });
        if free {
            if let Some((lo, _)) = up {
                add(acc, &lo);
            }
            if links & (2 << (2 * A)) != 0 {
                let hi = if k >= s {
                    *slot
                } else {
                    let xm = self.neighbour::<MASKED>(x, n - s);
                    nodal_forces(&self.k, A, &xm, xn).1
                };
                add(acc, &hi);
            }
        }
        if let Some((_, hi)) = up {
            *slot = hi;
        }
    }

    /// [`sweep`](Self::sweep), four nodes at a time where the build and the lattice allow it
    /// (AVX2, `L ≥ 4`; same rows, bit for bit; `from` a multiple of 4).
    fn sweep_rows<const MASKED: bool>(
        &self,
        start: NodeId,
        part: (usize, usize),
        x: &[f64],
        y: &mut [f64],
        rings: &mut Rings,
    ) {
        let [_, sy, sz] = self.strides;
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        if sy >= 4 {
            self.sweep_lanes::<MASKED>(start, part, x, y, &mut rings.f64x4);
            return;
        }
        if rings.nodes.len() < 1 + sy + sz {
            rings.nodes.resize(1 + sy + sz, [0.0; 6]);
        }
        self.sweep::<MASKED>(start, part, x, y, &mut rings.nodes);
        self.wrap_rows::<MASKED>(start, part.0, x, y, &mut rings.wrap);
    }

    /// The row of `K x` of node `n` alone (a sweep of one node, wrap beams added).
    fn stiffness_row(&self, x: &[f64], n: NodeId, y: &mut [f64]) {
        self.sweep::<false>(n, (0, 1), x, y, &mut [[0.0; 6]; 3]);
        self.wrap_rows::<false>(n, 0, x, y, &mut WrapSlots::default());
    }

    fn apply_impl<const MASKED: bool>(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.dim(), "x has the wrong length");
        assert_eq!(y.len(), self.dim(), "y has the wrong length");
        let sz = self.strides[2];
        // whole z planes per work item, so that most −z beams find their forces in the ring;
        // one sweep on one thread (the numbers do not depend on the split)
        let l = self.lattice.size();
        let planes = if rayon::current_num_threads() == 1 {
            l
        } else {
            l.div_ceil(4).max(MIN_SWEEP_NODES.div_ceil(sz))
        };
        let chunk = planes * sz;
        y.par_chunks_mut(6 * chunk)
            .enumerate()
            .for_each(|(ci, yc)| {
                RINGS.with_borrow_mut(|rings| {
                    let nodes = yc.len() / 6;
                    self.sweep_rows::<MASKED>(ci * chunk, (0, nodes), x, yc, rings);
                });
            });
    }

    /// The constrained 6×6 diagonal block of node `n`, row-major.
    fn node_block(&self, n: NodeId) -> [f64; 36] {
        let fm = self.free[n];
        let mut d = [0.0; 36];
        let links = self.links_with_wraps(n);
        for a in 0..3 {
            for end in 0..2 {
                if links & (1 << (2 * a + end)) != 0 {
                    add(&mut d, &self.blocks[a][end][end]);
                }
            }
        }
        for r in 0..6 {
            for c in 0..6 {
                let free = fm & (1 << r) != 0 && fm & (1 << c) != 0;
                if !free {
                    d[6 * r + c] = if r == c { 1.0 } else { 0.0 };
                }
            }
        }
        d
    }
}

#[inline(always)]
fn load(x: &[f64], n: NodeId) -> [f64; 6] {
    let mut v = [0.0; 6];
    v.copy_from_slice(&x[6 * n..6 * n + 6]);
    v
}

#[inline(always)]
fn mask(mut v: [f64; 6], fm: u8) -> [f64; 6] {
    if fm != ALL_FREE {
        for (c, vc) in v.iter_mut().enumerate() {
            if fm & (1 << c) == 0 {
                *vc = 0.0;
            }
        }
    }
    v
}

#[inline(always)]
fn add<const N: usize>(acc: &mut [f64; N], v: &[f64; N]) {
    for (a, b) in acc.iter_mut().zip(v) {
        *a += b;
    }
}

fn check_len(expected: usize, found: usize) -> Result<(), FemError> {
    if expected == found {
        Ok(())
    } else {
        Err(FemError::DimensionMismatch { expected, found })
    }
}

impl LinearOperator for LatticeOperator {
    fn dim(&self) -> usize {
        self.lattice.dof_count()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.apply_impl::<true>(x, y);
    }

    /// One sweep over all nodes, handed out 64 nodes at a time: a node's
    /// displacements are last read at its own turn (its beams to lower nodes were computed
    /// at theirs, those to upper nodes at its own). Not when the product would run on
    /// several threads, nor for an `align` that does not divide 6.
    fn apply_streamed(&self, align: usize, x: &mut [f64], finish: &mut FinishPiece<'_>) -> bool {
        if align == 0 || 6 % align != 0 || rayon::current_num_threads() > 1 {
            return false;
        }
        assert_eq!(x.len(), self.dim(), "x has the wrong length");
        let nodes = self.lattice.node_count();
        let mut rows = [0.0; 6 * STREAM_NODES];
        RINGS.with_borrow_mut(|rings| {
            for from in (0..nodes).step_by(STREAM_NODES) {
                let dofs = 6 * from..6 * (from + STREAM_NODES).min(nodes);
                let rows = &mut rows[..dofs.len()];
                self.sweep_rows::<true>(0, (from, nodes), x, rows, rings);
                finish(dofs.start, &mut x[dofs], rows);
            }
        });
        true
    }

    /// Where the build targets AVX2 and `L ≥ 8`: the product in `f32`, eight nodes at a time
    /// (`sweep_f32x8`).
    fn operator_f32(&self) -> Option<&dyn OperatorF32> {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        if self.has_f32() {
            return Some(self);
        }
        None
    }

    fn diagonal(&self, out: &mut [f64]) {
        for (n, o) in out.chunks_exact_mut(6).enumerate() {
            let d = self.node_block(n);
            for c in 0..6 {
                o[c] = d[7 * c];
            }
        }
    }

    fn diagonal_blocks(&self, block: usize, out: &mut [f64]) {
        assert_eq!(block, 6, "the lattice operator has 6×6 node blocks");
        for (n, o) in out.chunks_exact_mut(36).enumerate() {
            o.copy_from_slice(&self.node_block(n));
        }
    }

    fn diagonal_block(&self, block: usize, k: usize, out: &mut [f64]) {
        match block {
            6 => out.copy_from_slice(&self.node_block(k)),
            1 => out[0] = self.node_block(k / 6)[7 * (k % 6)],
            _ => panic!("the lattice operator has 6×6 node blocks, not {block}×{block}"),
        }
    }
}

impl Stiffness for LatticeOperator {
    fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    fn apply_stiffness(&self, x: &[f64], y: &mut [f64]) {
        self.apply_impl::<false>(x, y);
    }

    fn remove_beam(&mut self, b: BeamId) -> Result<(), FemError> {
        if !self.lattice.beam_exists(b) {
            return Err(lattice::LatticeError::NoSuchBeam(b).into());
        }
        if !self.is_intact(b) {
            return Err(lattice::LatticeError::AlreadyBroken(b).into());
        }
        let (lo, hi) = self.lattice.beam_ends(b);
        let a = b % 3;
        if self.lattice.is_wrap_beam(b) {
            self.links[lo] &= !(WRAP_X << a);
            self.links[hi] &= !(WRAP_X << a);
        } else {
            self.links[lo] &= !(1 << (2 * a));
            self.links[hi] &= !(2 << (2 * a));
        }
        Ok(())
    }

    fn stiffness_rows(&self, x: &[f64], nodes: &[NodeId], y: &mut [f64]) {
        for &n in nodes {
            self.stiffness_row(x, n, &mut y[6 * n..6 * n + 6]);
        }
    }

    fn reaction(&self, u: &[f64], dofs: &[usize]) -> f64 {
        let mut row = [0.0; 6];
        dofs.iter()
            .map(|&d| {
                self.stiffness_row(u, d / 6, &mut row);
                row[d % 6]
            })
            .sum()
    }
}
