//! `beamfrac run --out` on a filesystem that fills up (issue #38): the run fails with a
//! message naming the file it could not write and "No space left on device", leaves no
//! partial file and no `summary.json` (so nothing takes it for a finished run), and with
//! space back the same command gives the files of a run that never met a full disk.
//!
//! The full disk is a small tmpfs mounted for the test (root only); where that fails, a file
//! size limit (`prlimit --fsize`, SIGXFSZ ignored so that writes fail with "File too
//! large") stands in for it; where neither works the test says so on stderr and checks
//! nothing.

use std::path::Path;
use std::process::Output;

use test_support::full_disk::{SmallDisk, under_file_size_limit};

use crate::{beamfrac, scratch};

/// `beamfrac` with `args` under a file size limit of `bytes` (SIGXFSZ ignored).
fn beamfrac_limited(bytes: u64, args: &[&str]) -> Output {
    under_file_size_limit(bytes, env!("CARGO_BIN_EXE_beamfrac"))
        .args(args)
        .output()
        .expect("sh runs")
}

const ARGS: [&str; 8] = ["run", "-L", "6", "-s", "3", "--solver", "direct", "-q"];

/// The run's files in `dir`, and the names of the other files there.
fn contents(dir: &Path) -> (Vec<(String, Vec<u8>)>, Vec<String>) {
    let mut files = Vec::new();
    let mut others = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if ["summary.json", "events.jsonl", "thresholds.json"].contains(&name.as_str()) {
            files.push((name, std::fs::read(e.path()).unwrap()));
        } else {
            others.push(name);
        }
    }
    files.sort();
    (files, others)
}

/// The failure of a run that met a full disk: a clean one-message error naming `file` and
/// `reason`, no summary, no partial file.
fn assert_failed_cleanly(o: &Output, out: &Path, file: &str, reason: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.starts_with("error"), "{stderr}");
    assert!(
        stderr.contains(file) && stderr.contains(reason),
        "{file}, {reason}: {stderr}"
    );
    let (files, others) = contents(out);
    assert!(others.is_empty(), "left behind: {others:?}");
    assert!(
        !files.iter().any(|(n, _)| n == "summary.json"),
        "a summary.json on the full disk"
    );
}

#[test]
fn a_run_on_a_full_disk_fails_clearly_and_reruns_to_the_same_files() {
    let dir = scratch("full-disk");
    let reference = dir.join("reference");
    let mut args = ARGS.to_vec();
    args.extend(["--out", reference.to_str().unwrap()]);
    let o = beamfrac(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (expected, _) = contents(&reference);
    let size = |name: &str| expected.iter().find(|(n, _)| n == name).unwrap().1.len() as u64;
    let pages = |bytes: u64| bytes.div_ceil(4096) * 4096;
    let (thresholds, events) = (size("thresholds.json"), size("events.jsonl"));
    assert!(thresholds > 8192 && events > 8192, "{thresholds}, {events}");

    let mount_point = dir.join("disk");
    match SmallDisk::mount(&mount_point, 4096) {
        Ok(disk) => {
            let out = mount_point.join("out");
            let mut args = ARGS.to_vec();
            args.extend(["--out", out.to_str().unwrap()]);
            // room for nothing, for thresholds.json only, for both but the summary; besides
            // the directory's claim, one page while the run writes (`dir_claim`)
            let claim = 4096;
            for (room, file) in [
                (claim + pages(thresholds) - 4096, "thresholds.json"),
                (
                    claim + pages(thresholds) + pages(events) / 2,
                    "events.jsonl",
                ),
                (claim + pages(thresholds) + pages(events), "summary.json"),
            ] {
                disk.resize(room);
                let o = beamfrac(&[&args[..], &["--force"]].concat());
                assert_failed_cleanly(&o, &out, file, "No space left on device");
            }
            // space back: the same command gives the reference's files
            disk.resize(64 << 20);
            let o = beamfrac(&[&args[..], &["--force"]].concat());
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert_eq!(contents(&out), (expected, vec![]));
        }
        Err(why) => {
            let probe = beamfrac_limited(1 << 20, &["--version"]);
            if !probe.status.success() {
                eprintln!(
                    "SKIPPED a_run_on_a_full_disk_fails_clearly_and_reruns_to_the_same_files: \
                     cannot mount a tmpfs ({why}) nor limit the file size (prlimit: {})",
                    String::from_utf8_lossy(&probe.stderr).trim()
                );
                return;
            }
            eprintln!("no tmpfs ({why}): a file size limit stands in for the full disk");
            let out = dir.join("limited");
            let mut args = ARGS.to_vec();
            args.extend(["--out", out.to_str().unwrap()]);
            let o = beamfrac_limited(thresholds - 1, &args);
            assert_failed_cleanly(&o, &out, "thresholds.json", "File too large");
            let o = beamfrac(&[&args[..], &["--force"]].concat());
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert_eq!(contents(&out), (expected, vec![]));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
