//! The crate's DFT (radix-2 and Bluestein) against the O(n²) sum.

use std::f64::consts::PI;

use roughness::dft_power;

use crate::common::{gaussian, rng};

/// |Σ_j h_j e^(−2πi jm/n)|² for m = 1 … n/2 by the plain double sum, with
/// the phase reduced to the integer jm mod n first.
pub fn naive_dft_power(h: &[f64]) -> Vec<f64> {
    let n = h.len();
    (1..=n / 2)
        .map(|m| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, &v) in h.iter().enumerate() {
                let a = 2.0 * PI * ((j * m) % n) as f64 / n as f64;
                re += v * a.cos();
                im -= v * a.sin();
            }
            re * re + im * im
        })
        .collect()
}

#[test]
fn dft_matches_the_plain_sum_for_every_kind_of_length() {
    let mut r = rng(3);
    let lengths = (2..=40).chain([63, 64, 97, 100, 127, 128, 255, 256, 1000, 1021, 1024]);
    for n in lengths {
        let h: Vec<f64> = (0..n).map(|_| gaussian(&mut r) + 5.0).collect();
        let fast = dft_power(&h);
        let slow = naive_dft_power(&h);
        assert_eq!(fast.len(), n / 2);
        let scale: f64 = h.iter().map(|v| v * v).sum::<f64>();
        for (m, (a, b)) in fast.iter().zip(&slow).enumerate() {
            assert!(
                (a - b).abs() <= 1e-11 * scale,
                "n = {n}, m = {}: {a} vs {b}",
                m + 1
            );
        }
    }
}

#[test]
fn dft_of_a_cosine_and_a_delta_by_hand() {
    // h_j = cos(2π·3j/n): F_3 = n/2 exactly, every other m in 1..n/2 zero.
    for n in [12usize, 13, 16] {
        let h: Vec<f64> = (0..n)
            .map(|j| (2.0 * PI * 3.0 * j as f64 / n as f64).cos())
            .collect();
        for (i, p) in dft_power(&h).iter().enumerate() {
            let expected = if i + 1 == 3 {
                (n * n) as f64 / 4.0
            } else {
                0.0
            };
            assert!((p - expected).abs() < 1e-10, "n {n} m {}: {p}", i + 1);
        }
    }
    // A delta: |F_m| = 1 for every m.
    let mut h = vec![0.0; 7];
    h[2] = 1.0;
    for p in dft_power(&h) {
        assert!((p - 1.0).abs() < 1e-14);
    }
    assert!(dft_power(&[1.0]).is_empty());
}
