//! Deflation of conjugate gradients by recycled Ritz vectors (prototype).
//!
//! Deflated PCG (Saad, Yeung, Erhel, Guyomarc'h 2000): with a basis `W` of `k` vectors and
//! `E = Wᵀ A W`, the iterates keep `Wᵀ r = 0` and the search directions `Wᵀ A p = 0`, which
//! removes the eigenvalues of `M A` that `W` approximates from the convergence. `W` is taken
//! from the previous solves: after a slow solve, the Ritz vectors of `M A` for its `k`
//! smallest Ritz values over `span{W, z₀ … z_m}` replace `W`.

use crate::operator::LinearOperator;

/// Recycled deflation space and the record of the running solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Deflation {
    k: usize,
    max_basis: usize,
    min_iterations: usize,
    n: usize,
    free: Vec<bool>,
    /// vectors in use
    kw: usize,
    /// row length of `w` and `aw`: `kw` rounded up to a multiple of 8 (zero padding)
    stride: usize,
    /// `n × kw`, row-major
    w: Vec<f64>,
    aw: Vec<f64>,
    /// `E = Wᵀ A W`, `kw × kw`
    e: Vec<f64>,
    l: Vec<f64>,
    needs_aw: bool,
    e_changed: bool,
    // record of the running solve
    zs: Vec<Vec<f64>>,
    nz: usize,
    cs: Vec<f64>,
    alphas: Vec<f64>,
    betas: Vec<f64>,
    c: Vec<f64>,
    mu: Vec<f64>,
    col: Vec<f64>,
    acol: Vec<f64>,
    /// Ritz values of the last refresh (diagnostics).
    pub last_ritz: Vec<f64>,
    /// Refreshes so far.
    pub refreshes: usize,
}

impl Deflation {
    /// Up to `k` deflation vectors for systems of dimension `n` whose free DOFs are `free`, a
    /// record of up to `max_basis` preconditioned residuals, refreshed after solves of at
    /// least `min_iterations` iterations.
    pub fn new(n: usize, free: &[bool], k: usize, max_basis: usize, min_iterations: usize) -> Self {
        Self {
            k,
            max_basis,
            min_iterations,
            n,
            free: free.to_vec(),
            kw: 0,
            stride: 0,
            w: Vec::new(),
            aw: Vec::new(),
            e: Vec::new(),
            l: Vec::new(),
            needs_aw: false,
            e_changed: false,
            zs: Vec::new(),
            nz: 0,
            cs: Vec::new(),
            alphas: Vec::new(),
            betas: Vec::new(),
            c: Vec::new(),
            mu: Vec::new(),
            col: Vec::new(),
            acol: Vec::new(),
            last_ritz: Vec::new(),
            refreshes: 0,
        }
    }

    /// Number of vectors in use.
    pub fn len(&self) -> usize {
        self.kw
    }

    /// Whether no vector is in use.
    pub fn is_empty(&self) -> bool {
        self.kw == 0
    }

    /// The operator changed on the rows `changed` and the DOFs `constrained` are fixed now:
    /// `row(i, out)` lists the free columns and entries of row `i` of the new operator.
    pub fn update_rows(
        &mut self,
        constrained: &[usize],
        changed: &[usize],
        mut row: impl FnMut(usize, &mut Vec<(usize, f64)>),
    ) {
        for &i in constrained {
            self.free[i] = false;
        }
        let (kw, st) = (self.kw, self.stride);
        if kw == 0 || self.needs_aw {
            return;
        }
        let mut new = vec![0.0; kw];
        let mut entries = Vec::new();
        for &i in constrained.iter().chain(changed) {
            let row_w = i * st..i * st + kw;
            if self.free[i] {
                new.fill(0.0);
                entries.clear();
                row(i, &mut entries);
                for &(j, v) in &entries {
                    let wj = &self.w[j * st..j * st + kw];
                    for t in 0..kw {
                        new[t] += v * wj[t];
                    }
                }
                // E += w_i ⊗ (new − old)
                let wi = &self.w[row_w.clone()];
                let old = &mut self.aw[row_w];
                for a in 0..kw {
                    for b in 0..kw {
                        self.e[a * kw + b] += wi[a] * (new[b] - old[b]);
                    }
                }
                old.copy_from_slice(&new);
            } else {
                // E −= w_i ⊗ aw_i, then both rows vanish
                let wi = &self.w[row_w.clone()];
                let ai = &self.aw[row_w.clone()];
                for a in 0..kw {
                    for b in 0..kw {
                        self.e[a * kw + b] -= wi[a] * ai[b];
                    }
                }
                self.w[row_w.clone()].fill(0.0);
                self.aw[row_w].fill(0.0);
            }
            self.e_changed = true;
        }
    }

