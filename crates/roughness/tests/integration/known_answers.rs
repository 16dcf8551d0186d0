//! Height maps whose widths are known in closed form, and the basic
//! `HeightMap` contract.

use roughness::{
    Boundary, HeightMap, Roughness, RoughnessError, detrend, detrended_variance,
    least_squares_line, periodic_variance, trace_width, w_x_squared, w_y_squared,
};

use crate::common::{assert_close, brute_force_detrended_variance, gaussian, rng};

/// Detrended variance of the step 0 (i < n/2), 1 (i ≥ n/2) for even n, from
/// var(h) − cov(i, h)² / var(i) with var(h) = 1/4, cov = n/8 and
/// var(i) = (n² − 1)/12.
fn step_variance_closed_form(n: usize) -> f64 {
    let n = n as f64;
    0.25 - 3.0 * n * n / (16.0 * (n * n - 1.0))
}

#[test]
fn flat_plane_has_zero_roughness() {
    for (lx, ly) in [(1, 1), (7, 5), (32, 32)] {
        let map = HeightMap::from_fn(lx, ly, |_, _| 3.25).unwrap();
        let r = Roughness::of(&map);
        assert!(
            r.w_x.abs() < 1e-14 && r.w_y.abs() < 1e-14 && r.w.abs() < 1e-14,
            "{r:?}"
        );
    }
}

#[test]
fn tilted_plane_has_zero_roughness_after_drift_removal() {
    for (lx, ly) in [(13, 9), (64, 64), (3, 200)] {
        let map =
            HeightMap::from_fn(lx, ly, |x, y| 0.37 * x as f64 - 1.9 * y as f64 + 1.0e3).unwrap();
        let r = Roughness::of(&map);
        assert!(r.w_x < 1e-12, "w_x = {}", r.w_x);
        assert!(r.w_y < 1e-12, "w_y = {}", r.w_y);
        assert!(r.w < 1e-12, "w = {}", r.w);
    }
}

#[test]
fn adding_a_tilt_does_not_change_the_widths() {
    let mut g = rng(11);
    let base: Vec<f64> = (0..20 * 17).map(|_| gaussian(&mut g)).collect();
    let map = HeightMap::new(20, 17, base.clone()).unwrap();
    let tilted = HeightMap::from_fn(20, 17, |x, y| {
        base[x * 17 + y] + 5.0 * x as f64 - 0.25 * y as f64 + 40.0
    })
    .unwrap();
    let (a, b) = (Roughness::of(&map), Roughness::of(&tilted));
    assert_close(b.w_x, a.w_x, 1e-10);
    assert_close(b.w_y, a.w_y, 1e-10);
    assert_close(b.w, a.w, 1e-10);
    assert!(a.w_x > 0.5, "random map should be rough: {a:?}");
}

#[test]
fn step_along_x_matches_closed_form_and_is_flat_along_y() {
    for (lx, ly) in [(2, 3), (4, 1), (10, 5), (64, 7), (256, 2)] {
        let map = HeightMap::from_fn(lx, ly, |x, _| if x < lx / 2 { 0.0 } else { 1.0 }).unwrap();
        let expected = step_variance_closed_form(lx);
        let trace: Vec<f64> = map.x_trace(0).collect();
        assert_close(brute_force_detrended_variance(&trace), expected, 1e-12);
        let r = Roughness::of(&map);
        assert_close(r.w_x_squared(), expected, 1e-12);
        assert_close(w_x_squared(&map), expected, 1e-12);
        assert_eq!(r.w_y, 0.0);
        assert_close(r.w, (expected / 2.0).sqrt(), 1e-12);
    }
    // Large-n limit 1/16 and the n = 4 value by hand: residuals ±1/10, ±3/10.
    assert_close(step_variance_closed_form(4), 0.05, 1e-15);
    assert_close(step_variance_closed_form(1 << 20), 1.0 / 16.0, 1e-9);
}

#[test]
fn step_along_y_is_flat_along_x() {
    let map = HeightMap::from_fn(5, 12, |_, y| if y < 6 { 0.0 } else { 1.0 }).unwrap();
    let r = Roughness::of(&map);
    assert_eq!(r.w_x, 0.0);
    assert_close(r.w_y_squared(), step_variance_closed_form(12), 1e-12);
    assert_close(w_y_squared(&map), step_variance_closed_form(12), 1e-12);
    // Transposing swaps the two directions.
    let t = Roughness::of(&map.transposed());
    assert_close(t.w_x, r.w_y, 1e-15);
    assert_close(t.w_y, r.w_x, 1e-15);
}

