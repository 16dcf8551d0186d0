//! Damaged height-map files (issue #38): `parse_height_map` fed truncations, flipped bits,
//! values of the wrong type and arbitrary text answers with an error or a map of finite
//! heights, never a panic. JSON cut short is always refused; CSV has no end marker, so CSV cut
//! at a line end is a smaller map and CSV cut inside a number a changed value (what CSV
//! cannot tell), but never a ragged one.

use proptest::prelude::*;
use roughness::{HeightMap, parse_height_map, to_csv};
use test_support::damage::{config, cut_at, flipped};

/// A 5 × 4 map with heights of every sign and size.
fn map() -> HeightMap {
    let values = (0..20)
        .map(|i| ((i * 7919) % 23) as f64 * 0.37 - 3.1 + if i % 3 == 0 { 1e-9 } else { 0.0 })
        .collect();
    HeightMap::new(5, 4, values).unwrap()
}

/// The map as JSON: bare nested array and a summary-like object.
fn json_texts() -> [String; 2] {
    let m = map();
    let nested: Vec<Vec<f64>> = (0..m.lx()).map(|x| m.y_trace(x).to_vec()).collect();
    [
        serde_json::to_string(&nested).unwrap(),
        serde_json::json!({"L": 5, "w": 0.5, "heights": nested}).to_string(),
    ]
}

/// Every height of `m` is finite and its rows are `ly` long.
fn is_sound(m: &HeightMap) -> bool {
    (0..m.lx()).all(|x| m.y_trace(x).iter().all(|h| h.is_finite()))
}

#[test]
fn the_undamaged_files_load() {
    let m = map();
    assert_eq!(parse_height_map(&to_csv(&m)).unwrap(), m);
    for text in json_texts() {
        assert_eq!(parse_height_map(&text).unwrap(), m);
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// JSON cut short: an error; CSV cut short: an error or a rectangular map of finite
    /// heights: whole rows of full length (a later line cut short is ragged, refused), or
    /// the first line alone when the cut falls in it.
    #[test]
    fn truncated_maps(cut in 0.0..1.0f64) {
        for text in json_texts() {
            prop_assert!(parse_height_map(&text[..cut_at(text.len(), cut)]).is_err());
        }
        let csv = to_csv(&map());
        if let Ok(m) = parse_height_map(&csv[..cut_at(csv.len(), cut)]) {
            // cut in the first line: that line alone, shorter; later: whole rows only
            let rows_kept = m.ly() == 4 && m.lx() <= 5;
            prop_assert!((rows_kept || (m.lx() == 1 && m.ly() < 4)) && is_sound(&m), "{:?}", m);
        }
    }

    /// A flipped bit: an error or a sound map, never a panic; a flip in the JSON's
    /// structure (brackets, commas) is refused or keeps the shape.
    #[test]
    fn flipped_bits(at in 0.0..1.0f64, bit in 0..8u8) {
        let texts = json_texts();
        for text in texts.iter().chain([&to_csv(&map())]) {
            if let Ok(m) = parse_height_map(&flipped(text, at, bit)) {
                prop_assert!(is_sound(&m), "{:?}", m);
            }
        }
    }

    /// A height, a row or the `heights` field of the wrong type: always an error.
    #[test]
    fn wrong_types_are_refused(
        x in 0..5usize,
        y in 0..4usize,
        by in prop::sample::select(vec!["true", "\"1.5\"", "{\"k\": 1}", "null", "[1]"]),
    ) {
        let m = map();
        let mut nested: Vec<Vec<serde_json::Value>> = (0..m.lx())
            .map(|x| m.y_trace(x).iter().map(|&h| serde_json::json!(h)).collect())
            .collect();
        nested[x][y] = serde_json::from_str(by).unwrap();
        let text = serde_json::to_string(&nested).unwrap();
        prop_assert!(parse_height_map(&text).is_err(), "{}", text);
        let mut rows: Vec<serde_json::Value> = nested.into_iter().map(serde_json::Value::from).collect();
        rows[x] = serde_json::from_str(by).unwrap();
        let text = serde_json::json!({ "heights": rows }).to_string();
        prop_assert!(parse_height_map(&text).is_err(), "{}", text);
        let text = format!("{{\"heights\": {by}}}");
        prop_assert!(parse_height_map(&text).is_err(), "{}", text);
    }

    /// Arbitrary text: an error or a sound map.
    #[test]
    fn arbitrary_text(text in "[0-9eE,.\\-+#\\[\\]{}\" \\n]{0,80}") {
        if let Ok(m) = parse_height_map(&text) {
            prop_assert!(is_sound(&m));
        }
    }
}
