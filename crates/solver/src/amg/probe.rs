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
        let Some(single) = &h.single else {
            return out;
        };
        let stride = single.stride();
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
        let pt = single.pt_rows();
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

/// Throwaway diagnosis of a hierarchy (session 24): per smoothed level the stored
/// `λ_max(D⁻¹A)` bound (with the safety factor) against a fresh 300-step estimate, and the
/// coarsest factor's relative residual on a pseudo-random right-hand side against a fresh
/// factor's.
pub fn health(amg: &Amg) -> String {
    use super::coarse::DenseCholesky;
    use super::eigen;
    let h = &amg.hierarchy;
    let mut out = String::new();
    for (i, level) in h.levels.iter().enumerate() {
        let free = if i == 0 { Some(h.free.as_slice()) } else { None };
        let fresh = match eigen::lambda_max(&level.a, &level.dinv, &level.blocks, free, 300) {
            Ok(v) => v,
            Err(e) => {
                out += &format!("level {i}: lanczos error {e}\n");
                f64::NAN
            }
        };
        // diagonal blocks: smallest Gershgorin-free check via Cholesky of each block
        let nb = level.blocks.len();
        let mut bad = 0;
        let mut min_diag = f64::INFINITY;
        for k in 0..nb {
            let r = level.blocks.range(k);
            let m = r.len();
            let mut blk = vec![0.0; m * m];
            for (ii, i) in r.clone().enumerate() {
                let row = level.a.row(i);
                for (&j, &v) in row.col_indices().iter().zip(row.values()) {
                    if r.contains(&j) {
                        blk[ii * m + (j - r.start)] = v;
                    }
                }
                min_diag = min_diag.min(blk[ii * m + ii]);
            }
            if free.is_none() && DenseCholesky::new(&nalgebra_sparse::CsrMatrix::from(&{
                let mut coo = nalgebra_sparse::CooMatrix::new(m, m);
                for a in 0..m { for b in 0..m { if blk[a*m+b] != 0.0 { coo.push(a, b, blk[a*m+b]); } } }
                coo
            }), None).is_err() {
                bad += 1;
            }
        }
        out += &format!("level {i}: {nb} blocks, {bad} diagonal blocks not positive definite, smallest diagonal {min_diag:.3e}\n");
        out += &format!(
            "level {i}: n {} stored λ {:.6} bound {:.6} fresh λ {:.6} (fresh/bound {:.4})\n",
            level.a.nrows(),
            level.lambda,
            amg.settings.eigen_safety * level.lambda,
            fresh,
            fresh / (amg.settings.eigen_safety * level.lambda)
        );
    }
    for i in 1..h.levels.len() {
        let a1 = &h.levels[i].a;
        let n1 = a1.nrows();
        let dense = faer::Mat::<f64>::from_fn(n1, n1, |r, c| {
            let row = a1.row(r);
            row.col_indices().iter().position(|&j| j == c).map_or(0.0, |k| row.values()[k])
        });
        let ev = dense.self_adjoint_eigenvalues(faer::Side::Lower).unwrap_or_default();
        let mut ev = ev.clone();
        ev.sort_by(|a, b| a.total_cmp(b));
        out += &format!("level {i}: smallest eigenvalues {:?}, largest {:.3e}\n", &ev[..6.min(ev.len())], ev.last().copied().unwrap_or(f64::NAN));
        // λ_max(D⁻¹A) of this level exactly: eigenvalues of L⁻¹ A L⁻ᵀ, L L ᵀ = D (node blocks)
        let lv = &h.levels[i];
        let mut c = vec![0.0; n1 * n1];
        for r in 0..n1 {
            for cc in 0..n1 {
                c[r * n1 + cc] = dense[(r, cc)];
            }
        }
        let nb = lv.blocks.len();
        let mut lfac: Vec<(std::ops::Range<usize>, Vec<f64>)> = Vec::new();
        let mut ok = true;
        for k in 0..nb {
            let rg = lv.blocks.range(k);
            let m = rg.len();
            let mut l = vec![0.0; m * m];
            for a in 0..m {
                for b in 0..=a {
                    let mut v = dense[(rg.start + a, rg.start + b)];
                    for t in 0..b {
                        v -= l[a * m + t] * l[b * m + t];
                    }
                    if a == b {
                        if v <= 0.0 { ok = false; v = 1e-300; }
                        l[a * m + a] = v.sqrt();
                    } else {
                        l[a * m + b] = v / l[b * m + b];
                    }
                }
            }
            lfac.push((rg, l));
        }
        // rows: C ← L⁻¹ C (block rows), then columns: C ← C L⁻ᵀ
        for (rg, l) in &lfac {
            let m = rg.len();
            for col in 0..n1 {
                for a in 0..m {
                    let mut v = c[(rg.start + a) * n1 + col];
                    for t in 0..a {
                        v -= l[a * m + t] * c[(rg.start + t) * n1 + col];
                    }
                    c[(rg.start + a) * n1 + col] = v / l[a * m + a];
                }
            }
        }
        for (rg, l) in &lfac {
            let m = rg.len();
            for row in 0..n1 {
                for a in 0..m {
                    let mut v = c[row * n1 + rg.start + a];
                    for t in 0..a {
                        v -= l[a * m + t] * c[row * n1 + rg.start + t];
                    }
                    c[row * n1 + rg.start + a] = v / l[a * m + a];
                }
            }
        }
        let cm = faer::Mat::<f64>::from_fn(n1, n1, |r, cc| 0.5 * (c[r * n1 + cc] + c[cc * n1 + r]));
        let mut evc = cm.self_adjoint_eigenvalues(faer::Side::Lower).unwrap_or_default();
        evc.sort_by(|a, b| a.total_cmp(b));
        out += &format!(
            "level {i}: exact λ_max(D⁻¹A) {:.6} (blocks PD {ok}); stored {:.6}, bound {:.6}; exact/bound {:.4}\n",
            evc.last().copied().unwrap_or(f64::NAN),
            lv.lambda,
            amg.settings.eigen_safety * lv.lambda,
            evc.last().copied().unwrap_or(f64::NAN) / (amg.settings.eigen_safety * lv.lambda)
        );
        // fresh Galerkin product with the same P
        let prev = &h.levels[i - 1];
        let mut a0 = prev.a.clone();
        if i == 1 {
            // the fine copy is masked already
            let _ = &mut a0;
        }
        let pt = prev.p.transpose();
        let fresh = &(&pt * &a0) * &prev.p;
        let mut maxdiff = 0.0f64;
        let mut maxval = 0.0f64;
        for r in 0..n1 {
            let row = a1.row(r);
            let frow = fresh.row(r);
            for (&j, &v) in row.col_indices().iter().zip(row.values()) {
                let f = frow.col_indices().iter().position(|&c| c == j).map_or(0.0, |k| frow.values()[k]);
                maxdiff = maxdiff.max((v - f).abs());
                maxval = maxval.max(v.abs());
            }
            for (&j, &f) in frow.col_indices().iter().zip(frow.values()) {
                if !row.col_indices().contains(&j) {
                    maxdiff = maxdiff.max(f.abs());
                }
            }
        }
        out += &format!("level {i}: max |A_updated − Pᵀ A P| = {maxdiff:.3e} (max |A| {maxval:.3e})\n");
    }
    let a = &h.coarsest.a;
    let n = a.nrows();
    let b: Vec<f64> = (0..n).map(eigen::pseudo_random).collect();
    let resid = |x: &[f64]| {
        let mut r = b.clone();
        for (i, row) in a.row_iter().enumerate() {
            for (&j, &v) in row.col_indices().iter().zip(row.values()) {
                r[i] -= v * x[j];
            }
        }
        (r.iter().map(|v| v * v).sum::<f64>() / b.iter().map(|v| v * v).sum::<f64>()).sqrt()
    };
    let mut x = b.clone();
    h.coarsest.chol.solve_in_place(&mut x);
    let updated = resid(&x);
    let fresh = DenseCholesky::new(a, None).map(|c| {
        let mut y = b.clone();
        c.solve_in_place(&mut y);
        resid(&y)
    });
    out += &format!("coarsest: n {n}, updated factor residual {updated:.3e}, fresh factor {fresh:?}\n");
    out
}
