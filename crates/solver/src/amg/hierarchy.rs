//! The multilevel hierarchy: setup, Galerkin recomputation with fixed prolongators, and the
//! incremental update after a local change of the fine matrix.

use nalgebra_sparse::CsrMatrix;

use super::aggregation::{compact, greedy, split_disconnected};
use super::blocks::{BlockInverse, Blocks};
use super::coarse::DenseCholesky;
use super::fine_f32::FineF32;
use super::fine_rows::FineRows;
use super::galerkin::{LocalDelta, add_delta, galerkin, restrict_delta};
use super::grouped::GroupedRows;
use super::low_rank::LowRank;
use super::settings::AmgSettings;
use super::tentative::tentative;
use super::{eigen, par, prolongator};
use crate::error::SolverError;

/// The coarsest level may exceed `max_coarse_dofs` (when coarsening stalls or `max_levels`
/// is reached) up to this factor; beyond it the dense solve would be unreasonable.
const COARSE_OVERSHOOT: usize = 8;

/// Local coarse changes involving more coarse DOFs than this are not propagated
/// incrementally: the Galerkin products below are recomputed instead.
const MAX_LOCAL_DELTA: usize = 1500;

/// Fine changes over at most this many DOFs reach the coarsest level as rank-one updates
/// of its factor ([`LowRank`]); larger ones (big pieces taken out at once) refactor it.
/// A broken beam changes 12.
const MAX_LOW_RANK_DOFS: usize = 48;

/// A smoothed level: its operator, smoother data and the prolongator to the next level.
#[derive(Debug, Clone)]
pub(crate) struct Level {
    /// Level operator. On the fine level: a copy of the fine matrix with the rows and
    /// columns of constrained DOFs zeroed (same pattern as the caller's matrix).
    pub(crate) a: CsrMatrix<f64>,
    pub(crate) blocks: Blocks,
    pub(crate) dinv: BlockInverse,
    /// Estimate of `λ_max(D⁻¹A)` from the last setup (no safety factor).
    pub(crate) lambda: f64,
    /// Prolongator to the next level (its transpose is formed when a Galerkin product is
    /// recomputed, and kept only grouped, for the V-cycle).
    pub(crate) p: CsrMatrix<f64>,
    /// `P` grouped by this level's blocks and `Pᵀ` by the next level's, for the V-cycle.
    pub(crate) p_rows: GroupedRows,
    pub(crate) pt_rows: GroupedRows,
    /// The level operator grouped by blocks, for the V-cycle (levels below the fine one;
    /// the fine level is applied by its CSR copy or the caller's operator).
    pub(crate) a_rows: Option<GroupedRows>,
}

/// The coarsest level, solved exactly.
#[derive(Debug, Clone)]
pub(crate) struct Coarsest {
    pub(crate) a: CsrMatrix<f64>,
    pub(crate) blocks: Blocks,
    pub(crate) chol: DenseCholesky,
}

/// All levels. Level 0 (the fine level) is `levels[0]`, or `coarsest` when there are no
/// smoothed levels; only level 0 carries the mask.
#[derive(Debug, Clone)]
pub(crate) struct Hierarchy {
    pub(crate) levels: Vec<Level>,
    pub(crate) coarsest: Coarsest,
    pub(crate) free: Vec<bool>,
    /// DOFs per fine block.
    pub(crate) block: usize,
    /// The fine level in `f32` (`6 × 6` blocks, [`AmgSettings::fine_f32`]).
    pub(crate) fine_f32: Option<FineF32>,
}

/// Reusable buffers of [`Hierarchy::update`].
#[derive(Debug, Clone, Default)]
pub(crate) struct UpdateScratch {
    /// Per fine block: listed as changed.
    changed: Vec<bool>,
    /// Per level below the fine one: `u32::MAX`-filled position maps.
    pos: Vec<Vec<u32>>,
    /// Per level: `u32::MAX`-filled block markers.
    touched: Vec<Vec<bool>>,
}

/// `a` with the rows and columns of constrained DOFs zeroed (pattern kept).
pub(crate) fn masked_copy(a: &CsrMatrix<f64>, free: &[bool]) -> CsrMatrix<f64> {
    let mut out = a.clone();
    mask_in_place(&mut out, free);
    out
}

