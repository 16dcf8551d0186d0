//! Helpers: temporary results directories and a tiny campaign.

use std::path::PathBuf;

use campaign::Campaign;

/// A fresh directory under the target directory, named after the test.
pub fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("campaign-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary directory");
    dir
}

/// A tiny campaign: D = 2, L = 3 and 4, `samples` per size (each sample a fraction of a
/// second).
pub fn tiny(samples: usize) -> Campaign {
    let text = format!(
        "name = \"tiny\"\ndisorders = [2.0]\nsizes = [3, 4]\nsamples = {samples}\nbase_seed = 5\n\
         fit = {{ min_l = 3, max_l = 4 }}\n"
    );
    Campaign::parse(&text, String::new()).expect("tiny campaign parses")
}

/// The committed campaign files and results.
pub fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data")
}