#[test]
fn odd_step_matches_brute_force() {
    let lx = 11;
    let map = HeightMap::from_fn(lx, 3, |x, _| if x < lx / 2 { -2.0 } else { 3.0 }).unwrap();
    let trace: Vec<f64> = map.x_trace(1).collect();
    assert_close(
        Roughness::of(&map).w_x_squared(),
        brute_force_detrended_variance(&trace),
        1e-12,
    );
}

#[test]
fn kink_matches_hand_value_and_brute_force() {
    // h = 1, 0, 1: residuals 1/3, -2/3, 1/3 → variance 2/9.
    assert_close(detrended_variance(&[1.0, 0.0, 1.0]), 2.0 / 9.0, 1e-15);
    // Symmetric V: the fitted slope is zero, variance = var(|i − c|).
    let v: Vec<f64> = (0..9).map(|i| (i as f64 - 4.0).abs()).collect();
    let mean = v.iter().sum::<f64>() / 9.0;
    let var = v.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / 9.0;
    assert_close(detrended_variance(&v), var, 1e-14);
    assert_close(least_squares_line(&v).slope, 0.0, 1e-15);
    // Asymmetric kinks on rectangular maps along x and along y.
    for (lx, ly, c) in [(12, 4, 2.0), (31, 6, 20.5), (100, 3, 70.0)] {
        let map = HeightMap::from_fn(lx, ly, |x, _| 0.7 * (x as f64 - c).abs()).unwrap();
        let trace: Vec<f64> = map.x_trace(ly - 1).collect();
        let expected = brute_force_detrended_variance(&trace);
        assert!(expected > 0.0);
        let r = Roughness::of(&map);
        assert_close(r.w_x_squared(), expected, 1e-12);
        assert_eq!(r.w_y, 0.0);
        let ry = Roughness::of(&map.transposed());
        assert_close(ry.w_y_squared(), expected, 1e-12);
        assert_eq!(ry.w_x, 0.0);
    }
}

#[test]
fn short_traces_have_zero_variance() {
    assert_eq!(detrended_variance(&[]), 0.0);
    assert_eq!(detrended_variance(&[5.0]), 0.0);
    assert_eq!(detrended_variance(&[1.0, 7.0]), 0.0);
    assert_eq!(trace_width(&[1.0, 7.0]), 0.0);
    let one = HeightMap::new(1, 1, vec![2.0]).unwrap();
    assert_eq!(
        Roughness::of(&one),
        Roughness {
            w_x: 0.0,
            w_y: 0.0,
            w: 0.0
        }
    );
    // Lx = 2: X traces vanish, Y traces (length 3) do not.
    let map = HeightMap::from_nested(&[vec![0.0, 1.0, 0.0], vec![5.0, -1.0, 2.0]]).unwrap();
    let r = Roughness::of(&map);
    assert_eq!(r.w_x, 0.0);
    let expected = (brute_force_detrended_variance(&[0.0, 1.0, 0.0])
        + brute_force_detrended_variance(&[5.0, -1.0, 2.0]))
        / 2.0;
    assert_close(r.w_y_squared(), expected, 1e-14);
}

