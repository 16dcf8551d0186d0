//! A local change of a level operator as a sum of signed outer products,
//! `ΔA = Σ_k σ_k w_k w_kᵀ` (`σ_k = ±1`), carried down the hierarchy (`Pᵀ ΔA P = Σ σ_k
//! (Pᵀ w_k)(Pᵀ w_k)ᵀ`) so that the coarsest level's Cholesky factor can be updated by
//! rank-one updates and downdates instead of being refactored.
//!
//! Why: after a broken beam the fine change is one element matrix (`12 × 12`, rank 6), so the
//! coarsest operator changes by a matrix of rank at most 6. Refactoring the dense coarsest
//! level costs `n³/3` flops per break; six rank-one modifications cost about `6 · 2 (n −
//! k₀)²`, `k₀` the first coarse DOF touched. The factor then represents the updated
//! operator up to rounding (and up to the part of `ΔA` below [`DROP`] relative to its
//! largest entry), which is all the V-cycle needs: the preconditioner may be approximate,
//! the CG solve is not (see `ARCHITECTURE.md`, "The preconditioner may be approximate").
//!
//! The factorization of the fine change is a dense `LDLᵀ` with diagonal pivoting (largest
//! remaining diagonal first, in a fixed order): exact for the semidefinite changes of the
//! fracture loop (removed beams, constrained pieces: stiffness is only lost). A change it
//! cannot factor that way (an indefinite one whose remaining diagonal vanishes while
//! off-diagonal entries do not), or one over too many DOFs, gives `None` and the caller
//! refactors as before.

use nalgebra_sparse::CsrMatrix;

/// Parts of the change below this fraction of its largest entry are dropped.
pub(crate) const DROP: f64 = 1e-13;

/// `Σ_k σ_k w_k w_kᵀ` over the DOFs `idx` (sorted): `w` holds the vectors one after the
/// other (`idx.len()` entries each), `sign` their `σ_k`.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct LowRank {
    pub(crate) idx: Vec<usize>,
    pub(crate) w: Vec<f64>,
    pub(crate) sign: Vec<f64>,
}

impl LowRank {
    /// Number of outer products.
    pub(crate) fn rank(&self) -> usize {
        self.sign.len()
    }

    /// Vector `k` (entries over `idx`).
    pub(crate) fn vector(&self, k: usize) -> &[f64] {
        let m = self.idx.len();
        &self.w[k * m..(k + 1) * m]
    }

    /// The change given by its entries `(i, j, δ)` (both orders of a symmetric change, as
    /// the hierarchy's update lists them), or `None` if it involves more than `max_dofs`
    /// DOFs or is not factored by diagonal pivoting (see the module documentation).
    pub(crate) fn from_entries(entries: &[(usize, usize, f64)], max_dofs: usize) -> Option<Self> {
        let mut idx: Vec<usize> = entries.iter().map(|&(i, _, _)| i).collect();
        idx.sort_unstable();
        idx.dedup();
        let m = idx.len();
        if m > max_dofs {
            return None;
        }
        let at = |i: usize| idx.binary_search(&i).ok();
        let mut a = vec![0.0; m * m];
        for &(i, j, v) in entries {
            let (Some(r), Some(c)) = (at(i), at(j)) else {
                return None; // not symmetric in its support
            };
            a[r * m + c] += v;
        }
        let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let mut out = LowRank {
            idx,
            w: Vec::new(),
            sign: Vec::new(),
        };
        if scale == 0.0 || !scale.is_finite() {
            return (scale == 0.0).then_some(out);
        }
        let tiny = DROP * scale;
        let mut used = vec![false; m];
        loop {
            // largest remaining diagonal entry (first of equals)
            let mut p = None;
            let mut best = 0.0;
            for k in 0..m {
                if !used[k] && a[k * m + k].abs() > best {
                    best = a[k * m + k].abs();
                    p = Some(k);
                }
            }
            let Some(p) = p.filter(|_| best > tiny) else {
                // what is left must be negligible as a whole, not only on the diagonal
                let mut rest = 0.0f64;
                for r in (0..m).filter(|&r| !used[r]) {
                    for c in (0..m).filter(|&c| !used[c]) {
                        rest = rest.max(a[r * m + c].abs());
                    }
                }
                return (rest <= tiny).then_some(out);
            };
            let d = a[p * m + p];
            let root = d.abs().sqrt();
            let start = out.w.len();
            out.w
                .extend((0..m).map(|r| if used[r] { 0.0 } else { a[r * m + p] / root }));
            out.sign.push(d.signum());
            used[p] = true;
            // Schur complement: a ← a − σ w wᵀ on the rows and columns not used yet
            let w = &out.w[start..];
            let s = d.signum();
            for r in 0..m {
                if used[r] {
                    continue;
                }
                for c in 0..m {
                    if !used[c] {
                        a[r * m + c] -= s * w[r] * w[c];
                    }
                }
            }
        }
    }

