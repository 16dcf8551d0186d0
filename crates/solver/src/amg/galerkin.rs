//! Galerkin coarse operators `A_c = Pᵀ A P`: the full product at setup, and the exact
//! incremental update `A_c ← A_c + Pᵀ ΔA P` for a local change `ΔA`.

use nalgebra_sparse::CsrMatrix;

use super::par;

/// Sparse accumulator over the columns of one output row.
struct RowAccumulator {
    slot: Vec<u32>,
    cols: Vec<usize>,
    sums: Vec<f64>,
}

impl RowAccumulator {
    fn new(ncols: usize) -> Self {
        Self {
            slot: vec![u32::MAX; ncols],
            cols: Vec::new(),
            sums: Vec::new(),
        }
    }

    #[inline]
    fn add(&mut self, c: usize, v: f64) {
        let s = &mut self.slot[c];
        if *s == u32::MAX {
            *s = self.cols.len() as u32;
            self.cols.push(c);
            self.sums.push(v);
        } else {
            self.sums[*s as usize] += v;
        }
    }

    /// Appends the row in increasing column order and resets.
    fn flush(&mut self, cols: &mut Vec<usize>, vals: &mut Vec<f64>) {
        let first = cols.len();
        cols.extend_from_slice(&self.cols);
        cols[first..].sort_unstable();
        for &c in &cols[first..] {
            let s = self.slot[c] as usize;
            vals.push(self.sums[s]);
            self.slot[c] = u32::MAX;
        }
        self.cols.clear();
        self.sums.clear();
    }
}

/// `X · Y` keeping every structural product (values that cancel to zero stay stored), so
/// that the pattern depends only on the patterns of `X` and `Y`. Row-parallel.
fn product(x: &CsrMatrix<f64>, y: &CsrMatrix<f64>) -> CsrMatrix<f64> {
    let (x_off, x_cols, x_vals) = x.csr_data();
    let (y_off, y_cols, y_vals) = y.csr_data();
    let ncols = y.ncols();
    par::build_rows(
        x.nrows(),
        ncols,
        || RowAccumulator::new(ncols),
        |acc, i, cols, vals| {
            for p in x_off[i]..x_off[i + 1] {
                let (j, xij) = (x_cols[p], x_vals[p]);
                for q in y_off[j]..y_off[j + 1] {
                    acc.add(y_cols[q], xij * y_vals[q]);
                }
            }
            acc.flush(cols, vals);
        },
    )
}

/// `Pᵀ A P` (with `pt = Pᵀ`), structural pattern (see [`product`]).
pub(crate) fn galerkin(
    p: &CsrMatrix<f64>,
    pt: &CsrMatrix<f64>,
    a: &CsrMatrix<f64>,
) -> CsrMatrix<f64> {
    let ap = product(a, p);
    product(pt, &ap)
}

/// A symmetric change of a level operator on a few DOFs, stored dense: `vals` is row-major
/// `idx.len() × idx.len()` over the sorted DOF list `idx`.
#[derive(Debug, Default)]
pub(crate) struct LocalDelta {
    pub(crate) idx: Vec<usize>,
    pub(crate) vals: Vec<f64>,
}

impl LocalDelta {
    /// The non-zero entries `(i, j, δ)` (both orders).
    pub(crate) fn entries(&self, out: &mut Vec<(usize, usize, f64)>) {
        out.clear();
        let m = self.idx.len();
        for a in 0..m {
            for b in 0..m {
                let v = self.vals[a * m + b];
                if v != 0.0 {
                    out.push((self.idx[a], self.idx[b], v));
                }
            }
        }
    }
}