    /// Makes `A W` and the factor of `E` current for the operator of this solve; drops `W`
    /// if `E` is not positive definite.
    pub(crate) fn prepare<A: LinearOperator + ?Sized>(&mut self, a: &A) {
        let (n, kw, st) = (self.n, self.kw, self.stride);
        self.c.clear();
        self.c.resize(st, 0.0);
        self.mu.clear();
        self.mu.resize(st, 0.0);
        self.clear_record();
        if kw == 0 {
            return;
        }
        if self.needs_aw {
            self.col.resize(n, 0.0);
            self.acol.resize(n, 0.0);
            self.aw.clear();
            self.aw.resize(n * st, 0.0);
            for t in 0..kw {
                for i in 0..n {
                    self.col[i] = self.w[i * st + t];
                }
                a.apply(&self.col, &mut self.acol);
                for i in 0..n {
                    self.aw[i * st + t] = self.acol[i];
                }
            }
            self.e.clear();
            self.e.resize(kw * kw, 0.0);
            for i in 0..n {
                let wi = &self.w[i * st..i * st + kw];
                let ai = &self.aw[i * st..i * st + kw];
                if wi.iter().all(|&v| v == 0.0) {
                    continue;
                }
                for a in 0..kw {
                    for b in 0..kw {
                        self.e[a * kw + b] += wi[a] * ai[b];
                    }
                }
            }
            self.needs_aw = false;
            self.e_changed = true;
        }
        if self.e_changed {
            for a in 0..kw {
                for b in 0..a {
                    let v = 0.5 * (self.e[a * kw + b] + self.e[b * kw + a]);
                    self.e[a * kw + b] = v;
                    self.e[b * kw + a] = v;
                }
            }
            match cholesky(&self.e, kw) {
                Some(l) => self.l = l,
                None => {
                    self.kw = 0;
                    self.c.clear();
                    self.mu.clear();
                }
            }
            self.e_changed = false;
        }
    }

    pub(crate) fn clear_record(&mut self) {
        self.nz = 0;
        self.cs.clear();
        self.alphas.clear();
        self.betas.clear();
    }

    /// `x += W E⁻¹ Wᵀ r`, `r −= A W E⁻¹ Wᵀ r`.
    pub(crate) fn project(&mut self, x: &mut [f64], r: &mut [f64]) {
        let kw = self.kw;
        if kw == 0 {
            return;
        }
        transpose_times(&self.w, self.stride, r, &mut self.c);
        solve_llt(&self.l, kw, &self.c, &mut self.mu);
        times_add(&self.w, self.stride, &self.mu, 1.0, x);
        times_add(&self.aw, self.stride, &self.mu, -1.0, r);
    }

    /// `p ← p − W E⁻¹ (A W)ᵀ z`, recording `z` (with `rᵀz`).
    pub(crate) fn deflate_direction(&mut self, z: &[f64], rz: f64, p: &mut [f64]) {
        let kw = self.kw;
        if kw > 0 {
            transpose_times(&self.aw, self.stride, z, &mut self.c);
            solve_llt(&self.l, kw, &self.c, &mut self.mu);
            times_add(&self.w, self.stride, &self.mu, -1.0, p);
        }
        if self.nz < self.max_basis && self.k > 0 {
            let s = 1.0 / rz.sqrt();
            if self.zs.len() <= self.nz {
                self.zs.push(vec![0.0; self.n]);
            }
            for (d, &v) in self.zs[self.nz].iter_mut().zip(z) {
                *d = v * s;
            }
            self.nz += 1;
            self.cs.extend(self.c[..kw].iter().map(|v| v * s));
        }
    }

    /// Records `α_j`.
    pub(crate) fn record_alpha(&mut self, alpha: f64) {
        if self.alphas.len() < self.nz {
            self.alphas.push(alpha);
        }
    }

    /// Records `β_{j+1}`.
    pub(crate) fn record_beta(&mut self, beta: f64) {
        if self.betas.len() < self.alphas.len() {
            self.betas.push(beta);
        }
    }

