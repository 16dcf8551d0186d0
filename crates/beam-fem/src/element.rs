//! The 12×12 Timoshenko frame element and the end forces of one beam.
//!
//! [`local_matrix`] is the textbook element in the beam's own frame (x′ along the beam), DOFs
//! ordered `[u1, v1, w1, θx1, θy1, θz1, u2, v2, w2, θx2, θy2, θz2]`. Beams along X, Y and Z use
//! the cyclic frames of docs/model.md (X: (X, Y, Z); Y: (Y, Z, X); Z: (Z, X, Y)), so the rotation to the
//! global frame is a cyclic permutation of components and [`global_matrix`] is a re-indexing.
//!
//! [`end_forces`] computes `k_local · T · u_e` straight from the few non-zero couplings, the
//! form used by the matrix-free operator; tests check it against the explicit matrix.
//!
//! # Reference
//! Skjetne, Helle & Hansen (2014), Eqs. 2–20. The printed Eqs. 8, 9 and 19 carry sign typos
//! (see docs/model.md); this is the standard element, fixed by rigid-body invariance.

use lattice::Axis;
use nalgebra::SMatrix;

use crate::{BeamParams, ElementStiffness};

/// A 12×12 element matrix.
pub type ElementMatrix = SMatrix<f64, 12, 12>;

/// Forces exerted at the two ends of one beam, in its local frame:
/// `[N1, Vy1, Vz1, T1, My1, Mz1, N2, Vy2, Vz2, T2, My2, Mz2]` (docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndForces(pub [f64; 12]);

impl EndForces {
    /// Axial force `A = N2`, positive in tension.
    pub fn axial(&self) -> f64 {
        self.0[6]
    }

    /// `|M| = max(|My1|, |Mz1|, |My2|, |Mz2|)` (paper Eq. 24).
    pub fn max_bending(&self) -> f64 {
        let f = &self.0;
        f[4].abs().max(f[5].abs()).max(f[10].abs()).max(f[11].abs())
    }

    /// Torque `T2` (not used by the default failure criterion).
    pub fn torque(&self) -> f64 {
        self.0[9]
    }
}

/// Global component index of local component `k` (0..3) for a beam along `axis`.
#[inline(always)]
pub const fn global_component(axis: usize, k: usize) -> usize {
    (axis + k) % 3
}

/// The local element matrix (docs/model.md "The beam element").
pub fn local_matrix(params: &BeamParams) -> ElementMatrix {
    let k = params.stiffness();
    let mut m = ElementMatrix::zeros();
    let mut pair = |i: usize, j: usize, v: f64| {
        m[(i, j)] += v;
        if i != j {
            m[(j, i)] += v;
        }
    };
    // axial u1/u2 and torsion θx1/θx2
    for (a, s) in [(0, k.axial), (3, k.torsion)] {
        pair(a, a, s);
        pair(a + 6, a + 6, s);
        pair(a, a + 6, -s);
    }
    // bending in x′y′ (v, θz): dv/dx = θz; in x′z′ (w, θy): dw/dx = −θy
    for (t, r, sign) in [(1, 5, 1.0), (2, 4, -1.0)] {
        let (t1, r1, t2, r2) = (t, r, t + 6, r + 6);
        pair(t1, t1, k.transverse);
        pair(t2, t2, k.transverse);
        pair(t1, t2, -k.transverse);
        pair(t1, r1, sign * k.coupling);
        pair(t1, r2, sign * k.coupling);
        pair(t2, r1, -sign * k.coupling);
        pair(t2, r2, -sign * k.coupling);
        pair(r1, r1, k.own_moment);
        pair(r2, r2, k.own_moment);
        pair(r1, r2, k.far_moment);
    }
    m
}

/// The element matrix in global DOFs `[lower node's 6, upper node's 6]` for a beam along `axis`.
pub fn global_matrix(params: &BeamParams, axis: Axis) -> ElementMatrix {
    let local = local_matrix(params);
    // local DOF i ↔ global DOF perm(i)
    let perm = |i: usize| {
        let (node, rest) = (i / 6, i % 6);
        let (kind, k) = (rest / 3, rest % 3);
        6 * node + 3 * kind + global_component(axis.index(), k)
    };
    let mut g = ElementMatrix::zeros();
    for i in 0..12 {
        for j in 0..12 {
            g[(perm(i), perm(j))] = local[(i, j)];
        }
    }
    g
}

/// Local end forces of a beam along `axis` from the global displacements of its lower end
/// `ui` and upper end `uj` (each `[ux, uy, uz, rx, ry, rz]`).
#[inline(always)]
pub fn end_forces(k: &ElementStiffness, axis: usize, ui: &[f64; 6], uj: &[f64; 6]) -> EndForces {
    let c0 = global_component(axis, 0);
    let c1 = global_component(axis, 1);
    let c2 = global_component(axis, 2);
    let du0 = ui[c0] - uj[c0];
    let dv = ui[c1] - uj[c1];
    let dw = ui[c2] - uj[c2];
    let twist = ui[3 + c0] - uj[3 + c0];
    // x′y′ plane: offset v, rotation θz′ = global 3 + c2
    let (rzi, rzj) = (ui[3 + c2], uj[3 + c2]);
    // x′z′ plane: offset w, rotation θy′ = global 3 + c1
    let (ryi, ryj) = (ui[3 + c1], uj[3 + c1]);
    let n1 = k.axial * du0;
    let vy1 = k.transverse * dv + k.coupling * (rzi + rzj);
    let vz1 = k.transverse * dw - k.coupling * (ryi + ryj);
    let t1 = k.torsion * twist;
    let my1 = -k.coupling * dw + k.own_moment * ryi + k.far_moment * ryj;
    let mz1 = k.coupling * dv + k.own_moment * rzi + k.far_moment * rzj;
    let my2 = -k.coupling * dw + k.far_moment * ryi + k.own_moment * ryj;
    let mz2 = k.coupling * dv + k.far_moment * rzi + k.own_moment * rzj;
    EndForces([n1, vy1, vz1, t1, my1, mz1, -n1, -vy1, -vz1, -t1, my2, mz2])
}

/// The end forces of [`end_forces`] turned to global components: `(lower node's 6, upper
/// node's 6)`, the contribution of this beam to `K u` at its two nodes.
#[inline(always)]
pub fn nodal_forces(
    k: &ElementStiffness,
    axis: usize,
    ui: &[f64; 6],
    uj: &[f64; 6],
) -> ([f64; 6], [f64; 6]) {
    let f = end_forces(k, axis, ui, uj).0;
    let mut lo = [0.0; 6];
    let mut hi = [0.0; 6];
    for kk in 0..3 {
        let g = global_component(axis, kk);
        lo[g] = f[kk];
        lo[3 + g] = f[3 + kk];
        hi[g] = f[6 + kk];
        hi[3 + g] = f[9 + kk];
    }
    (lo, hi)
}
