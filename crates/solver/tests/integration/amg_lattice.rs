//! A 3D Timoshenko beam lattice for the AMG tests: `L × L × L` nodes, 6 DOFs per node
//! (`ux, uy, uz, rx, ry, rz`), beams to the ±X, ±Y, ±Z neighbours, bottom and top planes
//! clamped. The stiffness is assembled with a fixed pattern (a full 6×6 block for every
//! node and every beam slot, intact or not), as the production code does.

use std::collections::VecDeque;

use nalgebra_sparse::CsrMatrix;
use rand::RngExt;
use solver::{Amg, AmgSettings, Masked, box_aggregates, rigid_body_modes_3d};

use super::super::common::rng;

pub const B: usize = 6;

/// A lattice with its intact beams.
#[derive(Clone)]
pub struct Lattice {
    pub l: usize,
    /// `(lower node, upper node, axis)`.
    pub beams: Vec<(usize, usize, usize)>,
    pub intact: Vec<bool>,
}

impl Lattice {
    pub fn new(l: usize) -> Self {
        let mut beams = Vec::new();
        for z in 0..l {
            for y in 0..l {
                for x in 0..l {
                    let n = node(l, x, y, z);
                    if x + 1 < l {
                        beams.push((n, node(l, x + 1, y, z), 0));
                    }
                    if y + 1 < l {
                        beams.push((n, node(l, x, y + 1, z), 1));
                    }
                    if z + 1 < l {
                        beams.push((n, node(l, x, y, z + 1), 2));
                    }
                }
            }
        }
        let intact = vec![true; beams.len()];
        Self { l, beams, intact }
    }

    pub fn nodes(&self) -> usize {
        self.l * self.l * self.l
    }

    pub fn dofs(&self) -> usize {
        B * self.nodes()
    }

    /// Breaks a random `fraction` of the intact beams (deterministic for a seed); returns
    /// the broken beams.
    pub fn damage(&mut self, fraction: f64, seed: u64) -> Vec<usize> {
        let mut rng = rng(seed);
        let mut broken = Vec::new();
        for (b, intact) in self.intact.iter_mut().enumerate() {
            if *intact && rng.random_range(0.0..1.0) < fraction {
                *intact = false;
                broken.push(b);
            }
        }
        broken
    }

    /// Breaks the Z beams crossing between planes `z0` and `z0 + 1` for `x < width` (a
    /// planar crack from one side); returns the broken beams.
    pub fn crack(&mut self, z0: usize, width: usize) -> Vec<usize> {
        let mut broken = Vec::new();
        for (b, &(lo, _, axis)) in self.beams.iter().enumerate() {
            let (x, _, z) = coords(self.l, lo);
            if axis == 2 && z == z0 && x < width && self.intact[b] {
                self.intact[b] = false;
                broken.push(b);
            }
        }
        broken
    }

    /// Index of the beam from `lo` along `axis`.
    pub fn beam(&self, lo: usize, axis: usize) -> usize {
        self.beams
            .iter()
            .position(|&(a, _, ax)| a == lo && ax == axis)
            .expect("beam exists")
    }

    /// Nodes of every beam slot incident to `n`.
    pub fn incident(&self, n: usize) -> Vec<usize> {
        (0..self.beams.len())
            .filter(|&b| self.beams[b].0 == n || self.beams[b].1 == n)
            .collect()
    }

    /// The stiffness matrix of the intact beams, fixed pattern.
    pub fn assemble(&self) -> CsrMatrix<f64> {
        let nodes = self.nodes();
        let elements: Vec<[[f64; 12]; 12]> = (0..3).map(global_element).collect();
        // Per node: (partner, beam) sorted by partner; itself with no beam.
        let mut partners: Vec<Vec<(usize, Option<usize>)>> =
            (0..nodes).map(|n| vec![(n, None)]).collect();
        for (b, &(lo, hi, _)) in self.beams.iter().enumerate() {
            partners[lo].push((hi, Some(b)));
            partners[hi].push((lo, Some(b)));
        }
        let mut offsets = vec![0];
        let mut cols = Vec::new();
        let mut vals = Vec::new();
        for (n, p) in partners.iter_mut().enumerate() {
            p.sort_unstable_by_key(|e| e.0);
            let mut diag = [[0.0; 6]; 6];
            for &(_, beam) in p.iter() {
                if let Some(b) = beam
                    && self.intact[b]
                {
                    let (lo, _, axis) = self.beams[b];
                    let e = if lo == n { 0 } else { 6 };
                    for r in 0..6 {
                        for c in 0..6 {
                            diag[r][c] += elements[axis][e + r][e + c];
                        }
                    }
                }
            }
            for r in 0..6 {
                for &(m, beam) in p.iter() {
                    for c in 0..6 {
                        let v = match beam {
                            None => diag[r][c],
                            Some(b) if self.intact[b] => {
                                let (lo, _, axis) = self.beams[b];
                                let (re, ce) = if lo == n { (0, 6) } else { (6, 0) };
                                elements[axis][re + r][ce + c]
                            }
                            Some(_) => 0.0,
                        };
                        cols.push(6 * m + c);
                        vals.push(v);
                    }
                }
                offsets.push(cols.len());
            }
        }
        let n = self.dofs();
        CsrMatrix::try_from_csr_data(n, n, offsets, cols, vals).expect("valid CSR")
    }

