//! `beamfrac run` stopped by SIGTERM or SIGINT: a real signal to a real process. It stops
//! after the break under way, saves its state, writes no summary or events file (nor a
//! temporary one), says where it stopped and how to resume, and exits with 128 + the signal.
//! The resume itself: `resume.rs`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::{file_names, number_after, scratch};

/// Sends signal `name` (`TERM`, `INT`, `KILL`) to `child`.
pub(crate) fn signal_to(child: &std::process::Child, name: &str) {
    let kill = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

/// Waits until the run has broken a beam (its events file under the temporary name is not
/// empty), so the signal meets the breaking loop and not the start-up.
pub(crate) fn wait_for_a_break(out: &Path, child: &mut std::process::Child) {
    wait_for_file(&out.join(".events.jsonl.partial"), child, "a break");
}

/// Waits until `path` exists and is not empty while `child` runs (`what` names it in the
/// failure: the child ended first, or two minutes passed).
pub(crate) fn wait_for_file(path: &Path, child: &mut std::process::Child, what: &str) {
    let start = Instant::now();
    while std::fs::metadata(path).map_or(true, |m| m.len() == 0) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before {what}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no {what} in two minutes"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn stopped_by(signal: &str, name: &str, code: i32) {
    let dir = scratch(&format!("signal-{signal}"));
    let out = dir.join("run");
    // L = 14: thousands of breaks, several seconds; the signal comes after the first
    let mut child = Command::new(env!("CARGO_BIN_EXE_beamfrac"))
        .args(["run", "-L", "14", "-D", "2", "-s", "5", "-q", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_a_break(&out, &mut child);
    signal_to(&child, signal);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{signal}: {stderr}");
    assert!(
        stderr.contains(&format!("stopped by {name} after ")),
        "{stderr}"
    );
    assert!(stderr.contains("last λ_c = "), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "its state is saved in {}; `beamfrac run --out {} --resume` continues it (no \
             summary.json or events.jsonl written yet)",
            out.join("run.state").display(),
            out.display()
        )),
        "{stderr}"
    );
    let breaks = number_after(&stderr, "after ");
    assert!(breaks >= 1, "{stderr}");
    // nothing half-written: only the complete thresholds file and the state are there
    assert_eq!(
        file_names(&out),
        ["run.state", "thresholds.json"],
        "{signal}"
    );
    let text = std::fs::read_to_string(out.join("thresholds.json")).unwrap();
    let thresholds: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(thresholds["seed"], 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sigterm_stops_a_run_cleanly() {
    stopped_by("TERM", "SIGTERM", 143);
}

#[test]
fn sigint_stops_a_run_cleanly() {
    stopped_by("INT", "SIGINT", 130);
}