    /// The same change one level down, `Pᵀ w_k` for every vector (`p` the prolongator from
    /// the next level to this one's DOFs `idx`). `pos` is a scratch array of length
    /// `p.ncols()` filled with `u32::MAX` (restored on return).
    pub(crate) fn restrict(&self, p: &CsrMatrix<f64>, pos: &mut [u32]) -> Self {
        let (off, cols, vals) = p.csr_data();
        let mut idx: Vec<usize> = Vec::new();
        for &i in &self.idx {
            for &c in &cols[off[i]..off[i + 1]] {
                if pos[c] == u32::MAX {
                    pos[c] = 0;
                    idx.push(c);
                }
            }
        }
        idx.sort_unstable();
        for (k, &c) in idx.iter().enumerate() {
            pos[c] = k as u32;
        }
        let m = idx.len();
        let mut w = vec![0.0; self.rank() * m];
        for k in 0..self.rank() {
            let out = &mut w[k * m..(k + 1) * m];
            for (&i, &wi) in self.idx.iter().zip(self.vector(k)) {
                if wi == 0.0 {
                    continue;
                }
                for q in off[i]..off[i + 1] {
                    out[pos[cols[q]] as usize] += vals[q] * wi;
                }
            }
        }
        for &c in &idx {
            pos[c] = u32::MAX;
        }
        LowRank {
            idx,
            w,
            sign: self.sign.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense `m × m` matrix of a low-rank change over its `idx`.
    fn dense(lr: &LowRank) -> Vec<f64> {
        let m = lr.idx.len();
        let mut a = vec![0.0; m * m];
        for k in 0..lr.rank() {
            let w = lr.vector(k);
            for r in 0..m {
                for c in 0..m {
                    a[r * m + c] += lr.sign[k] * w[r] * w[c];
                }
            }
        }
        a
    }

    #[test]
    fn factors_a_semidefinite_change_exactly_with_its_rank() {
        // −(u uᵀ + v vᵀ) over DOFs 3, 7, 8, 20: rank 2, negative.
        let dofs = [3, 7, 8, 20];
        let u = [1.0, -2.0, 0.5, 3.0];
        let v = [0.0, 1.0, 4.0, -1.0];
        let mut entries = Vec::new();
        for r in 0..4 {
            for c in 0..4 {
                entries.push((dofs[r], dofs[c], -(u[r] * u[c] + v[r] * v[c])));
            }
        }
        let lr = LowRank::from_entries(&entries, 100).expect("factored");
        assert_eq!(lr.idx, dofs);
        assert_eq!(lr.rank(), 2);
        assert!(lr.sign.iter().all(|&s| s == -1.0));
        for (&(_, _, e), (r, c)) in entries
            .iter()
            .zip((0..4).flat_map(|r| (0..4).map(move |c| (r, c))))
        {
            let got = dense(&lr)[r * 4 + c];
            assert!(
                (got - e).abs() <= 1e-14 * 20.0,
                "({r}, {c}): {got} against {e}"
            );
        }
        assert!(
            LowRank::from_entries(&entries, 3).is_none(),
            "too many DOFs"
        );
    }

    #[test]
    fn refuses_an_indefinite_change_without_diagonal() {
        // [[0, 1], [1, 0]]: no diagonal pivot, off-diagonal entries left
        let entries = [(0, 1, 1.0), (1, 0, 1.0)];
        assert!(LowRank::from_entries(&entries, 10).is_none());
        // an indefinite change with a diagonal: factored with both signs
        let entries = [(0, 0, 1.0), (1, 1, -2.0), (0, 1, 0.5), (1, 0, 0.5)];
        let lr = LowRank::from_entries(&entries, 10).expect("factored");
        let d = dense(&lr);
        for (got, want) in d.iter().zip([1.0, 0.5, 0.5, -2.0]) {
            assert!((got - want).abs() < 1e-15, "{d:?}");
        }
        assert_eq!(lr.rank(), 2);
    }

    #[test]
    fn restriction_is_p_transpose_times_each_vector() {
        // P: 3 fine DOFs → 2 coarse
        let mut coo = nalgebra_sparse::CooMatrix::new(3, 2);
        for (i, j, v) in [(0, 0, 1.0), (1, 0, 0.5), (1, 1, 0.5), (2, 1, 2.0)] {
            coo.push(i, j, v);
        }
        let p = CsrMatrix::from(&coo);
        let lr = LowRank {
            idx: vec![1, 2],
            w: vec![2.0, 1.0, -1.0, 3.0],
            sign: vec![1.0, -1.0],
        };
        let mut pos = vec![u32::MAX; 2];
        let down = lr.restrict(&p, &mut pos);
        assert_eq!(down.idx, vec![0, 1]);
        // Pᵀ [0, 2, 1] = [1, 1 + 2]; Pᵀ [0, −1, 3] = [−0.5, −0.5 + 6]
        assert_eq!(down.w, vec![1.0, 3.0, -0.5, 5.5]);
        assert_eq!(down.sign, lr.sign);
        assert!(pos.iter().all(|&x| x == u32::MAX));
    }
}