    /// Bottom and top planes clamped, plus every node not connected by intact beams to
    /// them (floating clusters).
    pub fn mask(&self) -> Vec<bool> {
        let l = self.l;
        let nodes = self.nodes();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); nodes];
        for (b, &(lo, hi, _)) in self.beams.iter().enumerate() {
            if self.intact[b] {
                adj[lo].push(hi);
                adj[hi].push(lo);
            }
        }
        let clamped = |n: usize| {
            let z = n / (l * l);
            z == 0 || z == l - 1
        };
        let mut reached = vec![false; nodes];
        let mut queue: VecDeque<usize> = (0..nodes).filter(|&n| clamped(n)).collect();
        for &n in &queue {
            reached[n] = true;
        }
        while let Some(n) = queue.pop_front() {
            for &m in &adj[n] {
                if !reached[m] {
                    reached[m] = true;
                    queue.push_back(m);
                }
            }
        }
        let mut free = vec![true; self.dofs()];
        for n in 0..nodes {
            if clamped(n) || !reached[n] {
                free[B * n..B * n + B].fill(false);
            }
        }
        free
    }

    /// Nodes whose coordinates are `x + L (y + L z)`.
    pub fn coordinates(&self) -> Vec<[f64; 3]> {
        (0..self.nodes())
            .map(|n| {
                let (x, y, z) = coords(self.l, n);
                [x as f64, y as f64, z as f64]
            })
            .collect()
    }

    /// First-level aggregates: 3×3×3 node boxes.
    pub fn aggregates(&self) -> Vec<u32> {
        box_aggregates([self.l; 3], [3; 3])
    }

    /// Breaks every `step`-th intact beam, `count` of them, one at a time, updating `amg`
    /// after each break (`Amg::update_rows`); returns the final matrix, mask and the beams
    /// broken.
    pub fn break_every(
        &mut self,
        step: usize,
        count: usize,
        amg: &mut Amg,
    ) -> (CsrMatrix<f64>, Vec<bool>, Vec<usize>) {
        let broken: Vec<usize> = (0..self.beams.len())
            .filter(|&b| self.intact[b])
            .step_by(step)
            .take(count)
            .collect();
        let (mut a, mut free) = (self.assemble(), self.mask());
        for &b in &broken {
            self.intact[b] = false;
            a = self.assemble();
            free = self.mask();
            let (lo, hi, _) = self.beams[b];
            amg.update_rows(&a, &free, &[lo, hi]).expect("update");
        }
        (a, free, broken)
    }

    /// A hierarchy with the default settings.
    pub fn amg(&self, a: &CsrMatrix<f64>, free: &[bool]) -> Amg {
        self.amg_with(a, free, AmgSettings::default())
    }

    pub fn amg_with(&self, a: &CsrMatrix<f64>, free: &[bool], settings: AmgSettings) -> Amg {
        let modes = rigid_body_modes_3d(&self.coordinates());
        Amg::new(a, free, B, &self.aggregates(), &modes, settings).expect("AMG setup")
    }

    /// The right-hand side of a tension test: the top plane pulled up by `0.01 (L − 1)`,
    /// and the warm start holding those prescribed values.
    pub fn tension_rhs(&self, a: &CsrMatrix<f64>, free: &[bool]) -> (Vec<f64>, Vec<f64>) {
        let l = self.l;
        let mut u = vec![0.0; self.dofs()];
        for n in 0..self.nodes() {
            if n / (l * l) == l - 1 {
                u[B * n + 2] = 0.01 * (l - 1) as f64;
            }
        }
        let op = Masked::new(a, free).expect("mask length");
        let f = vec![0.0; self.dofs()];
        let mut b = vec![0.0; self.dofs()];
        op.rhs_with_prescribed(&f, &u, &mut b).expect("lengths");
        let mut x0 = vec![0.0; self.dofs()];
        solver::copy_constrained(free, &b, &mut x0);
        (b, x0)
    }
}

