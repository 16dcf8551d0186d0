//! Deterministic parallel BLAS-1 kernels on `f64` slices.
//!
//! Reductions ([`dot`], [`norm`], [`cg_update`]) split a vector into chunks of
//! [`CHUNK_LEN`] entries. Each chunk is summed sequentially in a fixed order (four interleaved
//! partial sums, combined as `(s0 + s1) + (s2 + s3) + tail`), and the chunk sums are combined
//! along a fixed binary tree whose shape depends only on the vector length: the left half
//! always holds the first `⌊chunks / 2⌋` chunks. Vectors of at least [`PARALLEL_MIN_LEN`]
//! entries evaluate the two halves of a tree node with `rayon::join`; shorter ones walk the
//! very same tree sequentially. The result is therefore bit-identical whatever the number of
//! rayon threads and whichever side of the threshold the length falls on.
//!
//! Element-wise updates ([`axpy`], [`xpby`], [`sub_from`], …) have no summation at all and are
//! trivially deterministic; they run over [`CHUNK_LEN`]-sized pieces in parallel for long
//! vectors.
//!
//! None of these functions allocates.
//!
//! # Panics
//! Every function panics if its slices differ in length.

use rayon::prelude::*;

/// Number of entries per summation chunk (and per parallel task).
pub const CHUNK_LEN: usize = 8192;

/// Vectors at least this long are processed in parallel; shorter ones sequentially, with
/// the same summation order.
pub const PARALLEL_MIN_LEN: usize = 4 * CHUNK_LEN;

/// Dot product `xᵀ y`, deterministic (see the [module docs](self)).
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "dot: length mismatch");
    tree_reduce((x, y), &|(x, y): (&[f64], &[f64])| dot_leaf(x, y))
}

/// Euclidean norm `‖x‖₂ = sqrt(xᵀ x)`, deterministic (see the [module docs](self)).
pub fn norm(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

/// `y ← y + alpha · x`.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    assert_eq!(x.len(), y.len(), "axpy: length mismatch");
    let kernel = |x: &[f64], y: &mut [f64]| {
        for (yi, &xi) in y.iter_mut().zip(x) {
            *yi += alpha * xi;
        }
    };
    if y.len() >= PARALLEL_MIN_LEN {
        y.par_chunks_mut(CHUNK_LEN)
            .zip(x.par_chunks(CHUNK_LEN))
            .for_each(|(y, x)| kernel(x, y));
    } else {
        kernel(x, y);
    }
}

/// `y ← x + beta · y` (the search-direction update of conjugate gradients).
pub fn xpby(x: &[f64], beta: f64, y: &mut [f64]) {
    assert_eq!(x.len(), y.len(), "xpby: length mismatch");
    let kernel = |x: &[f64], y: &mut [f64]| {
        for (yi, &xi) in y.iter_mut().zip(x) {
            *yi = xi + beta * *yi;
        }
    };
    if y.len() >= PARALLEL_MIN_LEN {
        y.par_chunks_mut(CHUNK_LEN)
            .zip(x.par_chunks(CHUNK_LEN))
            .for_each(|(y, x)| kernel(x, y));
    } else {
        kernel(x, y);
    }
}

/// `y ← b − y` (turns `y = A x` into the residual `b − A x`).
pub fn sub_from(b: &[f64], y: &mut [f64]) {
    assert_eq!(b.len(), y.len(), "sub_from: length mismatch");
    let kernel = |b: &[f64], y: &mut [f64]| {
        for (yi, &bi) in y.iter_mut().zip(b) {
            *yi = bi - *yi;
        }
    };
    if y.len() >= PARALLEL_MIN_LEN {
        y.par_chunks_mut(CHUNK_LEN)
            .zip(b.par_chunks(CHUNK_LEN))
            .for_each(|(y, b)| kernel(b, y));
    } else {
        kernel(b, y);
    }
}

/// `dst ← src`, in parallel for long vectors.
pub fn copy(src: &[f64], dst: &mut [f64]) {
    assert_eq!(src.len(), dst.len(), "copy: length mismatch");
    if dst.len() >= PARALLEL_MIN_LEN {
        dst.par_chunks_mut(CHUNK_LEN)
            .zip(src.par_chunks(CHUNK_LEN))
            .for_each(|(d, s)| d.copy_from_slice(s));
    } else {
        dst.copy_from_slice(src);
    }
}

