//! `xtask bench`: the argument checks that need no measurement (the measurements themselves
//! are speeds, which tests never assert).

use super::common::*;

/// Runs `xtask bench ARGS` and returns (success, stderr).
fn bench(args: &[&str]) -> (bool, String) {
    let o = xtask().arg("bench").args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn baseline_section_needs_an_existing_binary_and_the_section() {
    let dir = tmp("bench-args");
    let out = dir.join("b.md");
    let out = out.to_str().unwrap();
    let (ok, err) = bench(&["--sections", "9", "--out", out]);
    assert!(
        !ok && err.contains("--sections 9 needs --baseline"),
        "{err}"
    );
    let (ok, err) = bench(&[
        "--sections",
        "9",
        "--baseline",
        "/no/such/beamfrac",
        "--out",
        out,
    ]);
    assert!(
        !ok && err.contains("/no/such/beamfrac: no such file"),
        "{err}"
    );
    let (ok, err) = bench(&["--sections", "2", "--baseline", "/bin/sh", "--out", out]);
    assert!(!ok && err.contains("section 9 only"), "{err}");
    let (ok, err) = bench(&["--sections", "10", "--out", out]);
    assert!(!ok && err.contains("there is no section 10"), "{err}");
    assert!(
        !dir.join("b.md").exists(),
        "nothing is written on bad arguments"
    );
}
