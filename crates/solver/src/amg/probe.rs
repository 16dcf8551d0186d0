//! Times the V-cycle's transfers and the first coarse operator alone, against the bytes
//! they read (`docs/benchmarks.md` 5m). A measurement aid, not part of the API.

use std::time::Instant;

use super::Amg;
pub use super::grouped::Footprint;

/// One timed kernel.
#[derive(Debug, Clone)]
pub struct Probe {
    /// What was timed.
    pub name: String,
    /// Median seconds per call, called back to back (its data in cache).
    pub warm: f64,
    /// Median seconds per call right after writing a 64 MiB buffer (its data evicted).
    pub cold: f64,
    /// Size figures of the matrix.
    pub fp: Footprint,
    /// Bytes of the vectors read and written.
    pub vector_bytes: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(reps: usize, flush: &mut [u64], mut f: impl FnMut()) -> (f64, f64) {
    for _ in 0..3 {
        f();
    }
    let mut warm = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t = Instant::now();
        f();
        warm.push(t.elapsed().as_secs_f64());
    }
    let mut cold = Vec::new();
    for r in 0..reps.min(30) {
        for v in flush.iter_mut() {
            *v = v.wrapping_add(r as u64);
        }
        std::hint::black_box(&flush);
        let t = Instant::now();
        f();
        cold.push(t.elapsed().as_secs_f64());
    }
    (median(warm), median(cold))
}

impl Amg {
    /// Times `P` (into the single layout) and `Pᵀ` (from it) of the fine level, the first
    /// coarse level's operator (residual and subtraction) and transfers, and plain reads of
    /// 1, 4, 16 and 64 MiB of `f32` for reference. Empty without a single-precision fine
    /// level.
    pub fn probe_kernels(&self, reps: usize) -> Vec<Probe> {
        let h = &self.hierarchy;
        let mut out = Vec::new();
        let mut flush = vec![1u64; 8 << 20];
        let Some(fine_f32) = &h.fine_f32 else {
            return out;
        };
        let stride = fine_f32.stride();
        let l0 = &h.levels[0];
        let (nc, nf) = (l0.p.ncols(), l0.blocks.len());
        let mut push = |name: &str, (warm, cold): (f64, f64), fp, vector_bytes| {
            out.push(Probe {
                name: name.into(),
                warm,
                cold,
                fp,
                vector_bytes,
            })
        };
        let xc: Vec<f64> = (0..nc).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut yf = vec![0.0f32; 6 * stride];
        let t = time(reps, &mut flush, || {
            l0.p_rows.add_to_single(&xc, &mut yf, stride)
        });
        push("P (fine)", t, l0.p_rows.footprint(), 8 * nc + 2 * 24 * nf);
        let rf: Vec<f32> = (0..6 * stride).map(|i| (i as f32 * 0.11).cos()).collect();
        let mut bc = vec![0.0f64; nc];
        let pt = fine_f32.pt_rows();
        let t = time(reps, &mut flush, || pt.apply::<false>(&rf, &mut bc));
        push("Pᵀ (fine)", t, pt.footprint(), 24 * nf + 8 * nc);
        if let Some(l1) = h.levels.get(1) {
            let a = l1.a_rows.as_ref().expect("coarse levels are grouped");
            let n = l1.a.ncols();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.29).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.13).cos()).collect();
            let mut r = vec![0.0; n];
            let t = time(reps, &mut flush, || a.residual(&b, &x, &mut r));
            push("A₁ residual", t, a.footprint(), 24 * n);
            let t = time(reps, &mut flush, || a.apply_sub(&x, &mut r));
            push("A₁ subtract", t, a.footprint(), 24 * n);
            let n2 = l1.p.ncols();
            let x2: Vec<f64> = (0..n2).map(|i| (i as f64 * 0.29).sin()).collect();
            let mut y1 = vec![0.0; n];
            let t = time(reps, &mut flush, || l1.p_rows.apply::<true>(&x2, &mut y1));
            push("P₁", t, l1.p_rows.footprint(), 8 * n2 + 16 * n);
            let mut b2 = vec![0.0; n2];
            let t = time(reps, &mut flush, || l1.pt_rows.apply::<false>(&x, &mut b2));
            push("P₁ᵀ", t, l1.pt_rows.footprint(), 8 * n + 8 * n2);
        }
        for mib in [1usize, 4, 16, 64] {
            let v = vec![1.0f32; mib << 18];
            let t = time(reps.min(50), &mut flush, || {
                // 32 independent sums: bound by the reads, not by the additions
                let s: f32 = v
                    .chunks_exact(32)
                    .fold([0.0f32; 32], |mut a, c| {
                        for (a, &c) in a.iter_mut().zip(c) {
                            *a += c;
                        }
                        a
                    })
                    .iter()
                    .sum();
                std::hint::black_box(s);
            });
            let fp = Footprint {
                groups: 0,
                group_columns: 0,
                index_bytes: 0,
                meta_bytes: 0,
                value_bytes: 4 * v.len(),
            };
            push(&format!("read {mib} MiB"), t, fp, 0);
        }
        out
    }
}
