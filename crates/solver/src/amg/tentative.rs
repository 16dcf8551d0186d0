//! The tentative prolongator: per aggregate, a thin QR factorization of the near-null
//! vectors restricted to the aggregate's free DOFs.

use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

use super::aggregation::NOT_AGGREGATED;
use super::blocks::Blocks;

/// `P_tent` and what the next level needs from it.
pub(crate) struct Tentative {
    /// `n × n_c`, orthonormal columns, one row entry block per aggregate.
    pub(crate) p: CsrMatrix<f64>,
    /// Coarse blocks: aggregate `j` owns as many coarse DOFs as columns it kept.
    pub(crate) coarse_blocks: Blocks,
    /// Coarse near-null space, row-major `n_c × k` (the stacked `R` factors).
    pub(crate) coarse_near_null: Vec<f64>,
}

/// One aggregate's factorization: its fine DOFs, `Q` (row-major `m × r`) and `R`
/// (row-major `r × k`).
struct LocalQr {
    dofs: Vec<usize>,
    q: Vec<f64>,
    r: Vec<f64>,
    rank: usize,
}

/// Builds `P_tent` from the aggregates (`aggregates[block]` in `0 .. count` or
/// [`NOT_AGGREGATED`]) and the near-null space (row-major `n × k`). Only free DOFs enter
/// an aggregate; near-null columns dependent to relative tolerance `drop_tol` on the
/// previous ones are dropped, so an aggregate keeps `0 ..= k` coarse DOFs.
pub(crate) fn tentative(
    blocks: &Blocks,
    free: Option<&[bool]>,
    aggregates: &[u32],
    count: usize,
    near_null: &[f64],
    k: usize,
    drop_tol: f64,
) -> Tentative {
    let n = blocks.dofs();
    // Member blocks of each aggregate, in increasing block order (counting sort).
    let mut start = vec![0usize; count + 1];
    for &a in aggregates {
        if a != NOT_AGGREGATED {
            start[a as usize + 1] += 1;
        }
    }
    for j in 0..count {
        start[j + 1] += start[j];
    }
    let mut next = start.clone();
    let mut members = vec![0usize; start[count]];
    for (b, &a) in aggregates.iter().enumerate() {
        if a != NOT_AGGREGATED {
            members[next[a as usize]] = b;
            next[a as usize] += 1;
        }
    }
    let is_free = |i: usize| free.is_none_or(|f| f[i]);

    let local: Vec<LocalQr> = (0..count)
        .into_par_iter()
        .with_min_len(16)
        .map(|j| {
            let dofs: Vec<usize> = members[start[j]..start[j + 1]]
                .iter()
                .flat_map(|&b| blocks.range(b))
                .filter(|&i| is_free(i))
                .collect();
            local_qr(dofs, near_null, k, drop_tol)
        })
        .collect();

    // Assemble P_tent row by row: each fine DOF lies in at most one aggregate.
    let mut row_of = vec![(u32::MAX, 0u32); n]; // (aggregate, local row)
    for (j, qr) in local.iter().enumerate() {
        for (li, &i) in qr.dofs.iter().enumerate() {
            row_of[i] = (j as u32, li as u32);
        }
    }
    let coarse_blocks = Blocks::from_sizes(local.iter().map(|qr| qr.rank));
    let mut offsets = Vec::with_capacity(n + 1);
    let mut cols = Vec::new();
    let mut vals = Vec::new();
    offsets.push(0);
    for &(j, li) in &row_of {
        if j != u32::MAX {
            let qr = &local[j as usize];
            let first = coarse_blocks.range(j as usize).start;
            for c in 0..qr.rank {
                cols.push(first + c);
                vals.push(qr.q[li as usize * qr.rank + c]);
            }
        }
        offsets.push(cols.len());
    }
    let nc = coarse_blocks.dofs();
    let p = CsrMatrix::try_from_csr_data(n, nc, offsets, cols, vals)
        .expect("tentative prolongator pattern is valid");
    let mut coarse_near_null = Vec::with_capacity(nc * k);
    for qr in &local {
        coarse_near_null.extend_from_slice(&qr.r);
    }
    Tentative {
        p,
        coarse_blocks,
        coarse_near_null,
    }
}

/// Thin QR by modified Gram–Schmidt with one re-orthogonalization pass.
fn local_qr(dofs: Vec<usize>, near_null: &[f64], k: usize, drop_tol: f64) -> LocalQr {
    let m = dofs.len();
    // Column-major copies of the kept Q columns.
    let mut q_cols: Vec<Vec<f64>> = Vec::with_capacity(k.min(m));
    // R column by column (coefficients on the kept columns so far).
    let mut r_cols: Vec<Vec<f64>> = Vec::with_capacity(k);
    let mut v = vec![0.0; m];
    for c in 0..k {
        for (vi, &i) in v.iter_mut().zip(&dofs) {
            *vi = near_null[i * k + c];
        }
        let norm0 = norm(&v);
        let mut coeff = vec![0.0; q_cols.len()];
        for _pass in 0..2 {
            for (h, q) in coeff.iter_mut().zip(&q_cols) {
                let d = dot(q, &v);
                for (vi, qi) in v.iter_mut().zip(q) {
                    *vi -= d * qi;
                }
                *h += d;
            }
        }
        let nv = norm(&v);
        if q_cols.len() < m && norm0 > 0.0 && nv > drop_tol * norm0 {
            coeff.push(nv);
            q_cols.push(v.iter().map(|x| x / nv).collect());
        }
        r_cols.push(coeff);
    }
    let rank = q_cols.len();
    let mut q = vec![0.0; m * rank];
    for (c, col) in q_cols.iter().enumerate() {
        for (i, &x) in col.iter().enumerate() {
            q[i * rank + c] = x;
        }
    }
    let mut r = vec![0.0; rank * k];
    for (c, col) in r_cols.iter().enumerate() {
        for (row, &x) in col.iter().enumerate() {
            r[row * k + c] = x;
        }
    }
    LocalQr { dofs, q, r, rank }
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

fn norm(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qr_reproduces_the_near_null_space_and_drops_dependent_columns() {
        // 2 blocks of 2 DOFs, one aggregate; 3 vectors, the third = first + second.
        let blocks = Blocks::uniform(2, 2);
        let nn = [
            1.0, 0.0, 1.0, //
            1.0, 1.0, 2.0, //
            1.0, 2.0, 3.0, //
            1.0, 3.0, 4.0,
        ];
        let t = tentative(&blocks, None, &[0, 0], 1, &nn, 3, 1e-8);
        assert_eq!(t.coarse_blocks.dofs(), 2);
        // P_tent · R reproduces every near-null vector.
        let (off, cols, vals) = t.p.csr_data();
        for i in 0..4 {
            for c in 0..3 {
                let mut s = 0.0;
                for p in off[i]..off[i + 1] {
                    s += vals[p] * t.coarse_near_null[cols[p] * 3 + c];
                }
                assert!((s - nn[i * 3 + c]).abs() < 1e-12, "row {i} col {c}: {s}");
            }
        }
    }

    #[test]
    fn constrained_dofs_are_left_out() {
        let blocks = Blocks::uniform(2, 1);
        let nn = [1.0, 1.0];
        let t = tentative(&blocks, Some(&[false, true]), &[0, 0], 1, &nn, 1, 1e-8);
        assert_eq!(t.p.row(0).nnz(), 0);
        assert_eq!(t.p.row(1).values(), &[1.0]);
        assert_eq!(t.coarse_near_null, vec![1.0]);
    }
}