/// Zeroes the rows and columns of constrained DOFs of `a` (pattern kept).
pub(crate) fn mask_in_place(a: &mut CsrMatrix<f64>, free: &[bool]) {
    let (offsets, cols, vals) = a.csr_data_mut();
    for i in 0..free.len() {
        for p in offsets[i]..offsets[i + 1] {
            if !(free[i] && free[cols[p]]) {
                vals[p] = 0.0;
            }
        }
    }
}

impl Hierarchy {
    /// No levels: the stand-in while a rebuild runs (and after a failed one). Its
    /// [`is_placeholder`](Self::is_placeholder) is true; the V-cycle is not run on it.
    pub(crate) fn placeholder(dim: usize, block: usize) -> Self {
        let a = CsrMatrix::zeros(0, 0);
        Self {
            levels: Vec::new(),
            coarsest: Coarsest {
                chol: DenseCholesky::new(&a, None).expect("an empty matrix factors"),
                a,
                blocks: Blocks::uniform(0, block),
            },
            free: vec![false; dim],
            block,
            fine_f32: None,
        }
    }

    /// Whether this is a [`placeholder`](Self::placeholder).
    pub(crate) fn is_placeholder(&self) -> bool {
        self.coarsest.a.nrows() == 0 && !self.free.is_empty()
    }

    /// Builds the hierarchy, masking `a` in place and keeping it as the fine copy.
    /// `near_null` is row-major `n × k`; `aggregates` is the caller's (unchecked)
    /// first-level map.
    pub(crate) fn build(
        mut a: CsrMatrix<f64>,
        free: &[bool],
        block: usize,
        aggregates: &[u32],
        near_null: &[f64],
        k: usize,
        settings: &AmgSettings,
    ) -> Result<Self, SolverError> {
        let n = a.nrows();
        mask_in_place(&mut a, free);
        let mut cur_a = a;
        let mut cur_blocks = Blocks::uniform(n / block, block);
        let mut cur_nn = near_null.to_vec();
        let mut levels: Vec<Level> = Vec::new();
        let free_count = free.iter().filter(|&&f| f).count();
        let mut cur_free_dofs = free_count;
        loop {
            let depth = levels.len();
            let level_free = if depth == 0 { Some(free) } else { None };
            if cur_free_dofs <= settings.max_coarse_dofs || depth + 1 >= settings.max_levels {
                break;
            }
            let (agg, count) = if depth == 0 {
                let (agg, count) = compact(aggregates, cur_blocks.len())?;
                if settings.split_disconnected {
                    split_disconnected(&cur_a, &cur_blocks, &agg)
                } else {
                    (agg, count)
                }
            } else {
                greedy(&cur_a, &cur_blocks, settings.strength_threshold)
            };
            let dinv = BlockInverse::new(&cur_a, &cur_blocks, level_free)?;
            let tent = tentative(
                &cur_blocks,
                level_free,
                &agg,
                count,
                &cur_nn,
                k,
                settings.drop_tolerance,
            );
            let nc = tent.coarse_blocks.dofs();
            if nc == 0 || nc as f64 > settings.max_coarsening_ratio * cur_free_dofs as f64 {
                break;
            }
            let lambda = eigen::lambda_max(
                &cur_a,
                &dinv,
                &cur_blocks,
                level_free,
                settings.eigen_iterations,
            )?;
            let p = if settings.prolongator_damping > 0.0 {
                let smoothed = prolongator::smooth(
                    &cur_a,
                    &cur_blocks,
                    &dinv,
                    &tent.p,
                    settings.prolongator_damping / lambda,
                );
                drop(tent.p);
                smoothed
            } else {
                tent.p
            };
            let pt = par::transpose(&p);
            let next_a = galerkin(&p, &pt, &cur_a);
            let p_rows = GroupedRows::fixed(&p, &cur_blocks);
            let pt_rows = GroupedRows::fixed(&pt, &tent.coarse_blocks);
            drop(pt);
            let a_rows = (depth > 0).then(|| GroupedRows::new(&cur_a, &cur_blocks));
            levels.push(Level {
                a: std::mem::replace(&mut cur_a, next_a),
                blocks: std::mem::replace(&mut cur_blocks, tent.coarse_blocks),
                dinv,
                lambda,
                p,
                p_rows,
                pt_rows,
                a_rows,
            });
            cur_nn = tent.coarse_near_null;
            cur_free_dofs = nc;
        }
        let limit = COARSE_OVERSHOOT * settings.max_coarse_dofs.max(1);
        if cur_free_dofs > limit {
            return Err(SolverError::CoarseningStalled {
                level: levels.len(),
                dofs: cur_free_dofs,
                limit,
            });
        }
        let coarse_free = if levels.is_empty() { Some(free) } else { None };
        let chol = DenseCholesky::new(&cur_a, coarse_free)?;
        let fine_f32 = (block == 6 && settings.fine_f32)
            .then(|| {
                levels
                    .first()
                    .map(|l| FineF32::new(l.blocks.len(), &l.pt_rows, &l.dinv))
            })
            .flatten();
        Ok(Self {
            levels,
            coarsest: Coarsest {
                a: cur_a,
                blocks: cur_blocks,
                chol,
            },
            free: free.to_vec(),
            block,
            fine_f32,
        })
    }