pub fn node(l: usize, x: usize, y: usize, z: usize) -> usize {
    x + l * (y + l * z)
}

pub fn coords(l: usize, n: usize) -> (usize, usize, usize) {
    (n % l, (n / l) % l, n / (l * l))
}

/// The 12×12 local element (beam along x′, unit length): axial 1, transverse 1/5, coupling
/// 1/10, own-end moment 1/6, far-end moment −1/15, torsion 1; DOFs
/// `[u1, v1, w1, θx1, θy1, θz1, u2, …]`; dv/dx = θz, dw/dx = −θy.
pub fn local_element() -> [[f64; 12]; 12] {
    let (axial, torsion, kt, kc, ko, kf) = (1.0, 1.0, 0.2, 0.1, 1.0 / 6.0, -1.0 / 15.0);
    let mut m = [[0.0; 12]; 12];
    let mut pair = |i: usize, j: usize, v: f64| {
        m[i][j] += v;
        if i != j {
            m[j][i] += v;
        }
    };
    for (a, s) in [(0, axial), (3, torsion)] {
        pair(a, a, s);
        pair(a + 6, a + 6, s);
        pair(a, a + 6, -s);
    }
    for (t, r, sign) in [(1, 5, 1.0), (2, 4, -1.0)] {
        let (t1, r1, t2, r2) = (t, r, t + 6, r + 6);
        pair(t1, t1, kt);
        pair(t2, t2, kt);
        pair(t1, t2, -kt);
        pair(t1, r1, sign * kc);
        pair(t1, r2, sign * kc);
        pair(t2, r1, -sign * kc);
        pair(t2, r2, -sign * kc);
        pair(r1, r1, ko);
        pair(r2, r2, ko);
        pair(r1, r2, kf);
    }
    m
}

/// The element of a beam along global axis `axis` (local frames x′y′z′ = XYZ, YZX, ZXY).
pub fn global_element(axis: usize) -> [[f64; 12]; 12] {
    let local = local_element();
    let perm = |i: usize| {
        let (end, rest) = (i / 6, i % 6);
        let (kind, k) = (rest / 3, rest % 3);
        6 * end + 3 * kind + (axis + k) % 3
    };
    let mut g = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            g[perm(i)][perm(j)] = local[i][j];
        }
    }
    g
}

#[test]
fn element_annihilates_the_rigid_body_modes() {
    for axis in 0..3 {
        let g = global_element(axis);
        let lo = [0.0; 3];
        let mut hi = [0.0; 3];
        hi[axis] = 1.0;
        let modes = rigid_body_modes_3d(&[lo, hi]);
        for m in &modes {
            for row in &g {
                let f: f64 = row.iter().zip(m).map(|(a, b)| a * b).sum();
                assert!(f.abs() < 1e-14, "axis {axis}: residual force {f}");
            }
        }
    }
}

#[test]
fn lattice_matrix_is_spd_on_the_free_dofs() {
    let mut lat = Lattice::new(4);
    lat.damage(0.3, 5);
    let a = lat.assemble();
    let free = lat.mask();
    solver::DirectSolver::factorize(&a, Some(&free)).expect("SPD on the free DOFs");
}

/// Solves the masked system by CG from `x0` with `precond`; returns the solution and the
/// iteration count.
pub fn cg_solve<P: solver::Preconditioner>(
    a: &CsrMatrix<f64>,
    free: &[bool],
    precond: &P,
    b: &[f64],
    x0: &[f64],
    rel_tol: f64,
) -> (Vec<f64>, usize) {
    let op = Masked::new(a, free).expect("mask length");
    let mut x = x0.to_vec();
    let mut ws = solver::CgWorkspace::new(a.nrows());
    let settings = solver::CgSettings {
        rel_tol,
        max_iter: 5000,
    };
    let report = solver::ConjugateGradient::new(settings)
        .solve(&op, precond, b, &mut x, &mut ws)
        .expect("CG converges");
    (x, report.iterations)
}

/// Block-Jacobi on the masked operator.
pub fn block_jacobi(a: &CsrMatrix<f64>, free: &[bool]) -> solver::BlockJacobi {
    let op = Masked::new(a, free).expect("mask length");
    solver::BlockJacobi::new(&op, B).expect("SPD blocks")
}

pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// `max |a − b| / max |b|` over all entries of two matrices with the same pattern.
pub fn matrix_rel_diff(a: &CsrMatrix<f64>, b: &CsrMatrix<f64>) -> f64 {
    assert_eq!(a.pattern(), b.pattern(), "same pattern");
    let scale = b.values().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .values()
        .iter()
        .zip(b.values())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}
