//! The README's first command prints what the README says it prints: the same breaks, peak,
//! widths and wording, the wall time and the results directory aside (README "Set up and
//! run"; its second command, the tests, is this suite).

use crate::{beamfrac, scratch};

/// The README's first command, its arguments after `cargo run --release --`.
fn readme_command(readme: &str) -> Vec<String> {
    let line = readme
        .lines()
        .find(|l| l.starts_with("cargo run --release -- run "))
        .expect("the README's first command");
    line["cargo run --release -- ".len()..]
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

/// The line the README quotes after "The first command prints something like".
fn readme_output(readme: &str) -> String {
    let after = readme
        .split_once("The first command prints something like")
        .expect("the README quotes the first command's output")
        .1;
    let block = after.split("```").nth(1).expect("a code block");
    block.trim().to_string()
}

/// The line without its wall time and results directory, which differ from run to run.
fn steady(line: &str) -> String {
    let (head, rest) = line.split_once(" Wall time ").expect("a wall time");
    let (_, tail) = rest
        .split_once(" s. Results in ")
        .expect("a results directory");
    assert!(tail.ends_with('.'), "{line}");
    head.to_string()
}

#[test]
fn the_readme_s_first_command_prints_what_the_readme_quotes() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    let mut args = readme_command(&readme);
    assert_eq!(args[0], "run", "{args:?}");
    // the results go to a scratch directory, not into the working tree
    let at = args.iter().position(|a| a == "--out").expect("--out") + 1;
    let dir = scratch("readme").join("example");
    args[at] = dir.to_str().unwrap().to_string();
    let words: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = beamfrac(&words);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    assert_eq!(steady(printed.trim()), steady(&readme_output(&readme)));
}
