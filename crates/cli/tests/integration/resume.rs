//! `beamfrac run --resume`: a run stopped by a signal, or killed after a save of its state,
//! continues to the files of the run never stopped, byte for byte; what cannot be resumed is
//! refused with a message.

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

use super::signals::{signal_to, wait_for_a_break, wait_for_file};
use crate::{assert_clean_error, beamfrac, file_names, number_after, scratch};

/// The run of these tests: 445 breaks, about two seconds.
const RUN: [&str; 7] = ["run", "-L", "8", "-D", "2", "-s", "3"];

fn start(out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_beamfrac"))
        .args(RUN)
        .args(["-q", "--out"])
        .arg(out)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// A run of [`RUN`] stopped by SIGTERM after its first break, with its state saved.
fn stopped_run(out: &Path) -> Output {
    let mut child = start(out, &[]);
    wait_for_a_break(out, &mut child);
    signal_to(&child, "TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(out.join("run.state").exists());
    o
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn resume(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--out", out.to_str().unwrap(), "--resume"];
    args.extend_from_slice(extra);
    beamfrac(&args)
}

/// The files of the uninterrupted run, made once per test binary.
fn uninterrupted() -> &'static (Vec<u8>, Vec<u8>) {
    static FILES: std::sync::OnceLock<(Vec<u8>, Vec<u8>)> = std::sync::OnceLock::new();
    FILES.get_or_init(|| {
        let dir = scratch("resume-reference");
        let out = dir.join("run");
        let mut args = RUN.to_vec();
        args.extend(["-q", "--out", out.to_str().unwrap()]);
        let o = beamfrac(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let files = read_results(&out);
        std::fs::remove_dir_all(&dir).unwrap();
        files
    })
}

fn read_results(out: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(out.join("events.jsonl")).unwrap(),
        std::fs::read(out.join("summary.json")).unwrap(),
    )
}

/// The directory after a successful resume: the uninterrupted run's files, no state, no
/// temporary file.
fn assert_finished_as_never_stopped(out: &Path) {
    let (events, summary) = read_results(out);
    let (want_events, want_summary) = uninterrupted();
    assert!(
        events == *want_events,
        "events.jsonl differs from the uninterrupted run's"
    );
    assert!(
        summary == *want_summary,
        "summary.json differs from the uninterrupted run's"
    );
    assert_eq!(
        file_names(out),
        ["events.jsonl", "summary.json", "thresholds.json"]
    );
}

#[test]
fn a_run_stopped_by_a_signal_resumes_to_the_run_never_stopped() {
    let dir = scratch("resume-signal");
    let out = dir.join("run");
    stopped_run(&out);
    // another thread count: the results do not depend on it
    let o = resume(&out, &["--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stderr(&o);
    assert!(
        text.contains("resuming from ") && text.contains(" breaks done"),
        "{text}"
    );
    assert_finished_as_never_stopped(&out);
    // and a finished run has nothing to resume
    assert_clean_error(&resume(&out, &[]), "holds no saved run to resume");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_run_resumes_from_its_last_save() {
    let dir = scratch("resume-kill");
    let out = dir.join("run");
    // a save after every 40th break stands for the 10-minute saves of a long run
    let mut child = start(&out, &["--state-every", "40"]);
    let child_id = child.id();
    wait_for_file(&out.join("run.state"), &mut child, "a save");
    // SIGKILL: no handler runs, the temporary events file stays behind
    signal_to(&child, "KILL");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), None, "killed: {}", stderr(&o));
    // what a kill in the middle of a save leaves too: the temporary files of the state and
    // of the claim's refresh (named after the killed process); the resume removes them
    let host: String = campaign::store::host_name()
        .unwrap_or_default()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect();
    for leftover in [
        ".run.state.partial".to_string(),
        format!("..beamfrac-run.claim.{host}-{}.tmp", child_id),
        format!("..beamfrac-run.claim.{host}-{}.0.tmp", child_id),
    ] {
        std::fs::write(out.join(leftover), b"{").unwrap();
    }
    let o = resume(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // it went on from a save (a multiple of 40 breaks), not from the start
    let text = stderr(&o);
    let done = number_after(&text, ": ");
    assert!(done >= 40 && done.is_multiple_of(40), "{text}");
    assert_finished_as_never_stopped(&out);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn what_cannot_be_resumed_is_refused() {
    let dir = scratch("resume-refused");
    let out = dir.join("run");
    let o = out.to_str().unwrap();
    assert_clean_error(&resume(&dir, &[]), "holds no saved run to resume");
    stopped_run(&out);
    let state = std::fs::read(out.join("run.state")).unwrap();

    // inputs come from the directory, never from flags beside --resume
    for flag in [
        &["-L", "8"][..],
        &["--criterion", "hhr"],
        &["--seed", "3"],
        &["--force"],
    ] {
        let o = resume(&out, flag);
        assert_eq!(o.status.code(), Some(2), "{flag:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    }
    // a new run does not overwrite the state by accident
    let mut fresh = RUN.to_vec();
    fresh.extend(["-q", "--out", o]);
    assert_clean_error(&beamfrac(&fresh), "holds the saved state of a stopped run");

    // a flipped bit in the state, and a state cut short
    let mut damaged = state.clone();
    let last = damaged.len() - 10;
    damaged[last] ^= 1;
    std::fs::write(out.join("run.state"), &damaged).unwrap();
    assert_clean_error(&resume(&out, &[]), "the state is damaged");
    std::fs::write(out.join("run.state"), &state[..state.len() / 2]).unwrap();
    assert_clean_error(&resume(&out, &[]), "cut short");

    // thresholds of another run beside the state
    std::fs::write(out.join("run.state"), &state).unwrap();
    let thresholds = std::fs::read(out.join("thresholds.json")).unwrap();
    let other = dir.join("other");
    let o2 = beamfrac(&[
        "run",
        "-L",
        "8",
        "-s",
        "4",
        "-q",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    std::fs::copy(other.join("thresholds.json"), out.join("thresholds.json")).unwrap();
    assert_clean_error(
        &resume(&out, &[]),
        "is not the thresholds file of the run saved",
    );
    std::fs::write(out.join("thresholds.json"), &thresholds).unwrap();

    // a crash between the summary and the removal of the state
    std::fs::copy(other.join("summary.json"), out.join("summary.json")).unwrap();
    assert_clean_error(&resume(&out, &[]), "holds a finished run");
    std::fs::remove_file(out.join("summary.json")).unwrap();

    // the state unharmed by all of this resumes; --force instead would have started over
    let o3 = resume(&out, &["-q"]);
    assert!(o3.status.success(), "{}", stderr(&o3));
    assert_finished_as_never_stopped(&out);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn force_starts_over_and_removes_the_state() {
    let dir = scratch("resume-force");
    let out = dir.join("run");
    stopped_run(&out);
    let mut fresh = RUN.to_vec();
    fresh.extend(["-q", "--force", "--out", out.to_str().unwrap()]);
    let o = beamfrac(&fresh);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_finished_as_never_stopped(&out);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_batch_log_shows_each_save() {
    let dir = scratch("resume-log");
    let out = dir.join("run");
    let mut args = RUN.to_vec();
    args.extend(["--state-every", "100", "--out", out.to_str().unwrap()]);
    // stderr is a pipe here, as in a batch job's log: no bar, a line per save
    let o = beamfrac(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let saves: Vec<&str> = std::str::from_utf8(&o.stderr)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("saved: "))
        .collect();
    assert_eq!(saves.len(), 4, "445 breaks, a save every 100: {saves:?}");
    for (k, line) in saves.iter().enumerate() {
        let want = format!("saved: {} breaks, ", 100 * (k + 1));
        assert!(
            line.starts_with(&want) && line.ends_with(" s of wall time so far"),
            "{line}"
        );
    }
    assert_finished_as_never_stopped(&out);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn readers_of_a_stopped_run_say_how_to_resume_it() {
    let dir = scratch("resume-readers");
    let out = dir.join("run");
    stopped_run(&out);
    let o = out.to_str().unwrap();
    let png = dir.join("x.png");
    for args in [
        &["export", o][..],
        &["render", o, "--out", png.to_str().unwrap()],
    ] {
        assert_clean_error(
            &beamfrac(args),
            &format!("`beamfrac run --out {o} --resume`"),
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