    /// Number of levels, the coarsest included.
    pub(crate) fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// The operator of level `l`.
    pub(crate) fn operator(&self, l: usize) -> &CsrMatrix<f64> {
        if l < self.levels.len() {
            &self.levels[l].a
        } else {
            &self.coarsest.a
        }
    }

    fn operator_mut(&mut self, l: usize) -> &mut CsrMatrix<f64> {
        if l < self.levels.len() {
            &mut self.levels[l].a
        } else {
            &mut self.coarsest.a
        }
    }

    /// Recomputes every operator from the new fine matrix with the prolongators kept.
    pub(crate) fn recompute(
        &mut self,
        a: &CsrMatrix<f64>,
        free: &[bool],
    ) -> Result<(), SolverError> {
        self.free.copy_from_slice(free);
        *self.operator_mut(0) = masked_copy(a, free);
        self.recompute_below(0)
    }

    /// Recomputes the block inverses of levels `≥ from` and the Galerkin operators of the
    /// levels below `from`, then refactors the coarsest level.
    fn recompute_below(&mut self, from: usize) -> Result<(), SolverError> {
        for l in from..self.levels.len() {
            let next = {
                let lev = &self.levels[l];
                galerkin(&lev.p, &par::transpose(&lev.p), &lev.a)
            };
            let free = (l == 0).then_some(self.free.as_slice());
            let lev = &self.levels[l];
            let dinv = BlockInverse::new(&lev.a, &lev.blocks, free)?;
            self.levels[l].dinv = dinv;
            if l == 0
                && let Some(fine_f32) = &mut self.fine_f32
            {
                fine_f32.refresh_all(&self.levels[0].dinv);
            }
            *self.operator_mut(l + 1) = next;
            if let Some(lev) = self.levels.get_mut(l + 1) {
                lev.a_rows = Some(GroupedRows::new(&lev.a, &lev.blocks));
            }
        }
        self.refactor_coarsest()
    }

    fn refactor_coarsest(&mut self) -> Result<(), SolverError> {
        let free = self.levels.is_empty().then_some(self.free.as_slice());
        let Coarsest { a, chol, .. } = &mut self.coarsest;
        chol.refactor(a, free)
    }

