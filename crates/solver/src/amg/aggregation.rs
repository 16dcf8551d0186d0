//! Aggregates: the caller's first-level map (checked and renumbered), structured-grid
//! boxes, and the automatic greedy aggregation of the coarse levels.

use nalgebra_sparse::CsrMatrix;

use super::blocks::Blocks;
use crate::error::SolverError;

/// Marks a block that belongs to no aggregate (e.g. a fully constrained node).
pub const NOT_AGGREGATED: u32 = u32::MAX;

/// Aggregates of `size[0] × size[1] × size[2]` blocks on a structured grid of
/// `dims[0] × dims[1] × dims[2]` blocks numbered x-fastest (`b = x + dims[0] (y + dims[1] z)`).
///
/// Along each axis the grid is cut into `max(1, round(dims / size))` slabs of nearly equal
/// width (widths differ by at most one), so no thin leftover slab is produced: 8 nodes with
/// size 3 give widths 3, 3, 2. Aggregate ids are numbered x-fastest too. A zero `size`
/// component is treated as 1; a zero `dims` component gives an empty map.
///
/// ```
/// let agg = solver::box_aggregates([4, 1, 1], [2, 1, 1]);
/// assert_eq!(agg, vec![0, 0, 1, 1]);
/// ```
pub fn box_aggregates(dims: [usize; 3], size: [usize; 3]) -> Vec<u32> {
    let total = dims[0] * dims[1] * dims[2];
    if total == 0 {
        return Vec::new();
    }
    let slabs: [usize; 3] =
        std::array::from_fn(|d| ((dims[d] + size[d].max(1) / 2) / size[d].max(1)).max(1));
    let slab = |d: usize, x: usize| x * slabs[d] / dims[d];
    let mut out = Vec::with_capacity(total);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let id = slab(0, x) + slabs[0] * (slab(1, y) + slabs[1] * slab(2, z));
                out.push(id as u32);
            }
        }
    }
    out
}

/// Checks a caller's aggregate map (one id per block, `< nblocks` or [`NOT_AGGREGATED`]) and
/// renumbers the ids that occur to `0 .. count` in increasing id order.
pub(crate) fn compact(
    aggregates: &[u32],
    nblocks: usize,
) -> Result<(Vec<u32>, usize), SolverError> {
    if aggregates.len() != nblocks {
        return Err(SolverError::DimensionMismatch {
            expected: nblocks,
            found: aggregates.len(),
        });
    }
    let mut map = vec![NOT_AGGREGATED; nblocks];
    for (block, &id) in aggregates.iter().enumerate() {
        if id == NOT_AGGREGATED {
            continue;
        }
        if id as usize >= nblocks {
            return Err(SolverError::AggregateOutOfRange {
                block,
                aggregate: id,
                limit: nblocks,
            });
        }
        map[id as usize] = 0;
    }
    let mut count = 0u32;
    for m in map.iter_mut() {
        if *m == 0 {
            *m = count;
            count += 1;
        }
    }
    let out = aggregates
        .iter()
        .map(|&id| {
            if id == NOT_AGGREGATED {
                NOT_AGGREGATED
            } else {
                map[id as usize]
            }
        })
        .collect();
    Ok((out, count as usize))
}

/// Strength graph between the blocks of a level: block `I` is strongly connected to
/// `J ≠ I` when `‖A_IJ‖_F² > θ² ‖A_II‖_F ‖A_JJ‖_F` and `A_IJ ≠ 0`.
struct StrengthGraph {
    ptr: Vec<usize>,
    nbrs: Vec<u32>,
    weight: Vec<f64>,
}

