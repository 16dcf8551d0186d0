//! Exact local solves on the damaged first-level aggregates of the fine level (a
//! multiplicative Schwarz step beside the Chebyshev smoother).
//!
//! PROTOTYPE (issue #25): the soft modes that slow the late solves live on aggregates whose
//! intact beams form a tree (docs/benchmarks.md 5i). Here every aggregate with fewer than
//! `c` intact couplings per node gets its free DOFs' block of the fine matrix factored
//! (dense Cholesky), and the V-cycle's fine level solves these blocks one after the other
//! after pre-smoothing and, in the reverse order, before post-smoothing.

use nalgebra_sparse::CsrMatrix;

use crate::single::single_index;

/// One aggregate's factored block.
#[derive(Debug, Clone)]
struct Patch {
    /// Its free fine DOFs (node-major indices).
    dofs: Vec<u32>,
    /// Lower Cholesky factor, row-major `n × n`.
    l: Vec<f64>,
}

/// The patches of the fine level.
#[derive(Debug, Clone)]
pub(crate) struct Patches {
    /// Aggregate of each fine node (`u32::MAX`: none).
    agg_of: Vec<u32>,
    /// Nodes of each aggregate.
    members: Vec<Vec<u32>>,
    /// Active patch of each aggregate.
    patches: Vec<Option<Patch>>,
    /// Aggregates to recompute.
    stale: Vec<bool>,
    /// Couplings per node below which an aggregate is a patch.
    c: f64,
}

impl Patches {
    /// From the environment (`BF_PATCH_C`); `None` when unset or zero.
    pub(crate) fn from_env(a: &CsrMatrix<f64>, free: &[bool], agg: &[u32]) -> Option<Self> {
        let c: f64 = std::env::var("BF_PATCH_C").ok()?.parse().ok()?;
        if c <= 0.0 {
            return None;
        }
        let n_agg = agg.iter().filter(|&&g| g != u32::MAX).map(|&g| g as usize + 1).max()?;
        let mut members = vec![Vec::new(); n_agg];
        for (k, &g) in agg.iter().enumerate() {
            if g != u32::MAX {
                members[g as usize].push(k as u32);
            }
        }
        let mut p = Self {
            agg_of: agg.to_vec(),
            members,
            patches: vec![None; n_agg],
            stale: vec![true; n_agg],
            c,
        };
        p.refresh(a, free);
        Some(p)
    }

    /// Marks node `k`'s aggregate for recomputation.
    pub(crate) fn mark(&mut self, k: usize) {
        if let Some(&g) = self.agg_of.get(k)
            && g != u32::MAX
        {
            self.stale[g as usize] = true;
        }
    }

    /// Marks every aggregate.
    pub(crate) fn mark_all(&mut self) {
        self.stale.iter_mut().for_each(|s| *s = true);
    }

    /// Recomputes the marked aggregates.
    pub(crate) fn refresh(&mut self, a: &CsrMatrix<f64>, free: &[bool]) {
        for g in 0..self.members.len() {
            if self.stale[g] {
                self.stale[g] = false;
                self.patches[g] = self.build(a, free, g);
            }
        }
        if std::env::var("BF_PATCH_V").is_ok() {
            let act: Vec<usize> = self.patches.iter().flatten().map(|p| p.dofs.len()).collect();
            eprintln!("patches {} of {}, dofs {}", act.len(), self.patches.len(), act.iter().sum::<usize>());
        }
    }

    fn build(&self, a: &CsrMatrix<f64>, free: &[bool], g: usize) -> Option<Patch> {
        let (off, cols, vals) = a.csr_data();
        let nodes = &self.members[g];
        let in_agg = |j: usize| self.agg_of[j / 6] as usize == g;
        // couplings: node pairs (i < j) inside with a non-zero entry
        let mut couplings = 0usize;
        let mut live = 0usize;
        for &k in nodes {
            let k = k as usize;
            if (0..6).any(|c| free[6 * k + c]) {
                live += 1;
            }
            let mut seen: Vec<usize> = Vec::new();
            for i in 6 * k..6 * k + 6 {
                for p in off[i]..off[i + 1] {
                    let j = cols[p] / 6;
                    if j > k && vals[p] != 0.0 && in_agg(cols[p]) && !seen.contains(&j) {
                        seen.push(j);
                    }
                }
            }
            couplings += seen.len();
        }
        if live == 0 || couplings as f64 >= self.c * live as f64 {
            return None;
        }
        let dofs: Vec<u32> = nodes
            .iter()
            .flat_map(|&k| (0..6).map(move |c| 6 * k + c))
            .filter(|&d| free[d as usize])
            .collect();
        let n = dofs.len();
        let mut pos = std::collections::HashMap::with_capacity(n);
        for (i, &d) in dofs.iter().enumerate() {
            pos.insert(d as usize, i);
        }
        let mut m = vec![0.0; n * n];
        for (i, &d) in dofs.iter().enumerate() {
            let d = d as usize;
            for p in off[d]..off[d + 1] {
                if let Some(&j) = pos.get(&cols[p]) {
                    m[i * n + j] = vals[p];
                }
            }
        }
        // Cholesky, lower, in place
        for j in 0..n {
            let mut s = m[j * n + j];
            for k in 0..j {
                s -= m[j * n + k] * m[j * n + k];
            }
            if s <= 1e-12 * m[j * n + j].abs().max(1e-300) {
                return None;
            }
            let djj = s.sqrt();
            m[j * n + j] = djj;
            for i in j + 1..n {
                let mut s = m[i * n + j];
                for k in 0..j {
                    s -= m[i * n + k] * m[j * n + k];
                }
                m[i * n + j] = s / djj;
            }
        }
        Some(Patch { dofs, l: m })
    }

    /// The local solves in order (`forward`) or reversed, on the single-precision `x` and
    /// `r` (component stride `stride`): `x += A_pp⁻¹ r_p`, then `r -= A (that)`.
    pub(crate) fn apply(
        &self,
        y: &mut Vec<f64>,
        a: &CsrMatrix<f64>,
        x: &mut [f32],
        r: &mut [f32],
        stride: usize,
        forward: bool,
    ) {
        let (off, cols, vals) = a.csr_data();
        let count = self.patches.len();
        for t in 0..count {
            let g = if forward { t } else { count - 1 - t };
            let Some(p) = &self.patches[g] else { continue };
            let n = p.dofs.len();
            y.clear();
            y.extend(p.dofs.iter().map(|&d| f64::from(r[single_index(d as usize, stride)])));
            // L y' = y
            for i in 0..n {
                let row = &p.l[i * n..i * n + i];
                let s: f64 = row.iter().zip(&y[..i]).map(|(l, v)| l * v).sum();
                y[i] = (y[i] - s) / p.l[i * n + i];
            }
            // Lᵀ δ = y'
            for i in (0..n).rev() {
                let d = y[i] / p.l[i * n + i];
                y[i] = d;
                for k in 0..i {
                    y[k] -= p.l[i * n + k] * d;
                }
            }
            for (&d, &v) in p.dofs.iter().zip(y.iter()) {
                let d = d as usize;
                x[single_index(d, stride)] += v as f32;
                for q in off[d]..off[d + 1] {
                    r[single_index(cols[q], stride)] -= (vals[q] * v) as f32;
                }
            }
        }
    }
}
