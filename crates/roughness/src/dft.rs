//! The exact discrete Fourier transform of a real trace, for the power
//! spectrum of docs/model.md "Local roughness and fracture statistics".
//!
//! [`dft_power`] returns `|F_m|²` with `F_m = Σ_j h(j) e^(−2πi jm/n)` for
//! `m = 1 … ⌊n/2⌋`: the whole DFT, not an approximation. Power-of-two lengths
//! use an iterative radix-2 FFT; every other length uses Bluestein's chirp-z
//! identity `jm = (j² + m² − (m − j)²)/2`, which turns the DFT into a
//! convolution evaluated by a power-of-two FFT. Both agree with the O(n²)
//! sum to rounding (tests compare them for many lengths, primes included).
//!
//! Twiddle factors are evaluated directly as `cos`/`sin` of `2π r/N` with the
//! exact integer residue `r` (for the chirp, `j² mod 2n` in integers), never
//! by recurrence, so the error does not grow with `n`.

use std::f64::consts::PI;

/// `|F_m|²` for `m = 1 … ⌊n/2⌋` (index `m − 1`), with
/// `F_m = Σ_{j=0}^{n−1} h(j) e^(−2πi jm/n)`. Empty for `n < 2`.
pub fn dft_power(h: &[f64]) -> Vec<f64> {
    let n = h.len();
    if n < 2 {
        return Vec::new();
    }
    let (re, im) = if n.is_power_of_two() {
        let mut re = h.to_vec();
        let mut im = vec![0.0; n];
        fft(&mut re, &mut im, Sign::Forward);
        (re, im)
    } else {
        bluestein(h)
    };
    (1..=n / 2).map(|m| re[m] * re[m] + im[m] * im[m]).collect()
}

#[derive(Clone, Copy, PartialEq)]
enum Sign {
    /// `e^(−2πi jm/N)`.
    Forward,
    /// `e^(+2πi jm/N)` (unnormalised).
    Inverse,
}

/// In-place iterative radix-2 FFT; `re.len()` is a power of two.
fn fft(re: &mut [f64], im: &mut [f64], sign: Sign) {
    let n = re.len();
    debug_assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let s = if sign == Sign::Forward { -1.0 } else { 1.0 };
    // Twiddles of the largest stage, e^(∓2πi k/n), k < n/2; stage `len` uses every (n/len)-th.
    let half_n = n / 2;
    let tw: Vec<(f64, f64)> = (0..half_n)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / n as f64;
            (a.cos(), s * a.sin())
        })
        .collect();
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let (wr, wi) = tw[k * stride];
                let (a, b) = (start + k, start + k + half);
                let vr = re[b] * wr - im[b] * wi;
                let vi = re[b] * wi + im[b] * wr;
                re[b] = re[a] - vr;
                im[b] = im[a] - vi;
                re[a] += vr;
                im[a] += vi;
            }
        }
        len <<= 1;
    }
}

/// The full DFT of a real sequence of any length by Bluestein's algorithm.
fn bluestein(h: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = h.len();
    let m = (2 * n - 1).next_power_of_two();
    // Chirp c_j = e^(−iπ j²/n) = e^(−2πi (j² mod 2n)/(2n)).
    let two_n = 2 * n as u128;
    let chirp: Vec<(f64, f64)> = (0..n)
        .map(|j| {
            let r = (j as u128 * j as u128) % two_n;
            let a = PI * r as f64 / n as f64;
            (a.cos(), -a.sin())
        })
        .collect();
    // a_j = h_j c_j; b_j = conj(c_j) at j and at −j (mod m).
    let (mut ar, mut ai) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..n {
        ar[j] = h[j] * chirp[j].0;
        ai[j] = h[j] * chirp[j].1;
    }
    let (mut br, mut bi) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..n {
        br[j] = chirp[j].0;
        bi[j] = -chirp[j].1;
        if j > 0 {
            br[m - j] = chirp[j].0;
            bi[m - j] = -chirp[j].1;
        }
    }
    fft(&mut ar, &mut ai, Sign::Forward);
    fft(&mut br, &mut bi, Sign::Forward);
    for k in 0..m {
        let (xr, xi) = (ar[k] * br[k] - ai[k] * bi[k], ar[k] * bi[k] + ai[k] * br[k]);
        ar[k] = xr;
        ai[k] = xi;
    }
    fft(&mut ar, &mut ai, Sign::Inverse);
    let scale = 1.0 / m as f64;
    let mut re = Vec::with_capacity(n);
    let mut im = Vec::with_capacity(n);
    for k in 0..n {
        let (cr, ci) = chirp[k];
        let (yr, yi) = (ar[k] * scale, ai[k] * scale);
        re.push(yr * cr - yi * ci);
        im.push(yr * ci + yi * cr);
    }
    (re, im)
}