impl StrengthGraph {
    fn new(a: &CsrMatrix<f64>, blocks: &Blocks, theta: f64) -> Self {
        let nb = blocks.len();
        let dof_block = blocks.dof_to_block();
        let (offsets, cols, vals) = a.csr_data();
        // Squared Frobenius norms of all block couplings, row of blocks by row of blocks.
        let mut acc = vec![0.0f64; nb];
        let mut seen = vec![false; nb];
        let mut touched: Vec<u32> = Vec::new();
        let mut diag = vec![0.0f64; nb];
        let mut raw: Vec<(u32, u32, f64)> = Vec::new();
        for bi in 0..nb {
            for row in blocks.range(bi) {
                for p in offsets[row]..offsets[row + 1] {
                    let bj = dof_block[cols[p]];
                    if !seen[bj as usize] {
                        seen[bj as usize] = true;
                        touched.push(bj);
                    }
                    acc[bj as usize] += vals[p] * vals[p];
                }
            }
            touched.sort_unstable();
            for &bj in &touched {
                let v = acc[bj as usize];
                if bj as usize == bi {
                    diag[bi] = v.sqrt();
                } else if v > 0.0 {
                    raw.push((bi as u32, bj, v));
                }
                acc[bj as usize] = 0.0;
                seen[bj as usize] = false;
            }
            touched.clear();
        }
        let mut ptr = vec![0usize; nb + 1];
        let mut nbrs = Vec::new();
        let mut weight = Vec::new();
        for &(bi, bj, v) in &raw {
            if v > theta * theta * diag[bi as usize] * diag[bj as usize] {
                ptr[bi as usize + 1] += 1;
                nbrs.push(bj);
                weight.push(v);
            }
        }
        for k in 0..nb {
            ptr[k + 1] += ptr[k];
        }
        Self { ptr, nbrs, weight }
    }

    fn neighbours(&self, k: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.ptr[k]..self.ptr[k + 1];
        self.nbrs[r.clone()]
            .iter()
            .zip(&self.weight[r])
            .map(|(&j, &w)| (j as usize, w))
    }
}