    /// Incremental update: the rows (and, by symmetry, columns) of the fine blocks listed in
    /// `changed` (plus those whose mask entries changed) took new values in `a`; everything
    /// else is unchanged. Prolongators stay fixed; the Galerkin operators are updated by
    /// `Pᵀ ΔA P`, level by level.
    pub(crate) fn update(
        &mut self,
        a: FineRows<'_>,
        free: &[bool],
        changed: &[usize],
        scratch: &mut UpdateScratch,
    ) -> Result<(), SolverError> {
        let block = self.block;
        let nblocks = self.free.len() / block;
        // The changed fine blocks: listed ones and those with a changed mask entry.
        scratch.changed.clear();
        scratch.changed.resize(nblocks, false);
        for &k in changed {
            scratch.changed[k] = true;
        }
        for (i, (&new, &old)) in free.iter().zip(&self.free).enumerate() {
            if new != old {
                scratch.changed[i / block] = true;
            }
        }
        let list: Vec<usize> = (0..nblocks).filter(|&k| scratch.changed[k]).collect();
        self.free.copy_from_slice(free);
        let entries = self.update_fine(a, block, &list, &scratch.changed)?;
        if self.levels.is_empty() {
            return self.refactor_coarsest();
        }
        for &k in &list {
            let lev = &mut self.levels[0];
            lev.dinv.update(&lev.a, &lev.blocks, Some(&self.free), k)?;
            if let Some(fine_f32) = &mut self.fine_f32 {
                fine_f32.refresh(&lev.dinv, k);
            }
        }
        // Propagate the change down the levels.
        let depth = self.depth();
        scratch.pos.resize_with(depth, Vec::new);
        scratch.touched.resize_with(depth, Vec::new);
        let mut entries = entries;
        // the same change as signed outer products, for the coarsest factor
        let mut low_rank = LowRank::from_entries(&entries, MAX_LOW_RANK_DOFS);
        for l in 0..self.levels.len() {
            if entries.is_empty() {
                return Ok(());
            }
            let nc = self.operator(l + 1).nrows();
            let pos = &mut scratch.pos[l + 1];
            if pos.len() != nc {
                pos.clear();
                pos.resize(nc, u32::MAX);
            }
            let delta = match restrict_delta(&self.levels[l].p, &entries, pos, MAX_LOCAL_DELTA) {
                Some(d) => d,
                None => return self.recompute_below(l),
            };
            if !add_delta(self.operator_mut(l + 1), &delta, pos) {
                return self.recompute_below(l);
            }
            if l + 1 < self.levels.len() {
                let lev = &mut self.levels[l + 1];
                if let Some(g) = &mut lev.a_rows {
                    g.refresh_rows(&lev.a, &delta.idx);
                }
                self.update_blocks_of(l + 1, &delta, &mut scratch.touched[l + 1])?;
            }
            delta.entries(&mut entries);
            low_rank = low_rank.map(|lr| lr.restrict(&self.levels[l].p, pos));
        }
        if entries.is_empty() {
            return Ok(());
        }
        let Coarsest { a, chol, .. } = &mut self.coarsest;
        match low_rank {
            Some(change) if chol.update_low_rank(&change, a) => Ok(()),
            _ => self.refactor_coarsest(),
        }
    }

    /// Refreshes the block inverses of level `l` whose DOFs the change touches.
    fn update_blocks_of(
        &mut self,
        l: usize,
        delta: &LocalDelta,
        touched: &mut Vec<bool>,
    ) -> Result<(), SolverError> {
        let lev = &mut self.levels[l];
        let ptr = lev.blocks.ptr();
        if touched.len() != lev.blocks.len() {
            touched.clear();
            touched.resize(lev.blocks.len(), false);
        }
        let mut list = Vec::new();
        for (a, &dof) in delta.idx.iter().enumerate() {
            let m = delta.idx.len();
            if delta.vals[a * m..(a + 1) * m].iter().all(|v| *v == 0.0) {
                continue;
            }
            // Block of `dof`: the last block starting at or before it (blocks may be empty).
            let k = ptr.partition_point(|&s| s <= dof) - 1;
            if !touched[k] {
                touched[k] = true;
                list.push(k);
            }
        }
        let mut result = Ok(());
        for &k in &list {
            touched[k] = false;
            if result.is_ok() {
                result = lev.dinv.update(&lev.a, &lev.blocks, None, k);
            }
        }
        result
    }

    /// Copies the new (masked) values of the changed rows and their symmetric columns into
    /// the fine operator, returning the change `(i, j, new − old)` (both orders).
    fn update_fine(
        &mut self,
        a: FineRows<'_>,
        block: usize,
        list: &[usize],
        changed: &[bool],
    ) -> Result<Vec<(usize, usize, f64)>, SolverError> {
        let free = std::mem::take(&mut self.free);
        let result = update_fine_values(self.operator_mut(0), a, &free, block, list, changed);
        self.free = free;
        result
    }
}

