//! The product of one group of six rows of a [`GroupedRows`](super::grouped::GroupedRows)
//! matrix (a fine node of `P`, a full aggregate of `Pᵀ` or of a coarse operator) in `f32`
//! arithmetic, eight lanes wide.
//!
//! Contract: `Σ_c V[·, c] · x[cols[c]]` for the column-major `6 × n` value block `V`, every
//! product and partial sum rounded to `f32`; the columns are summed in four interleaved
//! partial sums (columns `c ≡ 0, 1, 2, 3 mod 4`, each in increasing order), added at the end
//! as `(s₀ + s₁) + (s₂ + s₃)`.
//! The order depends only on the group, so the result is the same whatever the thread count.
//!
//! Why: summed in `f64` (one `f32 → f64` conversion per value, a six-wide sum held in a four-
//! and a two-lane register) a column took about twelve instructions and waited on the
//! previous column's addition. Here four columns (24 values, three 256-bit registers) are
//! multiplied by their `x` entries spread over the same lanes and added to three sums that
//! hold the four partial sums side by side: every lane is used, and the additions of the
//! three registers do not wait on each other (docs/benchmarks.md 5l). These matrices are
//! only ever the V-cycle's, which needs a fixed linear map close to the exact one, not the
//! exact one; CG checks its true residual in `f64`.

use super::grouped::Entry;

/// Lanes of a register of `f32` (256 bits).
const LANES: usize = 8;

/// Columns per pass: four columns of six rows fill three registers.
const QUAD: usize = 4;

/// `V x` of the group with columns `cols` and values `vals` (column-major `6 × cols.len()`),
/// in `f32` (module documentation).
#[inline(always)]
pub(crate) fn sum6<T: Entry>(cols: &[u32], vals: &[f32], x: &[T]) -> [f32; 6] {
    let n = cols.len();
    let vals = &vals[..6 * n];
    let s = passes(cols, vals, x);
    // partial sum `k` (columns `c ≡ k mod 4`) of row `a`: value `6 k + a` of the passes
    let mut part: [[f32; 6]; QUAD] = std::array::from_fn(|k| {
        std::array::from_fn(|a| s[(6 * k + a) / LANES][(6 * k + a) % LANES])
    });
    let done = n - n % QUAD;
    for (k, (&j, v)) in cols[done..]
        .iter()
        .zip(vals[6 * done..].chunks_exact(6))
        .enumerate()
    {
        let xj = x[j as usize].single();
        for a in 0..6 {
            part[k][a] += v[a] * xj;
        }
    }
    std::array::from_fn(|a| (part[0][a] + part[1][a]) + (part[2][a] + part[3][a]))
}

/// The sums of the passes over whole groups of four columns: value `e` of a pass (row
/// `e % 6` of column `e / 6`) times its `x` entry is added to lane `e % 8` of sum `e / 8`.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[inline(always)]
fn passes<T: Entry>(cols: &[u32], vals: &[f32], x: &[T]) -> [[f32; LANES]; 3] {
    use safe_arch::{
        add_m256, blend_m256, load_unaligned_m256, mul_m256, set_splat_m256, zeroed_m256,
    };
    let load = |v: &[f32]| load_unaligned_m256(v[..LANES].try_into().expect("eight lanes"));
    let (mut s0, mut s1, mut s2) = (zeroed_m256(), zeroed_m256(), zeroed_m256());
    for (quad, v) in cols.chunks_exact(QUAD).zip(vals.chunks_exact(6 * QUAD)) {
        let [a, b, c, d] = std::array::from_fn(|k| set_splat_m256(x[quad[k] as usize].single()));
        // lanes of a ×6 b ×2, b ×4 c ×4, c ×2 d ×6 (a set bit takes the second operand)
        let x0 = blend_m256::<0b1100_0000>(a, b);
        let x1 = blend_m256::<0b1111_0000>(b, c);
        let x2 = blend_m256::<0b1111_1100>(c, d);
        s0 = add_m256(s0, mul_m256(load(v), x0));
        s1 = add_m256(s1, mul_m256(load(&v[LANES..]), x1));
        s2 = add_m256(s2, mul_m256(load(&v[2 * LANES..]), x2));
    }
    [s0.to_array(), s1.to_array(), s2.to_array()]
}

/// [`passes`] lane by lane (the same operations, so the same bits).
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
#[inline(always)]
fn passes<T: Entry>(cols: &[u32], vals: &[f32], x: &[T]) -> [[f32; LANES]; 3] {
    let mut s = [[0.0f32; LANES]; 3];
    for (quad, v) in cols.chunks_exact(QUAD).zip(vals.chunks_exact(6 * QUAD)) {
        let xq: [f32; QUAD] = std::array::from_fn(|k| x[quad[k] as usize].single());
        for e in 0..6 * QUAD {
            s[e / LANES][e % LANES] += v[e] * xq[e / 6];
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values and `x` exact in few bits, so every `f32` product and sum is exact: the result
    /// is the exact `V x`, computed here entry by entry in `f64`.
    #[test]
    fn sums_every_column_once() {
        for n in [0, 1, 3, 4, 5, 8, 11] {
            let vals: Vec<f32> = (0..6 * n)
                .map(|e| ((e * 7 % 13) as f32 - 6.0) * 0.25)
                .collect();
            let cols: Vec<u32> = (0..n as u32).map(|c| (c * 5) % 17).collect();
            let x: Vec<f64> = (0..17).map(|j| (j as f64 - 8.0) * 0.5).collect();
            let got = sum6(&cols, &vals, &x);
            for a in 0..6 {
                let want: f64 = (0..n)
                    .map(|c| f64::from(vals[6 * c + a]) * x[cols[c] as usize])
                    .sum();
                assert_eq!(f64::from(got[a]), want, "row {a}, {n} columns");
            }
        }
    }

    /// The partial sums are added in the documented order: `(s₀ + s₁) + (s₂ + s₃)` differs
    /// from a sequential sum in `f32` for these values.
    #[test]
    fn partial_sums_in_the_documented_order() {
        // columns 0..4 of row 0: 1, 2^-24, 2^-24, -1 (other rows zero); x = 1
        let mut vals = vec![0.0f32; 6 * 4];
        for (c, v) in [1.0f32, 2f32.powi(-24), 2f32.powi(-24), -1.0]
            .into_iter()
            .enumerate()
        {
            vals[6 * c] = v;
        }
        let x = [1.0f32];
        let got = sum6(&[0, 0, 0, 0], &vals, &x);
        // (1 + 2^-24) rounds to 1, (2^-24 − 1) is exact: 2^-24; in sequence the sum is 0
        let want = (1.0f32 + 2f32.powi(-24)) + (2f32.powi(-24) + -1.0);
        assert_eq!(got[0], want);
        let sequential = ((1.0f32 + 2f32.powi(-24)) + 2f32.powi(-24)) + -1.0;
        assert_ne!(want, sequential, "the example distinguishes the orders");
    }
}
