//! Prolongator smoothing: `P = (I − ω D⁻¹ A) P_tent`, one damped block-Jacobi step.

use nalgebra_sparse::CsrMatrix;

use super::blocks::{BlockInverse, Blocks};
use super::par;

/// Scratch of one worker: a sparse accumulator over the coarse columns.
struct Accumulator {
    /// Slot of every coarse column in `cols`, `u32::MAX` when absent.
    slot: Vec<u32>,
    cols: Vec<usize>,
    /// `cols.len() × block size` partial sums of `(A P_tent)` for the block's rows.
    sums: Vec<f64>,
    /// Cached result of the last block: first row, then per row its (column, value) pairs.
    block: usize,
    rows: Vec<Vec<(usize, f64)>>,
}

/// Smooths the tentative prolongator with `ω = damping / lambda_max` (`A` masked, `D⁻¹` the
/// masked block inverse, so rows of constrained DOFs come out empty). Exact zeros are
/// dropped. Rows are independent, so the result does not depend on the thread count.
pub(crate) fn smooth(
    a: &CsrMatrix<f64>,
    blocks: &Blocks,
    dinv: &BlockInverse,
    p_tent: &CsrMatrix<f64>,
    omega: f64,
) -> CsrMatrix<f64> {
    let n = a.nrows();
    let nc = p_tent.ncols();
    let dof_block = blocks.dof_to_block();
    let init = || Accumulator {
        slot: vec![u32::MAX; nc],
        cols: Vec::new(),
        sums: Vec::new(),
        block: usize::MAX,
        rows: Vec::new(),
    };
    par::build_rows(n, nc, init, |acc, i, cols, vals| {
        let k = dof_block[i] as usize;
        if acc.block != k {
            smooth_block(a, blocks, dinv, p_tent, omega, k, acc);
        }
        let r = i - blocks.range(k).start;
        for &(j, v) in &acc.rows[r] {
            cols.push(j);
            vals.push(v);
        }
    })
}

fn smooth_block(
    a: &CsrMatrix<f64>,
    blocks: &Blocks,
    dinv: &BlockInverse,
    p_tent: &CsrMatrix<f64>,
    omega: f64,
    k: usize,
    acc: &mut Accumulator,
) {
    let dofs = blocks.range(k);
    let s = dofs.len();
    let (a_off, a_cols, a_vals) = a.csr_data();
    let (p_off, p_cols, p_vals) = p_tent.csr_data();
    let Accumulator {
        slot,
        cols,
        sums,
        block,
        rows,
    } = acc;
    let mut touch = |c: usize, cols: &mut Vec<usize>, sums: &mut Vec<f64>| -> usize {
        if slot[c] == u32::MAX {
            slot[c] = cols.len() as u32;
            cols.push(c);
            sums.resize(sums.len() + s, 0.0);
        }
        slot[c] as usize
    };
    for (r, i) in dofs.clone().enumerate() {
        for p in p_off[i]..p_off[i + 1] {
            touch(p_cols[p], cols, sums);
        }
        for q in a_off[i]..a_off[i + 1] {
            let (j, aij) = (a_cols[q], a_vals[q]);
            for p in p_off[j]..p_off[j + 1] {
                let at = touch(p_cols[p], cols, sums);
                sums[at * s + r] += aij * p_vals[p];
            }
        }
    }
    // Order of the output columns: increasing (the sums above do not depend on it).
    let mut order: Vec<usize> = (0..cols.len()).collect();
    order.sort_unstable_by_key(|&t| cols[t]);
    let d = dinv.block(k);
    rows.resize_with(s, Vec::new);
    rows.truncate(s);
    for (r, i) in dofs.clone().enumerate() {
        let out = &mut rows[r];
        out.clear();
        let tent = p_off[i]..p_off[i + 1];
        for &t in &order {
            let c = cols[t];
            let mut smoothed = 0.0;
            for q in 0..s {
                smoothed += d[r * s + q] * sums[t * s + q];
            }
            let tentative = match p_cols[tent.clone()].binary_search(&c) {
                Ok(pos) => p_vals[tent.start + pos],
                Err(_) => 0.0,
            };
            let v = tentative - omega * smoothed;
            if v != 0.0 {
                out.push((c, v));
            }
        }
    }
    for &c in cols.iter() {
        slot[c] = u32::MAX;
    }
    cols.clear();
    sums.clear();
    *block = k;
}