/// Issue #38: a map whose traces are too short to have a width (W = 0 whatever the heights)
/// is refused by `try_of_traces`, naming the direction; from the shortest trace with a width
/// on, it gives what `of_traces` gives.
#[test]
fn traces_too_short_for_a_width_are_refused() {
    let one = HeightMap::new(1, 1, vec![2.0]).unwrap();
    for boundary in [Boundary::Open, Boundary::Periodic] {
        assert!(matches!(
            Roughness::try_of_traces(&one, boundary),
            Err(RoughnessError::DegenerateTraces {
                along: "x",
                len: 1,
                ..
            })
        ));
    }
    // 2 × 3: the open X traces of 2 points lie on their line; periodic ones keep a width
    let map = HeightMap::from_nested(&[vec![0.0, 1.0, 0.0], vec![5.0, -1.0, 2.0]]).unwrap();
    let refused = Roughness::try_of_traces(&map, Boundary::Open).unwrap_err();
    assert!(matches!(
        refused,
        RoughnessError::DegenerateTraces {
            along: "x",
            len: 2,
            needed: 3,
            ..
        }
    ));
    assert!(refused.to_string().contains("zero width"), "{refused}");
    let periodic = Roughness::try_of_traces(&map, Boundary::Periodic).unwrap();
    assert_eq!(periodic, Roughness::of_traces(&map, Boundary::Periodic));
    assert!(periodic.w_x > 0.0);
    // one profile (1 × n): the Y trace has a width, the X traces do not
    let profile = HeightMap::new(1, 8, (0..8).map(|i| (i % 3) as f64).collect()).unwrap();
    assert!(matches!(
        Roughness::try_of_traces(&profile, Boundary::Open),
        Err(RoughnessError::DegenerateTraces {
            along: "x",
            len: 1,
            ..
        })
    ));
    let tall = HeightMap::from_fn(8, 2, |x, y| (x * y) as f64).unwrap();
    assert!(matches!(
        Roughness::try_of_traces(&tall, Boundary::Open),
        Err(RoughnessError::DegenerateTraces {
            along: "y",
            len: 2,
            ..
        })
    ));
    // 3 × 3 open: the smallest map with a width, equal to of_traces
    let zigzag = HeightMap::from_fn(3, 3, |x, y| ((x + 2 * y) % 3) as f64).unwrap();
    let r = Roughness::try_of_traces(&zigzag, Boundary::Open).unwrap();
    assert_eq!(r, Roughness::of(&zigzag));
    assert!(r.w_x > 0.0 && r.w_y > 0.0);
}

#[test]
fn widths_equal_explicit_trace_averages_on_a_random_rectangular_map() {
    let mut g = rng(3);
    let (lx, ly) = (23, 9);
    let map = HeightMap::from_fn(lx, ly, |_, _| gaussian(&mut g)).unwrap();
    let wx2 = (0..ly)
        .map(|y| brute_force_detrended_variance(&map.x_trace(y).collect::<Vec<_>>()))
        .sum::<f64>()
        / ly as f64;
    let wy2 = (0..lx)
        .map(|x| brute_force_detrended_variance(map.y_trace(x)))
        .sum::<f64>()
        / lx as f64;
    let r = Roughness::of(&map);
    assert_close(r.w_x, wx2.sqrt(), 1e-12);
    assert_close(r.w_y, wy2.sqrt(), 1e-12);
    assert_close(r.w, ((wx2 + wy2) / 2.0).sqrt(), 1e-12);
    assert_eq!(
        Roughness::from_squares(wx2, wy2).w,
        ((wx2 + wy2) / 2.0).sqrt()
    );
}

#[test]
fn large_offset_does_not_cancel() {
    let mut g = rng(5);
    let small: Vec<f64> = (0..1000).map(|_| gaussian(&mut g)).collect();
    let shifted: Vec<f64> = small
        .iter()
        .enumerate()
        .map(|(i, h)| h + 1.0e8 + 1.0e3 * i as f64)
        .collect();
    let (a, b) = (detrended_variance(&small), detrended_variance(&shifted));
    assert!((a - b).abs() < 1e-6 * a, "{a} vs {b}");
}

#[test]
fn line_and_residuals() {
    let line = least_squares_line(&[1.0, 3.0, 5.0, 7.0]);
    assert_close(line.slope, 2.0, 1e-15);
    assert_close(line.intercept, 1.0, 1e-15);
    assert_close(line.at(10), 21.0, 1e-14);
    let r = detrend(&[1.0, 0.0, 1.0]);
    for (a, b) in r.iter().zip([1.0 / 3.0, -2.0 / 3.0, 1.0 / 3.0]) {
        assert_close(*a, b, 1e-15);
    }
    assert_eq!(least_squares_line(&[]).slope, 0.0);
    assert_eq!(least_squares_line(&[4.0]).intercept, 4.0);
}

