//! Damaged copies of a valid file: the inputs of the readers' property tests (issue #38).
//!
//! Each test takes a valid file and damages it three ways: cut short ([`cut_at`],
//! [`truncated`]), one bit flipped ([`flip_bit`], [`flipped`]) and one JSON value replaced
//! by one of another type ([`wrong_value`], [`replace_field`]). What the reader must answer
//! is the test's own business; what the damage is, and the proptest set-up ([`config`]:
//! few cases, a fixed seed, no regression files), is the same everywhere.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use serde_json::Value;

/// `cases` cases from a fixed seed (the same cases on every run), no regression files
/// written.
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(38),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Where to cut a file of `len` bytes (`len` ≥ 1) at `fraction` ∈ [0, 1]: never past
/// `len − 1`, so that a cut file is always shorter than the file.
pub fn cut_at(len: usize, fraction: f64) -> usize {
    ((len as f64 * fraction) as usize).min(len - 1)
}

/// `text` cut at `fraction` of its bytes (never the whole), moved back to a character
/// boundary.
pub fn truncated(text: &str, fraction: f64) -> &str {
    let mut n = cut_at(text.len(), fraction);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    &text[..n]
}

/// Flips bit `bit` (0–7) of the byte at `fraction` of `bytes` (not empty).
pub fn flip_bit(bytes: &mut [u8], fraction: f64, bit: u8) {
    let i = cut_at(bytes.len(), fraction);
    bytes[i] ^= 1 << bit;
}

/// `text` with one bit flipped at `fraction` of its bytes, invalid UTF-8 made lossy.
pub fn flipped(text: &str, fraction: f64, bit: u8) -> String {
    let mut bytes = text.as_bytes().to_vec();
    flip_bit(&mut bytes, fraction, bit);
    String::from_utf8_lossy(&bytes).into_owned()
}

/// JSON values of every type but number and null: a boolean, text, an object, a mixed array.
pub fn wrong_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(serde_json::json!(true)),
        Just(serde_json::json!("text")),
        Just(serde_json::json!({"k": 1})),
        Just(serde_json::json!([[1, 2], "x"])),
    ]
}

/// Replaces the `k`-th path of `value` (objects' fields and arrays' first entries, depth
/// first; `k` modulo their number) by `by`. Returns the path (a JSON pointer) and whether
/// the value there had `by`'s JSON type already: then the file is not of a wrong type
/// (free text replaced by text), and a reader may accept it.
///
/// # Panics
/// When `value` has no path (a bare number, text, `[]` or `{}`): a fixture mistake.
pub fn replace_field(value: &mut Value, k: usize, by: Value) -> (String, bool) {
    fn paths(v: &Value, at: String, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                for (key, child) in m {
                    let p = format!("{at}/{key}");
                    out.push(p.clone());
                    paths(child, p, out);
                }
            }
            Value::Array(a) => {
                if let Some(first) = a.first() {
                    let p = format!("{at}/0");
                    out.push(p.clone());
                    paths(first, p, out);
                }
            }
            _ => {}
        }
    }
    let mut all = Vec::new();
    paths(value, String::new(), &mut all);
    assert!(!all.is_empty(), "a value without fields to replace");
    let path = all[k % all.len()].clone();
    let slot = value.pointer_mut(&path).expect("a path of the value");
    let same = std::mem::discriminant(slot) == std::mem::discriminant(&by);
    *slot = by;
    (path, same)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_are_shorter_than_the_file_and_on_char_boundaries() {
        assert_eq!(cut_at(10, 0.0), 0);
        assert_eq!(cut_at(10, 0.55), 5);
        assert_eq!(cut_at(10, 1.0), 9);
        // "é" is two bytes: a cut inside it moves back before it
        assert_eq!(truncated("aé", 0.9), "a");
        assert_eq!(truncated("abc", 1.0), "ab");
    }

    #[test]
    fn one_bit_flips() {
        let text = "abcd";
        let f = flipped(text, 0.5, 0);
        assert_eq!(f, "abbd");
        let diff: u32 = text
            .bytes()
            .zip(f.bytes())
            .map(|(a, b)| (a ^ b).count_ones())
            .sum();
        assert_eq!(diff, 1);
    }

    #[test]
    fn replace_field_walks_fields_and_first_entries() {
        let v = serde_json::json!({"a": 1, "b": [{"c": "x"}, {"c": "y"}]});
        // the paths, depth first: /a, /b, /b/0, /b/0/c
        let expect = [
            ("/a", false),
            ("/b", false),
            ("/b/0", false),
            ("/b/0/c", true),
        ];
        for (k, (path, same)) in expect.into_iter().enumerate() {
            let mut w = v.clone();
            assert_eq!(
                replace_field(&mut w, k, serde_json::json!("t")),
                (path.to_string(), same)
            );
            assert_eq!(w.pointer(path), Some(&serde_json::json!("t")));
        }
        // k wraps around
        let mut w = v.clone();
        assert_eq!(replace_field(&mut w, 4, serde_json::json!(true)).0, "/a");
    }
}
