//! `xtask campaign` stopped by SIGTERM or SIGINT: real signals sent to a real process. Every
//! sample in progress saves its state and stops, the process names them and exits with
//! 128 + the signal, and a re-run (a requeued task) gives the sample files of a run never
//! stopped. A second signal ends the process at once.
//!
//! The pause hook holds each sample after its first save until the signal has come, so the
//! signal meets every sample in progress whatever the machine's load.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use super::common::*;

/// Three samples at L = 7 (a few hundred breaks each): on two threads, two run and one waits.
const TEXT: &str = "name = \"stop\"\ndisorders = [2.0]\nsizes = [7]\nsamples = 3\nbase_seed = 3\n\
                    [fit]\nmin_l = 7\nmax_l = 7\n";

/// Starts `xtask campaign FILE --out OUT --threads N` saving every 20 breaks and pausing each
/// sample after its first save.
fn start(file: &Path, out: &Path, threads: usize) -> Child {
    start_with(file, out, threads, &[])
}

/// [`start`] with more environment variables (test hooks).
fn start_with(file: &Path, out: &Path, threads: usize, env: &[(&str, &str)]) -> Child {
    xtask()
        .arg("campaign")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--threads", &threads.to_string()])
        .envs([
            ("XTASK_CAMPAIGN_SAVE_EVERY", "20"),
            ("XTASK_CAMPAIGN_PAUSE_AFTER_SAVES", "1"),
        ])
        .envs(env.iter().copied())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The state files under `out/D2/L7`.
fn states(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out.join("D2/L7"))
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "state"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Waits until `n` samples have saved a state (each is then paused by the hook).
fn wait_for_states(out: &Path, n: usize, child: &mut Child) {
    let start = Instant::now();
    while states(out).len() < n {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the campaign ended before it was signalled"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no {n} states in two minutes"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Sends the signals to `pid` from one shell, back to back.
fn kill(pid: u32, signals: &[&str]) {
    let script: Vec<String> = signals.iter().map(|s| format!("kill -{s} {pid}")).collect();
    let ok = Command::new("sh")
        .arg("-c")
        .arg(script.join("; "))
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill failed");
}

/// Number of events in a state file.
fn events(state: &Path) -> usize {
    let saved = campaign::store::state::decode(&std::fs::read(state).unwrap()).unwrap();
    saved.state.events.len()
}

/// A sample file's text without the lines of the provenance that hold the wall and CPU time
/// and the finishing time: everything else must be the same bytes.
fn timeless(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !(l.starts_with("\"wall_time_s\"")
                || l.starts_with("\"cpu_time_s\"")
                || l.starts_with("\"finished_unix_s\""))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The sample files of `a` and `b` are the same but for their times.
fn assert_same_samples(a: &Path, b: &Path) {
    let (fa, fb) = (sample_files(a), sample_files(b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    assert_eq!(fa.len(), 3);
    for (rel, pa) in &fa {
        assert_eq!(timeless(pa), timeless(&fb[rel]), "{rel} differs");
    }
}

fn stopped_by(signal: &str, name: &str, code: i32) -> (TempDir, PathBuf, PathBuf, Output) {
    let dir = tmp(&format!("stop-{signal}"));
    let file = write_campaign(&dir, "stop.toml", TEXT);
    let out = dir.join("stopped");
    let mut child = start(&file, &out, 2);
    wait_for_states(&out, 2, &mut child);
    kill(child.id(), &[signal]);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{signal}: {stderr}");
    assert!(
        stderr.contains(&format!(
            "stopped by {name}: saved the state of 2 sample(s) in progress (D = 2 L = 7 sample 0 \
             after 21 breaks; D = 2 L = 7 sample 1 after 21 breaks); 1 sample(s) not started; \
             run the campaign again to resume"
        )),
        "{stderr}"
    );
    // Each stopped at the break after the paused one, its state saved there; nothing else
    // left behind (no sample file, no claim, no temporary file).
    let saved = states(&out);
    assert_eq!(saved.len(), 2);
    for s in &saved {
        assert_eq!(events(s), 21, "{}", s.display());
    }
    assert!(sample_files(&out).is_empty());
    let mut left: Vec<String> = std::fs::read_dir(out.join("D2/L7"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["sample00000.state", "sample00001.state"]);
    (dir, file, out, o)
}

#[test]
fn sigterm_saves_every_sample_in_progress_and_a_rerun_resumes_them_bit_for_bit() {
    let (dir, file, out, _) = stopped_by("TERM", "SIGTERM", 143);
    // The requeued run: resumes both, runs the third.
    campaign_ok(&file, &out, &["--threads", "2"]);
    assert!(states(&out).is_empty(), "a state outlived its sample");
    let clean = dir.join("clean");
    campaign_ok(&file, &clean, &["--threads", "2"]);
    assert_same_samples(&out, &clean);
}

#[test]
fn sigint_stops_the_same_way_with_130() {
    let (dir, file, out, _) = stopped_by("INT", "SIGINT", 130);
    campaign_ok(&file, &out, &["--threads", "1"]);
    let clean = dir.join("clean");
    campaign_ok(&file, &clean, &["--threads", "1"]);
    assert_same_samples(&out, &clean);
}

#[test]
fn a_second_signal_ends_the_campaign_at_once() {
    let dir = tmp("stop-twice");
    let file = write_campaign(&dir, "stop.toml", TEXT);
    let out = dir.join("stopped");
    // Half a second after every break: once the first signal has released the paused
    // samples, each breaks one more beam before it could save and stop, so the second
    // signal, sent right after the first, comes first even on a loaded machine (with the
    // pause's 100 ms alone, a busy CI once let the first stop finish before it).
    let mut child = start_with(&file, &out, 2, &[("XTASK_CAMPAIGN_BREAK_DELAY_MS", "500")]);
    wait_for_states(&out, 2, &mut child);
    kill(child.id(), &["TERM", "INT"]);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(!stderr.contains("stopped by"), "{stderr}");
    // The states are those of the first saves: the stop's saves never happened.
    let saved = states(&out);
    assert_eq!(saved.len(), 2);
    for s in &saved {
        assert_eq!(events(s), 20, "{}", s.display());
    }
    // A re-run takes over the dead process's claims and resumes from those states.
    campaign_ok(&file, &out, &["--threads", "2"]);
    let clean = dir.join("clean");
    campaign_ok(&file, &clean, &["--threads", "2"]);
    assert_same_samples(&out, &clean);
}