/// `Pᵀ Δ P` for a symmetric `Δ` given as entries `(i, j, δ)` listing both orders, as a dense
/// local change over the coarse DOFs reached by the rows of `P` involved. `pos` is a
/// scratch array of length `P.ncols()` filled with `u32::MAX` (restored on return). The
/// result is made exactly symmetric. Returns `None` when more than `max_local` coarse DOFs
/// are involved (the caller then recomputes the product from scratch).
pub(crate) fn restrict_delta(
    p: &CsrMatrix<f64>,
    entries: &[(usize, usize, f64)],
    pos: &mut [u32],
    max_local: usize,
) -> Option<LocalDelta> {
    let (off, cols, vals) = p.csr_data();
    let mut idx: Vec<usize> = Vec::new();
    for &(i, _, _) in entries {
        for &c in &cols[off[i]..off[i + 1]] {
            if pos[c] == u32::MAX {
                pos[c] = 0;
                idx.push(c);
            }
        }
    }
    if idx.len() > max_local {
        for &c in &idx {
            pos[c] = u32::MAX;
        }
        return None;
    }
    idx.sort_unstable();
    for (k, &c) in idx.iter().enumerate() {
        pos[c] = k as u32;
    }
    let m = idx.len();
    let mut d = vec![0.0; m * m];
    for &(i, j, delta) in entries {
        for q in off[j]..off[j + 1] {
            let (l, b) = (pos[cols[q]] as usize, vals[q]);
            for p_ in off[i]..off[i + 1] {
                let (k, a) = (pos[cols[p_]] as usize, vals[p_]);
                d[k * m + l] += delta * (a * b);
            }
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            let v = 0.5 * (d[a * m + b] + d[b * m + a]);
            d[a * m + b] = v;
            d[b * m + a] = v;
        }
    }
    for &c in &idx {
        pos[c] = u32::MAX;
    }
    Some(LocalDelta { idx, vals: d })
}

/// `A ← A + Δ` for a local change over the rows and columns `delta.idx`. Returns `false`
/// (leaving `A` partially updated) if a non-zero entry of `Δ` is not in the pattern of `A`.
pub(crate) fn add_delta(a: &mut CsrMatrix<f64>, delta: &LocalDelta, pos: &mut [u32]) -> bool {
    let m = delta.idx.len();
    for (k, &c) in delta.idx.iter().enumerate() {
        pos[c] = k as u32;
    }
    let nonzero = delta.vals.iter().filter(|v| **v != 0.0).count();
    let mut applied = 0;
    {
        let (offsets, cols, vals) = a.csr_data_mut();
        for (ka, &row) in delta.idx.iter().enumerate() {
            for p in offsets[row]..offsets[row + 1] {
                let kb = pos[cols[p]];
                if kb != u32::MAX {
                    let v = delta.vals[ka * m + kb as usize];
                    if v != 0.0 {
                        vals[p] += v;
                        applied += 1;
                    }
                }
            }
        }
    }
    for &c in &delta.idx {
        pos[c] = u32::MAX;
    }
    applied == nonzero
}

#[cfg(test)]
mod tests {
    use nalgebra_sparse::CooMatrix;

    use super::*;

    fn dense(m: &CsrMatrix<f64>) -> Vec<Vec<f64>> {
        let mut out = vec![vec![0.0; m.ncols()]; m.nrows()];
        for (i, j, v) in m.triplet_iter() {
            out[i][j] += v;
        }
        out
    }

    fn csr(rows: usize, cols: usize, t: &[(usize, usize, f64)]) -> CsrMatrix<f64> {
        let mut coo = CooMatrix::new(rows, cols);
        for &(i, j, v) in t {
            coo.push(i, j, v);
        }
        CsrMatrix::from(&coo)
    }

    #[test]
    fn galerkin_matches_dense_product_and_delta_update_is_exact() {
        let a = csr(
            3,
            3,
            &[
                (0, 0, 2.0),
                (0, 1, -1.0),
                (1, 0, -1.0),
                (1, 1, 2.0),
                (1, 2, -1.0),
                (2, 1, -1.0),
                (2, 2, 2.0),
            ],
        );
        let p = csr(3, 2, &[(0, 0, 1.0), (1, 0, 0.5), (1, 1, 0.5), (2, 1, 1.0)]);
        let pt = par::transpose(&p);
        let mut ac = galerkin(&p, &pt, &a);
        let d = dense(&ac);
        // Pᵀ A P by hand: AP = [[1.5, -0.5], [0, 0], [-0.5, 1.5]].
        assert_eq!(d, vec![vec![1.5, -0.5], vec![-0.5, 1.5]]);
        // Change: the (0,1) coupling goes away: Δ = [[-1, 1, 0], [1, -1, 0], [0, 0, 0]].
        let entries = [(0, 0, -1.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, -1.0)];
        let mut pos = vec![u32::MAX; 2];
        let delta = restrict_delta(&p, &entries, &mut pos, 100).expect("small");
        assert!(add_delta(&mut ac, &delta, &mut pos));
        let a2 = csr(
            3,
            3,
            &[
                (0, 0, 1.0),
                (1, 1, 1.0),
                (1, 2, -1.0),
                (2, 1, -1.0),
                (2, 2, 2.0),
            ],
        );
        assert_eq!(dense(&ac), dense(&galerkin(&p, &pt, &a2)));
        assert!(pos.iter().all(|&x| x == u32::MAX));
    }
}
