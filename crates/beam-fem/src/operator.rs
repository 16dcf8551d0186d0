//! The matrix-free lattice operator: the fast `y = K_ff x` of the breaking loop.
//!
//! Every beam of one direction has the same element matrix, so nothing is stored per beam but
//! one bit: per node a byte of intact incident beams and a byte of free DOFs. `apply` computes
//! each node's row from its own and its neighbours' displacements with the few non-zero
//! couplings of [`end_forces`](crate::end_forces) (about a third of a dense 12×12), in
//! parallel over nodes and with a fixed summation order, so the result is bit-identical for any
//! number of threads. Breaking a beam clears two bits.
//!
//! As a [`LinearOperator`] it is the *constrained* operator: rows and columns of DOFs that are
//! not free (prescribed, or on floating nodes) are identity, so CG solves `K_ff u_f = b_f`
//! on the full-length vector without any re-assembly. [`Stiffness::apply_stiffness`] is the
//! plain `K`.

use lattice::{BeamId, IntactBeams, Lattice, NodeId};
use rayon::prelude::*;
use solver::LinearOperator;

use crate::{
    BeamParams, ElementStiffness, FemError, Stiffness,
    assembly::{ElementBlocks, element_blocks},
    element::nodal_forces,
};

/// Nodes per parallel work item.
const NODE_CHUNK: usize = 512;
const ALL_FREE: u8 = 0x3f;

/// Matrix-free stiffness operator of the intact beams with constrained DOFs.
#[derive(Debug, Clone)]
pub struct LatticeOperator {
    lattice: Lattice,
    k: ElementStiffness,
    blocks: ElementBlocks,
    /// Per node: bit `2a` = intact beam to the `+a` neighbour, bit `2a+1` = to the `−a` one.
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
            links[lo] |= 1 << (2 * a);
            links[hi] |= 1 << (2 * a + 1);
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
            self.links[lo] & (1 << (2 * a.index())) != 0
        }
    }

    /// Row `n` (6 entries) of `K x` (`MASKED = false`) or of the constrained operator.
    #[inline(always)]
    fn node_row<const MASKED: bool>(&self, n: NodeId, x: &[f64], out: &mut [f64]) {
        let fm = if MASKED { self.free[n] } else { ALL_FREE };
        let xn = load(x, n);
        if fm == 0 {
            out.copy_from_slice(&xn);
            return;
        }
        let xn_m = mask(xn, fm);
        let links = self.links[n];
        let mut acc = [0.0; 6];
        // one call per axis with the axis a constant, so that the component permutation is
        // resolved at compile time and the accumulator stays in registers
        self.add_axis::<0, MASKED>(n, x, &xn_m, links, &mut acc);
        self.add_axis::<1, MASKED>(n, x, &xn_m, links, &mut acc);
        self.add_axis::<2, MASKED>(n, x, &xn_m, links, &mut acc);
        if fm == ALL_FREE {
            out.copy_from_slice(&acc);
        } else {
            for c in 0..6 {
                out[c] = if fm & (1 << c) != 0 { acc[c] } else { xn[c] };
            }
        }
    }

    /// Adds the forces at node `n` of its intact beams along `±A`.
    #[inline(always)]
    fn add_axis<const A: usize, const MASKED: bool>(
        &self,
        n: NodeId,
        x: &[f64],
        xn: &[f64; 6],
        links: u8,
        acc: &mut [f64; 6],
    ) {
        let s = self.strides[A];
        if links & (1 << (2 * A)) != 0 {
            let xm = self.neighbour::<MASKED>(x, n + s);
            let (lo, _) = nodal_forces(&self.k, A, xn, &xm);
            add(acc, &lo);
        }
        if links & (2 << (2 * A)) != 0 {
            let xm = self.neighbour::<MASKED>(x, n - s);
            let (_, hi) = nodal_forces(&self.k, A, &xm, xn);
            add(acc, &hi);
        }
    }

    #[inline(always)]
    fn neighbour<const MASKED: bool>(&self, x: &[f64], m: NodeId) -> [f64; 6] {
        let xm = load(x, m);
        if MASKED { mask(xm, self.free[m]) } else { xm }
    }

    fn apply_impl<const MASKED: bool>(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.dim(), "x has the wrong length");
        assert_eq!(y.len(), self.dim(), "y has the wrong length");
        y.par_chunks_mut(6 * NODE_CHUNK)
            .enumerate()
            .for_each(|(ci, yc)| {
                for (k, yn) in yc.chunks_exact_mut(6).enumerate() {
                    self.node_row::<MASKED>(ci * NODE_CHUNK + k, x, yn);
                }
            });
    }

    /// The constrained 6×6 diagonal block of node `n`, row-major.
    fn node_block(&self, n: NodeId) -> [f64; 36] {
        let fm = self.free[n];
        let mut d = [0.0; 36];
        let links = self.links[n];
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
        self.links[lo] &= !(1 << (2 * a));
        self.links[hi] &= !(2 << (2 * a));
        Ok(())
    }

    fn stiffness_rows(&self, x: &[f64], nodes: &[NodeId], y: &mut [f64]) {
        for &n in nodes {
            self.node_row::<false>(n, x, &mut y[6 * n..6 * n + 6]);
        }
    }

    fn reaction(&self, u: &[f64], dofs: &[usize]) -> f64 {
        let mut row = [0.0; 6];
        dofs.iter()
            .map(|&d| {
                self.node_row::<false>(d / 6, u, &mut row);
                row[d % 6]
            })
            .sum()
    }
}
