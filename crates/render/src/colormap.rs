//! Colour maps from `[0, 1]` to linear RGB in `[0, 1]`.

/// matplotlib's viridis at nine evenly spaced points (sRGB bytes), linearly interpolated: dark
/// blue-purple at 0, green in the middle, yellow at 1; perceptually ordered and readable in
/// grey.
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [72, 36, 117],
    [59, 82, 139],
    [44, 113, 142],
    [33, 145, 140],
    [40, 174, 128],
    [94, 201, 98],
    [170, 220, 50],
    [253, 231, 37],
];

/// Viridis at `t` (clamped to `[0, 1]`), as RGB in `[0, 1]`.
pub fn viridis(t: f64) -> [f64; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let pos = t * (VIRIDIS.len() - 1) as f64;
    let i = (pos.floor() as usize).min(VIRIDIS.len() - 2);
    let f = pos - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|c| (a[c] as f64 * (1.0 - f) + b[c] as f64 * f) / 255.0)
}

#[cfg(test)]
mod tests {
    use super::viridis;

    #[test]
    fn ends_and_middle_are_viridis() {
        let to_bytes = |c: [f64; 3]| c.map(|v| (v * 255.0).round() as u8);
        assert_eq!(to_bytes(viridis(0.0)), [68, 1, 84]);
        assert_eq!(to_bytes(viridis(1.0)), [253, 231, 37]);
        assert_eq!(to_bytes(viridis(0.5)), [33, 145, 140]);
        assert_eq!(to_bytes(viridis(-3.0)), [68, 1, 84]);
        assert_eq!(to_bytes(viridis(7.0)), [253, 231, 37]);
        // brightness rises along the map
        let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        for k in 0..20 {
            let (a, b) = (k as f64 / 20.0, (k + 1) as f64 / 20.0);
            assert!(lum(viridis(b)) > lum(viridis(a)), "{a}");
        }
    }
}