    /// After a solve of `iterations`: replaces `W` by the Ritz vectors of the smallest Ritz
    /// values over `span{W, z}`.
    pub(crate) fn refresh(&mut self, iterations: usize) {
        if self.k == 0 || iterations < self.min_iterations {
            return;
        }
        let kw = self.kw;
        let m = self.alphas.len().min(self.nz);
        if m == 0 {
            return;
        }
        let nb = kw + m;
        let mut g = vec![0.0; nb * nb];
        for i in 0..kw {
            for j in 0..kw {
                g[i * nb + j] = self.e[i * kw + j];
            }
        }
        for j in 0..m {
            for i in 0..kw {
                let c = self.cs[j * kw + i];
                g[(kw + j) * nb + i] = c;
                g[i * nb + kw + j] = c;
            }
        }
        for j in 0..m {
            let mut d = 1.0 / self.alphas[j];
            if j > 0 {
                d += self.betas[j - 1] / self.alphas[j - 1];
            }
            g[(kw + j) * nb + kw + j] += d;
            if j + 1 < m {
                let off = -self.betas[j].sqrt() / self.alphas[j];
                g[(kw + j) * nb + kw + j + 1] += off;
                g[(kw + j + 1) * nb + kw + j] += off;
            }
        }
        if kw > 0 {
            let mut f = vec![0.0; m * kw];
            for j in 0..m {
                forward(&self.l, kw, &self.cs[j * kw..(j + 1) * kw], &mut f[j * kw..(j + 1) * kw]);
            }
            for i in 0..m {
                for j in 0..m {
                    let s: f64 = (0..kw).map(|t| f[i * kw + t] * f[j * kw + t]).sum();
                    g[(kw + i) * nb + kw + j] += s;
                }
            }
        }
        let gm = faer::Mat::<f64>::from_fn(nb, nb, |i, j| g[i * nb + j]);
        let Ok(eig) = gm.self_adjoint_eigen(faer::Side::Lower) else {
            return;
        };
        let s = eig.S();
        let u = eig.U();
        let mut order: Vec<usize> = (0..nb).collect();
        order.sort_by(|&a, &b| s[a].total_cmp(&s[b]));
        let take = self.k.min(nb);
        self.last_ritz.clear();
        let mut y = vec![0.0; nb * take]; // row-major nb × take
        for (t, &c) in order[..take].iter().enumerate() {
            self.last_ritz.push(s[c]);
            for i in 0..nb {
                y[i * take + t] = u[(i, c)];
            }
        }
        let n = self.n;
        let st_new = take.div_ceil(8) * 8;
        let mut new_w = vec![0.0; n * st_new];
        for i in 0..n {
            if !self.free[i] {
                continue;
            }
            let out = &mut new_w[i * st_new..i * st_new + take];
            for a in 0..kw {
                let v = self.w[i * self.stride + a];
                if v != 0.0 {
                    for t in 0..take {
                        out[t] += v * y[a * take + t];
                    }
                }
            }
            for j in 0..m {
                let v = self.zs[j][i];
                if v != 0.0 {
                    let yr = &y[(kw + j) * take..(kw + j + 1) * take];
                    for t in 0..take {
                        out[t] += v * yr[t];
                    }
                }
            }
        }
        self.w = new_w;
        self.kw = take;
        self.stride = st_new;
        self.needs_aw = true;
        self.refreshes += 1;
        self.clear_record();
    }
}

/// `c = Vᵀ z` for `V` row-major `n × stride`.
fn transpose_times(v: &[f64], stride: usize, z: &[f64], c: &mut [f64]) {
    macro_rules! fixed {
        ($($s:literal)*) => {
            match stride {
                $($s => {
                    let mut acc = [0.0f64; $s];
                    for (vi, &zi) in v.chunks_exact($s).zip(z) {
                        for t in 0..$s {
                            acc[t] += vi[t] * zi;
                        }
                    }
                    c[..$s].copy_from_slice(&acc);
                })*
                _ => {
                    c.fill(0.0);
                    for (vi, &zi) in v.chunks_exact(stride).zip(z) {
                        for t in 0..stride {
                            c[t] += vi[t] * zi;
                        }
                    }
                }
            }
        };
    }
    fixed!(8 16 24 32 40 48);
}

/// `y[i] += sign · V[i, :] · mu` for `V` row-major `n × stride` (`stride` a multiple of 8),
/// each row summed in eight lanes and then a fixed tree.
fn times_add(v: &[f64], stride: usize, mu: &[f64], sign: f64, y: &mut [f64]) {
    for (vi, yi) in v.chunks_exact(stride).zip(y.iter_mut()) {
        let mut lanes = [0.0f64; 8];
        for (vb, mb) in vi.chunks_exact(8).zip(mu.chunks_exact(8)) {
            for j in 0..8 {
                lanes[j] += vb[j] * mb[j];
            }
        }
        let s = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3]))
            + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]));
        *yi += sign * s;
    }
}

fn cholesky(e: &[f64], k: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; k * k];
    for i in 0..k {
        for j in 0..=i {
            let mut s = e[i * k + j];
            for t in 0..j {
                s -= l[i * k + t] * l[j * k + t];
            }
            if i == j {
                if s <= 1e-14 * e[i * k + i].abs().max(f64::MIN_POSITIVE) {
                    return None;
                }
                l[i * k + i] = s.sqrt();
            } else {
                l[i * k + j] = s / l[j * k + j];
            }
        }
    }
    Some(l)
}

fn forward(l: &[f64], k: usize, b: &[f64], y: &mut [f64]) {
    for i in 0..k {
        let mut s = b[i];
        for t in 0..i {
            s -= l[i * k + t] * y[t];
        }
        y[i] = s / l[i * k + i];
    }
}

fn solve_llt(l: &[f64], k: usize, b: &[f64], x: &mut [f64]) {
    forward(l, k, b, x);
    for i in (0..k).rev() {
        let mut s = x[i];
        for t in i + 1..k {
            s -= l[t * k + i] * x[t];
        }
        x[i] = s / l[i * k + i];
    }
}
