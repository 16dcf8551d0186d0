//! The README's results table is the one `cargo xtask report` wrote into the committed
//! combined report of the four paper campaigns (a check of the repository's files, so it lives
//! with the command that writes them, not in the `scaling` crate that formats the table).

use std::path::Path;

use scaling::RESULTS_TABLE_HEADER;

/// The lines of the table that starts with [`RESULTS_TABLE_HEADER`] in `text`, up to the first line
/// that is not a table row.
fn table_in(text: &str) -> Option<Vec<&str>> {
    let mut lines = text.lines().skip_while(|l| *l != RESULTS_TABLE_HEADER);
    let header = lines.next()?;
    let mut rows = vec![header];
    rows.extend(lines.take_while(|l| l.starts_with('|')));
    Some(rows)
}

/// The README's results table must be the one `cargo xtask report` wrote into the
/// committed combined report of the four paper campaigns (`data/results/report`), so
/// every number of it is reproduced by that command on the committed sample files.
#[test]
fn readme_results_table_is_the_committed_report_s() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let report = std::fs::read_to_string(root.join("data/results/report/report.md")).unwrap();
    let ours = table_in(&readme).expect("README has the results table");
    let theirs = table_in(&report).expect("the combined report has the results table");
    assert_eq!(
        ours, theirs,
        "README results table differs from data/results/report/report.md: regenerate the \
         combined report (README, Results) and copy its table"
    );
    assert!(
        ours.len() >= 3,
        "a header, a separator and at least one row"
    );
}

#[test]
fn table_in_stops_at_the_table_s_end() {
    let text = format!("intro\n\n{RESULTS_TABLE_HEADER}\n|---|\n| 1 | a |\n\nafter\n| x |\n");
    assert_eq!(
        table_in(&text).unwrap(),
        vec![RESULTS_TABLE_HEADER, "|---|", "| 1 | a |"]
    );
    assert!(table_in("no table here").is_none());
}
