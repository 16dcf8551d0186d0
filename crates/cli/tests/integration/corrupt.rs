//! Damaged run directories (issue #38): `beamfrac export`, which reads all three files of a
//! run (`summary.json`, `thresholds.json`, `events.jsonl`), answers a truncated file, a
//! flipped bit or a value of the wrong type with a one-line error naming the file, never a
//! panic; a damaged file is never exported as if it were whole.

use std::path::{Path, PathBuf};
use std::process::Output;

use proptest::prelude::*;
use test_support::damage::{config, cut_at, flip_bit};

use crate::{beamfrac, scratch};

/// A finished run at L = 4 (direct solver), made once.
fn run_dir() -> &'static Path {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("corrupt-run").join("run");
        let o = beamfrac(&[
            "run",
            "-L",
            "4",
            "-s",
            "2",
            "--solver",
            "direct",
            "-q",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        dir
    })
}

/// A copy of the run with `file` replaced by `bytes`, exported; the export's output.
fn export_with(file: &str, bytes: &[u8], case: &str) -> Output {
    let dir = scratch(&format!("corrupt-{case}"));
    let copy = dir.join("run");
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["summary.json", "thresholds.json", "events.jsonl"] {
        std::fs::copy(run_dir().join(f), copy.join(f)).unwrap();
    }
    std::fs::write(copy.join(file), bytes).unwrap();
    let out = dir.join("vtk");
    let o = beamfrac(&[
        "export",
        copy.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    let _ = std::fs::remove_dir_all(&dir);
    o
}

/// A clean refusal naming `file`: exit 1, one short `error:` message, no panic.
fn refused(o: &Output, file: &str) -> Result<(), TestCaseError> {
    let stderr = String::from_utf8_lossy(&o.stderr);
    prop_assert_eq!(o.status.code(), Some(1), "{}", stderr);
    prop_assert!(!stderr.contains("panicked"), "{}", stderr);
    prop_assert!(stderr.starts_with("error"), "{}", stderr);
    prop_assert!(stderr.contains(file), "{} not named: {}", file, stderr);
    Ok(())
}

const FILES: [&str; 3] = ["summary.json", "thresholds.json", "events.jsonl"];

#[test]
fn the_undamaged_run_exports() {
    for file in FILES {
        let bytes = std::fs::read(run_dir().join(file)).unwrap();
        let o = export_with(file, &bytes, "whole");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

proptest! {
    // few cases: each runs the binary
    #![proptest_config(config(12))]

    /// Any file cut short is refused, naming it (cutting only the last line's newline
    /// leaves every record whole: that still exports).
    #[test]
    fn truncated_files_are_refused(which in 0..3usize, cut in 0.0..1.0f64) {
        let file = FILES[which];
        let bytes = std::fs::read(run_dir().join(file)).unwrap();
        let n = cut_at(bytes.len(), cut);
        let o = export_with(file, &bytes[..n], "cut");
        if bytes[n..].iter().all(u8::is_ascii_whitespace) {
            prop_assert!(o.status.success());
        } else {
            refused(&o, file)?;
        }
    }

    /// A value of the wrong type in any record is refused, naming the file.
    #[test]
    fn wrong_types_are_refused(
        which in 0..3usize,
        key in prop::sample::select(vec!["L", "D", "seed", "broken", "heights", "t_A", "beam", "step", "axis"]),
        by in prop::sample::select(vec!["true", "\"text\"", "{\"k\": 1}", "-1.5"]),
    ) {
        let file = FILES[which];
        let text = std::fs::read_to_string(run_dir().join(file)).unwrap();
        // the key's value in the first record that has it (each line of events.jsonl is one)
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let record = if file == "events.jsonl" { 0 } else { usize::MAX };
        let mut changed = false;
        if record == 0 {
            let mut v: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
            if v.get(key).is_some() {
                v[key] = serde_json::from_str(by).unwrap();
                lines[0] = v.to_string();
                changed = true;
            }
        } else {
            let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
            if v.get(key).is_some() {
                v[key] = serde_json::from_str(by).unwrap();
                lines = vec![v.to_string()];
                changed = true;
            }
        }
        prop_assume!(changed);
        let o = export_with(file, (lines.join("\n") + "\n").as_bytes(), "types");
        refused(&o, file)?;
    }

    /// A flipped bit never panics: refused with a message naming a file of the run, or
    /// exported (a flip inside a number that no check reads, such as a force).
    #[test]
    fn flipped_bits_never_panic(which in 0..3usize, at in 0.0..1.0f64, bit in 0..8u8) {
        let file = FILES[which];
        let mut bytes = std::fs::read(run_dir().join(file)).unwrap();
        flip_bit(&mut bytes, at, bit);
        let o = export_with(file, &bytes, "flip");
        let stderr = String::from_utf8_lossy(&o.stderr);
        prop_assert!(!stderr.contains("panicked"), "{}", stderr);
        if !o.status.success() {
            prop_assert!(
                FILES.iter().any(|f| stderr.contains(f)) || stderr.contains("run"),
                "{}",
                stderr
            );
        }
    }
}
