//! The repository's documents: every relative link of the Markdown files a reader opens
//! (README, ARCHITECTURE, CHANGELOG, docs/, python/README, the committed reports) points at a
//! file that exists; nothing in the source tree points outside the repository (a clone has
//! only what is in it); `scripts/reports.sh` regenerates every committed report.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The Markdown files checked: the top-level ones, docs/, python/ and every report.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files: Vec<PathBuf> = [
        "README.md",
        "ARCHITECTURE.md",
        "CHANGELOG.md",
        "python/README.md",
    ]
    .iter()
    .map(|f| root.join(f))
    .collect();
    let mut dirs = vec![root.join("docs"), root.join("data/results")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                // sample directories hold JSON only
                let name = path.file_name().unwrap().to_string_lossy().into_owned();
                if !(name.starts_with('D') || name.starts_with('L')) {
                    dirs.push(path);
                }
            } else if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The targets of the inline links and images `](target)` of a Markdown text, outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            let Some(end) = rest.find(')') else { break };
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_of_the_documents_resolves() {
    let docs = documents();
    assert!(docs.len() > 15, "{} documents", docs.len());
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with('#') || target.starts_with("mailto:") {
                continue;
            }
            let path = target.split('#').next().unwrap();
            checked += 1;
            if !doc.parent().unwrap().join(path).exists() {
                broken.push(format!(
                    "{}: {target}",
                    doc.strip_prefix(root()).unwrap().display()
                ));
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} links found: is the parser right?"
    );
    assert!(
        broken.is_empty(),
        "links to nothing:\n{}",
        broken.join("\n")
    );
}

/// Every text file of the source tree: what a clone holds (build output, caches and the
/// results' data files left out).
fn source_files() -> Vec<PathBuf> {
    const SKIP_DIRS: [&str; 6] = [
        "target",
        ".git",
        "runs",
        "__pycache__",
        ".pytest_cache",
        ".venv",
    ];
    const DATA: [&str; 5] = ["json", "svg", "png", "csv", "state"];
    let mut files = Vec::new();
    let mut dirs = vec![root()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                if !SKIP_DIRS.contains(&name.as_str()) {
                    dirs.push(path);
                }
            } else if !path
                .extension()
                .is_some_and(|e| DATA.contains(&e.to_string_lossy().as_ref()))
            {
                files.push(path);
            }
        }
    }
    files
}

#[test]
fn nothing_points_outside_the_repository() {
    let outside = ["..", "/shared"].concat(); // not spelled whole, so that this file passes
    let files = source_files();
    assert!(files.len() > 200, "{} files", files.len());
    let mentions: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let text = std::fs::read(f).ok()?;
            let text = String::from_utf8_lossy(&text);
            text.lines()
                .position(|l| l.contains(&outside))
                .map(|n| format!("{}:{}", f.strip_prefix(root()).unwrap().display(), n + 1))
        })
        .collect();
    assert!(
        mentions.is_empty(),
        "paths outside the repository:\n{}",
        mentions.join("\n")
    );
}

/// `scripts/reports.sh` regenerates every committed campaign report: its list of campaigns
/// is exactly the results directories that hold a `report/report.md`.
#[test]
fn the_report_script_lists_every_campaign_with_a_report() {
    let script = std::fs::read_to_string(root().join("scripts/reports.sh")).unwrap();
    let line = script
        .lines()
        .find(|l| l.starts_with("for campaign in "))
        .expect("the script's loop over campaigns");
    let mut listed: Vec<&str> = line
        .trim_start_matches("for campaign in ")
        .trim_end_matches("; do")
        .split_whitespace()
        .collect();
    listed.sort_unstable();
    let mut reported: Vec<String> = std::fs::read_dir(root().join("data/results"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("campaign.json").is_file() && p.join("report/report.md").is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    reported.sort_unstable();
    assert_eq!(listed, reported);
}