/// Greedy smoothed-aggregation coarsening of the blocks of a level (Vaněk, Mandel & Brezina
/// 1996): (1) a block whose strong neighbours are all free becomes the root of an aggregate
/// made of it and them; (2) left-over blocks join the phase-1 aggregate they are most
/// strongly connected to; (3) what is still left forms aggregates with its free strong
/// neighbours. Blocks are visited in index order, so the result is deterministic. Empty
/// blocks are not aggregated. Returns the map and the number of aggregates.
pub(crate) fn greedy(a: &CsrMatrix<f64>, blocks: &Blocks, theta: f64) -> (Vec<u32>, usize) {
    let nb = blocks.len();
    let graph = StrengthGraph::new(a, blocks, theta);
    let mut agg = vec![NOT_AGGREGATED; nb];
    let mut count = 0u32;
    let empty = |k: usize| blocks.range(k).is_empty();
    // Phase 1.
    for k in 0..nb {
        if empty(k) || agg[k] != NOT_AGGREGATED {
            continue;
        }
        let mut has_neighbour = false;
        let mut all_free = true;
        for (j, _) in graph.neighbours(k) {
            has_neighbour = true;
            all_free &= agg[j] == NOT_AGGREGATED;
        }
        if has_neighbour && all_free {
            agg[k] = count;
            for (j, _) in graph.neighbours(k) {
                agg[j] = count;
            }
            count += 1;
        }
    }
    // Phase 2: join the strongest phase-1 neighbour (ties: lowest block index).
    let phase1 = agg.clone();
    for k in 0..nb {
        if empty(k) || agg[k] != NOT_AGGREGATED {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for (j, w) in graph.neighbours(k) {
            if phase1[j] != NOT_AGGREGATED && best.is_none_or(|(bw, _)| w > bw) {
                best = Some((w, phase1[j]));
            }
        }
        if let Some((_, id)) = best {
            agg[k] = id;
        }
    }
    // Phase 3.
    for k in 0..nb {
        if empty(k) || agg[k] != NOT_AGGREGATED {
            continue;
        }
        agg[k] = count;
        for (j, _) in graph.neighbours(k) {
            if agg[j] == NOT_AGGREGATED {
                agg[j] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// Splits every aggregate into its connected components in the graph of non-zero block
/// couplings (e.g. across a crack, the two sides of an aggregate are not coupled), then
/// merges components made of a single block into the neighbouring multi-block component
/// they are most strongly coupled to, if any. Components are numbered in the order of
/// their first block. Returns the new map and count.
pub(crate) fn split_disconnected(
    a: &CsrMatrix<f64>,
    blocks: &Blocks,
    aggregates: &[u32],
) -> (Vec<u32>, usize) {
    let nb = blocks.len();
    let graph = StrengthGraph::new(a, blocks, 0.0);
    let mut comp = vec![NOT_AGGREGATED; nb];
    let mut size: Vec<usize> = Vec::new();
    let mut stack = Vec::new();
    for k in 0..nb {
        if aggregates[k] == NOT_AGGREGATED || comp[k] != NOT_AGGREGATED {
            continue;
        }
        let id = size.len() as u32;
        comp[k] = id;
        let mut count = 1;
        stack.push(k);
        while let Some(i) = stack.pop() {
            for (j, _) in graph.neighbours(i) {
                if comp[j] == NOT_AGGREGATED && aggregates[j] == aggregates[k] {
                    comp[j] = id;
                    count += 1;
                    stack.push(j);
                }
            }
        }
        size.push(count);
    }
    // Single blocks join their strongest multi-block neighbour (decided on the split map).
    let mut merged = comp.clone();
    for k in 0..nb {
        let c = comp[k];
        if c == NOT_AGGREGATED || size[c as usize] > 1 {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for (j, w) in graph.neighbours(k) {
            let cj = comp[j];
            if cj != NOT_AGGREGATED && size[cj as usize] > 1 && best.is_none_or(|(bw, _)| w > bw) {
                best = Some((w, cj));
            }
        }
        if let Some((_, cj)) = best {
            merged[k] = cj;
        }
    }
    // Renumber in order of first block.
    let mut new_id = vec![NOT_AGGREGATED; size.len()];
    let mut count = 0u32;
    for m in merged.iter_mut() {
        if *m == NOT_AGGREGATED {
            continue;
        }
        let c = *m as usize;
        if new_id[c] == NOT_AGGREGATED {
            new_id[c] = count;
            count += 1;
        }
        *m = new_id[c];
    }
    (merged, count as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_are_balanced() {
        let agg = box_aggregates([8, 1, 1], [3, 1, 1]);
        assert_eq!(agg, vec![0, 0, 0, 1, 1, 1, 2, 2]);
        let agg = box_aggregates([2, 2, 2], [2, 2, 2]);
        assert_eq!(agg, vec![0; 8]);
        let agg = box_aggregates([3, 3, 1], [1, 3, 1]);
        assert_eq!(agg, vec![0, 1, 2, 0, 1, 2, 0, 1, 2]);
    }

    #[test]
    fn compact_renumbers_and_rejects_out_of_range_ids() {
        let (map, count) = compact(&[5, NOT_AGGREGATED, 2, 5, 2, 0], 6).expect("valid");
        assert_eq!(count, 3);
        assert_eq!(map, vec![2, NOT_AGGREGATED, 1, 2, 1, 0]);
        assert!(matches!(
            compact(&[0, 7], 2),
            Err(SolverError::AggregateOutOfRange {
                block: 1,
                aggregate: 7,
                limit: 2
            })
        ));
    }

    #[test]
    fn disconnected_aggregates_are_split_and_single_blocks_merged() {
        use nalgebra_sparse::CooMatrix;
        // Chain 0-1-2  3-4 (no coupling 2-3), plus block 5 coupled only to 4.
        let mut coo = CooMatrix::new(6, 6);
        for i in 0..6 {
            coo.push(i, i, 2.0);
        }
        for (i, j) in [(0, 1), (1, 2), (3, 4), (4, 5)] {
            coo.push(i, j, -1.0);
            coo.push(j, i, -1.0);
        }
        coo.push(2, 3, 0.0); // stored zero: not a coupling
        coo.push(3, 2, 0.0);
        let a = CsrMatrix::from(&coo);
        let blocks = Blocks::uniform(6, 1);
        let (map, count) = split_disconnected(&a, &blocks, &[0, 0, 0, 0, 0, 1]);
        assert_eq!(count, 2);
        assert_eq!(map, vec![0, 0, 0, 1, 1, 1]);
    }
}