/// The fused conjugate-gradient step `x ← x + alpha · p`, `r ← r − alpha · q`, returning the
/// new `rᵀ r`.
///
/// The returned value is bit-identical to `dot(r, r)` evaluated after the update, at the cost
/// of a single pass over the four vectors.
pub fn cg_update(alpha: f64, p: &[f64], q: &[f64], x: &mut [f64], r: &mut [f64]) -> f64 {
    let n = p.len();
    assert!(
        q.len() == n && x.len() == n && r.len() == n,
        "cg_update: length mismatch"
    );
    tree_reduce(CgLanes { p, q, x, r }, &|lanes: CgLanes<'_>| {
        for (xi, &pi) in lanes.x.iter_mut().zip(lanes.p) {
            *xi += alpha * pi;
        }
        for (ri, &qi) in lanes.r.iter_mut().zip(lanes.q) {
            *ri -= alpha * qi;
        }
        dot_leaf(lanes.r, lanes.r)
    })
}

/// Sum of `x_i y_i` over one chunk in the fixed order described in the module docs.
#[inline]
fn dot_leaf(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let xs = x.chunks_exact(4);
    let ys = y.chunks_exact(4);
    let (x_tail, y_tail) = (xs.remainder(), ys.remainder());
    for (a, b) in xs.zip(ys) {
        acc[0] += a[0] * b[0];
        acc[1] += a[1] * b[1];
        acc[2] += a[2] * b[2];
        acc[3] += a[3] * b[3];
    }
    let mut tail = 0.0;
    for (a, b) in x_tail.iter().zip(y_tail) {
        tail += a * b;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// A bundle of equally long slices that can be split at an index.
trait Lanes: Send + Sized {
    fn len(&self) -> usize;
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl Lanes for (&[f64], &[f64]) {
    fn len(&self) -> usize {
        self.0.len()
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, b0) = self.0.split_at(mid);
        let (a1, b1) = self.1.split_at(mid);
        ((a0, a1), (b0, b1))
    }
}

struct CgLanes<'a> {
    p: &'a [f64],
    q: &'a [f64],
    x: &'a mut [f64],
    r: &'a mut [f64],
}

impl Lanes for CgLanes<'_> {
    fn len(&self) -> usize {
        self.p.len()
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (p0, p1) = self.p.split_at(mid);
        let (q0, q1) = self.q.split_at(mid);
        let (x0, x1) = self.x.split_at_mut(mid);
        let (r0, r1) = self.r.split_at_mut(mid);
        (
            CgLanes {
                p: p0,
                q: q0,
                x: x0,
                r: r0,
            },
            CgLanes {
                p: p1,
                q: q1,
                x: x1,
                r: r1,
            },
        )
    }
}

/// Sums `leaf` over the chunks of `lanes` along the fixed tree described in the module docs.
fn tree_reduce<S, F>(lanes: S, leaf: &F) -> f64
where
    S: Lanes,
    F: Fn(S) -> f64 + Sync,
{
    let n = lanes.len();
    if n <= CHUNK_LEN {
        return leaf(lanes);
    }
    let chunks = n.div_ceil(CHUNK_LEN);
    let mid = (chunks / 2) * CHUNK_LEN;
    let (left, right) = lanes.split_at(mid);
    let (a, b) = if n >= PARALLEL_MIN_LEN {
        rayon::join(|| tree_reduce(left, leaf), || tree_reduce(right, leaf))
    } else {
        (tree_reduce(left, leaf), tree_reduce(right, leaf))
    };
    a + b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_naive_sum_on_small_vectors() {
        let x: Vec<f64> = (0..13).map(|i| i as f64).collect();
        let y: Vec<f64> = (0..13).map(|i| 1.0 + i as f64).collect();
        let naive: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        assert_eq!(dot(&x, &y), naive);
    }

    #[test]
    fn parallel_and_sequential_trees_agree() {
        // Same length, one walk with join and one without, must give the same bits.
        let n = 5 * CHUNK_LEN + 17;
        let x: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-3 - 0.5)
            .collect();
        let parallel = dot(&x, &x);
        let sequential = {
            fn seq(x: &[f64]) -> f64 {
                if x.len() <= CHUNK_LEN {
                    return dot_leaf(x, x);
                }
                let mid = (x.len().div_ceil(CHUNK_LEN) / 2) * CHUNK_LEN;
                seq(&x[..mid]) + seq(&x[mid..])
            }
            seq(&x)
        };
        assert_eq!(parallel.to_bits(), sequential.to_bits());
    }

    #[test]
    fn cg_update_returns_dot_of_updated_residual() {
        let n = 3 * CHUNK_LEN + 5;
        let p: Vec<f64> = (0..n).map(|i| (i % 17) as f64 - 8.0).collect();
        let q: Vec<f64> = (0..n).map(|i| (i % 13) as f64 * 0.25).collect();
        let mut x = vec![1.0; n];
        let mut r: Vec<f64> = (0..n).map(|i| (i % 11) as f64).collect();
        let rr = cg_update(0.3, &p, &q, &mut x, &mut r);
        assert_eq!(rr.to_bits(), dot(&r, &r).to_bits());
        assert_eq!(x[1], 1.0 + 0.3 * p[1]);
    }
}