fn pattern_error(row: usize) -> SolverError {
    SolverError::InvalidPattern {
        row,
        reason: "differs from the pattern the AMG hierarchy was built with",
    }
}

/// Copies the new (masked) values of the changed rows and their symmetric columns into
/// the fine copy `mine`, returning the change `(i, j, new − old)` (both orders). The new
/// rows come from the caller's matrix (its pattern checked first, so that a pattern error
/// leaves the values untouched) or from the caller's function; the entries `(j, i)` of
/// unchanged rows `j` in changed columns from the caller's matrix or, for a function, from
/// symmetry (the same change, entry for entry and in the same order, when the caller's
/// matrix is exactly symmetric).
fn update_fine_values(
    mine: &mut CsrMatrix<f64>,
    source: FineRows<'_>,
    free: &[bool],
    block: usize,
    list: &[usize],
    changed: &[bool],
) -> Result<Vec<(usize, usize, f64)>, SolverError> {
    let masked = |i: usize, j: usize, v: f64| if free[i] && free[j] { v } else { 0.0 };
    // New values of every changed row, checked before anything is written.
    let mut new_rows: Vec<f64> = Vec::new();
    {
        let (m_off, m_cols, _) = mine.csr_data();
        if let FineRows::Csr(a) = source
            && a.nnz() != mine.nnz()
        {
            return Err(pattern_error(0));
        }
        for &k in list {
            for i in k * block..(k + 1) * block {
                let cols = &m_cols[m_off[i]..m_off[i + 1]];
                match source {
                    FineRows::Csr(a) => {
                        let (a_off, a_cols, a_vals) = a.csr_data();
                        if a_off[i] != m_off[i]
                            || a_off[i + 1] != m_off[i + 1]
                            || a_cols[a_off[i]..a_off[i + 1]] != *cols
                        {
                            return Err(pattern_error(i));
                        }
                        new_rows.extend_from_slice(&a_vals[a_off[i]..a_off[i + 1]]);
                    }
                    FineRows::Computed(rows) => {
                        let start = new_rows.len();
                        new_rows.resize(start + cols.len(), 0.0);
                        rows(i, cols, &mut new_rows[start..]);
                    }
                }
            }
        }
    }
    if new_rows.iter().any(|v| !v.is_finite()) {
        return Err(SolverError::NonFinite { iterations: 0 });
    }
    let mut entries = Vec::new();
    let mut sym: Vec<(usize, usize, f64)> = Vec::new();
    {
        let (off, cols, vals) = mine.csr_data_mut();
        let mut at = 0;
        for &k in list {
            for i in k * block..(k + 1) * block {
                for p in off[i]..off[i + 1] {
                    let (j, v) = (cols[p], new_rows[at]);
                    at += 1;
                    let new = masked(i, j, v);
                    if new != vals[p] {
                        entries.push((i, j, new - vals[p]));
                        vals[p] = new;
                    }
                    if !changed[j / block] {
                        sym.push((j, i, v));
                    }
                }
            }
        }
    }
    // Entries (j, i) of unchanged rows j in the columns of changed DOFs i.
    for (j, i, v_ij) in sym {
        let (v, pm) = match (source, par::find(mine, j, i)) {
            (FineRows::Csr(a), pm) => match (par::find(a, j, i), pm) {
                (Some(pa), Some(pm)) => (a.values()[pa], pm),
                (None, None) => continue,
                _ => return Err(pattern_error(j)),
            },
            (FineRows::Computed(_), Some(pm)) => (v_ij, pm),
            (FineRows::Computed(_), None) => return Err(pattern_error(j)),
        };
        if !v.is_finite() {
            return Err(SolverError::NonFinite { iterations: 0 });
        }
        let new = masked(j, i, v);
        let old = mine.values()[pm];
        if new != old {
            entries.push((j, i, new - old));
            mine.values_mut()[pm] = new;
        }
    }
    Ok(entries)
}
