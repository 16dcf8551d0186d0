//! One process at a time in an output directory: a run, a save or an export into a
//! directory that a live process claims is refused, naming the holder, and writes nothing; a
//! claim whose process is gone is taken over; no claim is left after a run or an export.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{SystemTime, UNIX_EPOCH};

use beamfrac_cli::dir_claim::CLAIM_FILE;
use campaign::store::claim::{CLAIM_FORMAT, Claim};

use super::signals::wait_for_file;
use crate::{beamfrac, file_names, scratch};

const RUN: [&str; 8] = ["run", "-L", "8", "-D", "2", "-s", "3", "-q"];

/// An export writes into the run's directory (or `--out`) under the same claim: refused
/// while a live process holds it, and it leaves no claim behind.
#[test]
fn an_export_claims_the_directory_it_writes() {
    let dir = scratch("claim-export");
    let out = dir.join("run");
    assert!(run_into(&out, &[]).status.success());
    let before = file_names(&out);
    let mut holder = sleeper();
    claim_by(&out, holder.id());
    let o = beamfrac(&["export", out.to_str().unwrap(), "-q"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("is in use by another beamfrac process"),
        "{stderr}"
    );
    holder.kill().unwrap();
    holder.wait().unwrap();
    // the holder is gone: its claim is taken over, the export writes, no claim is left
    let o = beamfrac(&["export", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let after = file_names(&out);
    assert!(!after.iter().any(|f| f == CLAIM_FILE), "{after:?}");
    assert_eq!(after.len(), before.len() + 2, "{before:?} -> {after:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A claim of `dir` by process `pid` of this host, as a run writes it.
fn claim_by(dir: &Path, pid: u32) {
    let claim = Claim {
        format: CLAIM_FORMAT.into(),
        host: campaign::store::host_name().unwrap_or_default(),
        pid,
        started_unix_s: SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap()
            .as_secs(),
        slurm: None,
        refreshed_unix_s: None,
    };
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(CLAIM_FILE), serde_json::to_vec(&claim).unwrap()).unwrap();
}

fn run_into(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = RUN.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend_from_slice(extra);
    beamfrac(&args)
}

fn sleeper() -> Child {
    Command::new("sleep")
        .arg("60")
        .stdin(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn a_directory_claimed_by_a_live_process_is_refused() {
    let dir = scratch("claim-live");
    let out = dir.join("run");
    let mut holder = sleeper();
    claim_by(&out, holder.id());
    for extra in [&[][..], &["--force"]] {
        let o = run_into(&out, extra);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("is in use by another beamfrac process")
                && stderr.contains(&format!("pid {}", holder.id())),
            "{stderr}"
        );
    }
    assert_eq!(file_names(&out), [CLAIM_FILE], "nothing written");
    // the library's write (Python's `save`) is refused the same way
    let e = beamfrac_cli::output::write_run(&out, &thresholds(), &[], b"{}", true).unwrap_err();
    assert!(format!("{e:#}").contains("is in use"), "{e:#}");
    holder.kill().unwrap();
    holder.wait().unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

fn thresholds() -> fracture::ThresholdSet {
    fracture::ThresholdSet::generate(&lattice::Lattice::new(3).unwrap(), 2.0, 1).unwrap()
}

#[test]
fn the_claim_of_a_process_that_is_gone_is_taken_over() {
    let dir = scratch("claim-stale");
    let out = dir.join("run");
    let mut gone = Command::new("true").spawn().unwrap();
    gone.wait().unwrap();
    claim_by(&out, gone.id());
    let o = run_into(&out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        file_names(&out),
        ["events.jsonl", "summary.json", "thresholds.json"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_run_into_a_running_ones_directory_is_refused() {
    let dir = scratch("claim-two");
    let out = dir.join("run");
    let mut first = Command::new(env!("CARGO_BIN_EXE_beamfrac"))
        .args(RUN)
        .arg("--out")
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_file(&out.join(".events.jsonl.partial"), &mut first, "a break");
    let second = run_into(&out, &["--force"]);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(&format!("pid {}", first.id())), "{stderr}");
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // the first run's files are whole: the same as a run alone
    let alone = dir.join("alone");
    assert!(run_into(&alone, &[]).status.success());
    for f in ["events.jsonl", "summary.json", "thresholds.json"] {
        assert!(
            std::fs::read(out.join(f)).unwrap() == std::fs::read(alone.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(
        file_names(&out),
        ["events.jsonl", "summary.json", "thresholds.json"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_output_path_that_is_a_file_is_refused_before_any_claim() {
    let dir = scratch("claim-file");
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    let o = run_into(&file, &[]);
    crate::assert_clean_error(&o, "exists and is not a directory");
    assert_eq!(file_names(&dir), ["file"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
