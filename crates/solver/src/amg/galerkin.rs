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

    /// Adds `Σ_k x_k Y[cols_k, :]`, the row of `X Y` whose entries of `X` are `(cols, x)`,
    /// summed in the order of `cols` and of each row of `Y`.
    #[inline]
    fn add_row_times(&mut self, cols: &[usize], x: &[f64], y: &CsrMatrix<f64>) {
        let (y_off, y_cols, y_vals) = y.csr_data();
        for (&j, &xj) in cols.iter().zip(x) {
            for q in y_off[j]..y_off[j + 1] {
                self.add(y_cols[q], xj * y_vals[q]);
            }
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
/// that the pattern depends only on the patterns of `X` and `Y`. Row-parallel. The
/// reference [`galerkin`] reproduces.
#[cfg(test)]
fn product(x: &CsrMatrix<f64>, y: &CsrMatrix<f64>) -> CsrMatrix<f64> {
    let (x_off, x_cols, x_vals) = x.csr_data();
    let ncols = y.ncols();
    par::build_rows(
        x.nrows(),
        ncols,
        || RowAccumulator::new(ncols),
        |acc, i, cols, vals| {
            let range = x_off[i]..x_off[i + 1];
            acc.add_row_times(&x_cols[range.clone()], &x_vals[range], y);
            acc.flush(cols, vals);
        },
    )
}

/// Cached entries of `A P` per task of [`galerkin`] at most (16 bytes each): the cache is
/// emptied when it would grow past this, so memory stays bounded at any size.
const AP_CACHE_ENTRIES: usize = 1 << 21;

/// The rows of `A P` computed so far by one task of [`galerkin`], each kept until the cache
/// is full: a fine row lies in the supports of several coarse rows (the DOFs of its own and
/// of the neighbouring aggregates), whose supports mostly differ.
struct GalerkinRow {
    acc: RowAccumulator,
    inner: RowAccumulator,
    /// Per fine row, the start of its cached row in `ap_cols`/`ap_vals` (`u32::MAX`: not
    /// cached) and its length.
    ap_start: Vec<u32>,
    ap_len: Vec<u32>,
    /// The fine rows cached.
    cached: Vec<usize>,
    ap_cols: Vec<usize>,
    ap_vals: Vec<f64>,
    /// Entries the cache may hold.
    capacity: usize,
}

impl GalerkinRow {
    /// Where row `j` of `A P` is cached, computing it first if needed.
    #[inline]
    fn ap_row(
        &mut self,
        j: usize,
        a: &CsrMatrix<f64>,
        p: &CsrMatrix<f64>,
    ) -> std::ops::Range<usize> {
        if self.ap_start[j] == u32::MAX {
            if self.ap_cols.len() >= self.capacity {
                for &k in &self.cached {
                    self.ap_start[k] = u32::MAX;
                }
                self.cached.clear();
                self.ap_cols.clear();
                self.ap_vals.clear();
            }
            let (a_off, a_cols, a_vals) = a.csr_data();
            let range = a_off[j]..a_off[j + 1];
            self.inner
                .add_row_times(&a_cols[range.clone()], &a_vals[range], p);
            let start = self.ap_cols.len();
            self.inner.flush(&mut self.ap_cols, &mut self.ap_vals);
            self.ap_start[j] = u32::try_from(start).expect("cache index fits in u32");
            self.ap_len[j] = u32::try_from(self.ap_cols.len() - start).expect("row fits in u32");
            self.cached.push(j);
        }
        let start = self.ap_start[j] as usize;
        start..start + self.ap_len[j] as usize
    }
}

/// `Pᵀ A P` (with `pt = Pᵀ`), structural pattern (see `product`), without forming `A P`
/// (which would hold several times the entries of `P`): each coarse row sums
/// `Pᵀ[I, j] (A P)[j, :]` over its support, with the rows of `A P` computed as `product`
/// computes them (same values, same order of summation, so the result is bit-identical to
/// `product(pt, &product(a, p))`) and cached for the next coarse rows (up to
/// [`AP_CACHE_ENTRIES`] per task).
pub(crate) fn galerkin(
    p: &CsrMatrix<f64>,
    pt: &CsrMatrix<f64>,
    a: &CsrMatrix<f64>,
) -> CsrMatrix<f64> {
    galerkin_cached(p, pt, a, AP_CACHE_ENTRIES)
}

/// [`galerkin`] with a cache of `capacity` entries of `A P` per task.
fn galerkin_cached(
    p: &CsrMatrix<f64>,
    pt: &CsrMatrix<f64>,
    a: &CsrMatrix<f64>,
    capacity: usize,
) -> CsrMatrix<f64> {
    let (t_off, t_cols, t_vals) = pt.csr_data();
    let nc = p.ncols();
    let init = || GalerkinRow {
        acc: RowAccumulator::new(nc),
        inner: RowAccumulator::new(nc),
        ap_start: vec![u32::MAX; a.nrows()],
        ap_len: vec![0; a.nrows()],
        cached: Vec::new(),
        ap_cols: Vec::new(),
        ap_vals: Vec::new(),
        capacity,
    };
    par::build_rows(pt.nrows(), nc, init, |st, i, cols, vals| {
        for q in t_off[i]..t_off[i + 1] {
            let (j, tij) = (t_cols[q], t_vals[q]);
            for r in st.ap_row(j, a, p) {
                st.acc.add(st.ap_cols[r], tij * st.ap_vals[r]);
            }
        }
        st.acc.flush(cols, vals);
    })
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
    // `T = Δ P` on the rows of `Δ` (dense over the coarse DOFs), then `Pᵀ T`: `rows · m`
    // multiply–adds per entry of `P` in those rows, instead of one per pair of entries of
    // two rows for every entry of `Δ` (at `L = 32` the second level's update cost ~5 % of a
    // sample that way)
    let mut rows: Vec<usize> = entries.iter().map(|&(i, _, _)| i).collect();
    rows.sort_unstable();
    rows.dedup();
    let row = |i: usize| rows.binary_search(&i).expect("a row of the change");
    let mut t = vec![0.0; rows.len() * m];
    for &(i, j, delta) in entries {
        let t = &mut t[row(i) * m..][..m];
        for q in off[j]..off[j + 1] {
            t[pos[cols[q]] as usize] += delta * vals[q];
        }
    }
    let mut d = vec![0.0; m * m];
    for (&i, t) in rows.iter().zip(t.chunks_exact(m)) {
        for q in off[i]..off[i + 1] {
            let (k, a) = (pos[cols[q]] as usize, vals[q]);
            for (dk, &tl) in d[k * m..][..m].iter_mut().zip(t) {
                *dk += a * tl;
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

    /// A random sparse `rows × cols` matrix, roughly `per_row` entries per row.
    fn random_csr(rows: usize, cols: usize, per_row: usize, seed: u64) -> CsrMatrix<f64> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut t = Vec::new();
        for i in 0..rows {
            for _ in 0..per_row {
                let j = (next() * cols as f64) as usize % cols;
                t.push((i, j, next() - 0.5));
            }
        }
        csr(rows, cols, &t)
    }

    #[test]
    fn galerkin_is_bit_identical_to_the_two_products() {
        // Rows of `Pᵀ` in runs with equal supports (as the DOFs of one aggregate) and alone.
        let n = 300;
        let a0 = random_csr(n, n, 7, 1);
        let a = &a0 + &a0.transpose();
        let coarse = 40;
        let mut t = Vec::new();
        for (i, j, v) in random_csr(n, coarse / 4, 2, 2).triplet_iter() {
            for c in 0..3 {
                t.push((i, 4 * j + c, *v * (c + 1) as f64));
            }
            t.push((i, 4 * j + 3 - (i % 2) * 3, *v));
        }
        let p = csr(n, coarse, &t);
        let pt = par::transpose(&p);
        let reference = product(&pt, &product(&a, &p));
        let bits = |m: &CsrMatrix<f64>| m.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        // with the cache of the loop, and one emptied every few rows of `A P`
        for capacity in [AP_CACHE_ENTRIES, 1, 40] {
            let fast = galerkin_cached(&p, &pt, &a, capacity);
            assert_eq!(fast.row_offsets(), reference.row_offsets());
            assert_eq!(fast.col_indices(), reference.col_indices());
            assert_eq!(bits(&fast), bits(&reference), "cache of {capacity} entries");
        }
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