#[test]
fn layout_is_x_major_with_heights_x_y() {
    let nested = vec![vec![0.0, 1.0, 2.0], vec![10.0, 11.0, 12.0]];
    let map = HeightMap::from_nested(&nested).unwrap();
    assert_eq!((map.lx(), map.ly(), map.len()), (2, 3, 6));
    assert!(!map.is_empty());
    assert_eq!(map.get(1, 2), 12.0);
    assert_eq!(map.try_get(0, 1), Some(1.0));
    assert_eq!(map.try_get(2, 0), None);
    assert_eq!(map.try_get(0, 3), None);
    assert_eq!(map.x_trace(1).collect::<Vec<_>>(), vec![1.0, 11.0]);
    assert_eq!(map.x_trace(1).len(), 2);
    assert_eq!(map.y_trace(1), &[10.0, 11.0, 12.0]);
    assert_eq!(map.values(), &[0.0, 1.0, 2.0, 10.0, 11.0, 12.0]);
    assert_eq!(map.to_nested(), nested);
    let t = map.transposed();
    assert_eq!((t.lx(), t.ly()), (3, 2));
    assert_eq!(t.get(2, 1), 12.0);
    assert_eq!(t.transposed(), map);
    assert_eq!(
        HeightMap::new(2, 3, map.clone().into_values()).unwrap(),
        map
    );
}

#[test]
fn invalid_maps_are_rejected() {
    assert_eq!(
        HeightMap::new(0, 3, vec![]),
        Err(RoughnessError::EmptyMap { lx: 0, ly: 3 })
    );
    assert_eq!(
        HeightMap::new(2, 2, vec![1.0; 3]),
        Err(RoughnessError::LengthMismatch {
            lx: 2,
            ly: 2,
            expected: 4,
            got: 3
        })
    );
    assert!(matches!(
        HeightMap::new(usize::MAX, 2, vec![]),
        Err(RoughnessError::TooLarge { .. })
    ));
    assert!(matches!(
        HeightMap::new(2, 2, vec![0.0, 1.0, f64::NAN, 0.0]),
        Err(RoughnessError::NonFiniteHeight { x: 1, y: 0, .. })
    ));
    assert!(matches!(
        HeightMap::from_fn(3, 3, |x, y| if (x, y) == (2, 1) {
            f64::INFINITY
        } else {
            0.0
        }),
        Err(RoughnessError::NonFiniteHeight { x: 2, y: 1, .. })
    ));
    let empty: [Vec<f64>; 0] = [];
    assert_eq!(
        HeightMap::from_nested(&empty),
        Err(RoughnessError::EmptyMap { lx: 0, ly: 0 })
    );
    assert_eq!(
        HeightMap::from_nested(&[Vec::<f64>::new()]),
        Err(RoughnessError::EmptyMap { lx: 1, ly: 0 })
    );
    assert_eq!(
        HeightMap::from_nested(&[vec![1.0, 2.0], vec![3.0]]),
        Err(RoughnessError::Ragged {
            x: 1,
            expected: 2,
            got: 1
        })
    );
    let msg = HeightMap::from_nested(&[vec![1.0, 2.0], vec![3.0]])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("heights[1]"), "{msg}");
}

#[test]
#[should_panic(expected = "out of bounds")]
fn get_out_of_bounds_panics_with_a_message() {
    let map = HeightMap::new(2, 2, vec![0.0; 4]).unwrap();
    let _ = map.get(0, 2);
}

/// Periodic traces lose only their mean: a ramp 0..n−1 keeps its variance (n² − 1)/12 (a
/// uniform distribution over n sites) where the open detrending leaves nothing; a step of
/// height 1 over half an even trace has variance 1/4; each direction on its own.
#[test]
fn periodic_traces_remove_only_their_mean() {
    for n in [4usize, 5, 8, 13] {
        let ramp: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let nf = n as f64;
        assert_close(periodic_variance(&ramp), (nf * nf - 1.0) / 12.0, 1e-12);
        assert!(detrended_variance(&ramp).abs() < 1e-12);
    }
    assert_eq!(periodic_variance(&[0.0, 0.0, 1.0, 1.0]), 0.25);
    assert_eq!(periodic_variance(&[3.0]), 0.0);
    // h(x, y) = x on 6 × 4: X traces are ramps of 6, Y traces constant
    let map = HeightMap::from_fn(6, 4, |x, _| x as f64).unwrap();
    let r = Roughness::of_traces(&map, Boundary::Periodic);
    assert_close(r.w_x * r.w_x, 35.0 / 12.0, 1e-12);
    assert_eq!(r.w_y, 0.0);
    assert_close(r.w * r.w, 35.0 / 24.0, 1e-12);
    assert_eq!(
        Roughness::of_traces(&map, Boundary::Open),
        Roughness::of(&map)
    );
}
