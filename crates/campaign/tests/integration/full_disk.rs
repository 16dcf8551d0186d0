//! A campaign on a filesystem that fills up (issue #38): samples that cannot be written fail
//! with a message naming the file and "No space left on device", states that cannot be saved
//! are warned about, no partial file is ever taken for a finished sample or a valid state,
//! and once space returns the campaign resumes and finishes with the results of a campaign
//! that never met a full disk.
//!
//! The full disk is a small tmpfs mounted for the test (root only). Where it cannot be
//! mounted, a file size limit stands in for it: the test binary runs the campaign again as a
//! child process under `prlimit --fsize` with SIGXFSZ ignored, so that writes past the limit
//! fail ("File too large"). Where neither works the test says so on stderr and checks nothing
//! (a skip, not a pass in disguise).

use std::path::{Path, PathBuf};

use campaign::run::{Hooks, Progress, Quiet, Runner};
use campaign::spec::SampleId;
use campaign::store::{self, FileState, SampleRecord, state};
use campaign::{Campaign, CampaignError};

use test_support::full_disk::{SmallDisk, under_file_size_limit};

use crate::common::{tiny, tmp};

/// Failures and warnings of a run, kept.
#[derive(Default)]
struct Kept {
    warnings: Vec<String>,
    failures: Vec<String>,
}

impl Progress for Kept {
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_string());
    }

    fn failed(&mut self, _: &SampleId, error: &CampaignError) {
        self.failures.push(error.chain());
    }
}

/// The physics of a record (provenance left out).
fn physics(r: &SampleRecord) -> String {
    serde_json::to_string(&(&r.campaign_hash, r.seed, &r.summary)).unwrap()
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// What `dir` holds of `c` is sound: every sample file there is finished, every state file
/// decodes, no temporary file is left; returns the finished samples' physics.
fn assert_sound(c: &Campaign, dir: &Path) -> Vec<Option<String>> {
    for f in files_under(dir) {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            !name.ends_with(".tmp"),
            "a temporary file is left: {}",
            f.display()
        );
        if name.ends_with(".state") {
            let bytes = std::fs::read(&f).unwrap();
            assert!(
                state::decode(&bytes).is_ok(),
                "a damaged state: {}",
                f.display()
            );
        }
    }
    c.samples()
        .iter()
        .map(
            |s| match store::check_sample(&store::sample_path(dir, s), s, &c.hash(), &c.compat) {
                FileState::Done(r) => Some(physics(&r)),
                FileState::Missing => None,
                FileState::Invalid(why) => panic!("{s:?}: a file that is not a result: {why}"),
            },
        )
        .collect()
}

/// Some samples failed, each with a message naming its file under `dir` and the full disk.
fn assert_full_disk_failures(kept: &Kept, dir: &Path) {
    assert!(!kept.failures.is_empty(), "the disk never filled up");
    for f in &kept.failures {
        assert!(
            f.contains("No space left on device") && f.contains(&dir.display().to_string()),
            "{f}"
        );
    }
}

#[test]
fn a_campaign_on_a_full_disk_fails_clearly_and_resumes_with_the_same_results() {
    let c = tiny(2);
    let reference_dir = tmp("full-disk-reference");
    let reference = Runner::new(&c, &reference_dir, "test");
    let outcome = reference.run(&c.samples(), 1, &mut Quiet);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
    let expected: Vec<Option<String>> = assert_sound(&c, &reference_dir);
    assert!(expected.iter().all(Option::is_some));
    // the room the results take, in whole pages
    let room: u64 = files_under(&reference_dir)
        .iter()
        .map(|f| std::fs::metadata(f).unwrap().len().div_ceil(4096) * 4096)
        .sum();

    let mount_point = tmp("full-disk");
    // Room for about half the sample files, none to spare for the states.
    let disk = match SmallDisk::mount(&mount_point, room / 2) {
        Ok(d) => d,
        Err(why) => return under_a_file_size_limit(&c, &reference_dir, &expected, &why),
    };
    let dir = mount_point.join("results");
    let mut runner = Runner::new(&c, &dir, "test");

    // no states (the interval is 10 minutes): the first samples are written, then the disk
    // is full and the others fail
    let mut kept = Kept::default();
    let outcome = runner.run(&runner.plan(&c.samples()).todo, 1, &mut kept);
    assert_eq!(outcome.failures.len(), kept.failures.len());
    let written = assert_sound(&c, &dir);
    assert!(
        written.iter().any(Option::is_some),
        "nothing fitted: {:?}",
        kept.failures
    );
    assert_full_disk_failures(&kept, &dir);

    // a state after every break: the states, larger than the samples, fill what is left
    runner.hooks = Hooks {
        save_every: Some(1),
        ..Hooks::default()
    };
    let mut kept = Kept::default();
    runner.run(&runner.plan(&c.samples()).todo, 1, &mut kept);
    assert_full_disk_failures(&kept, &dir);
    assert!(
        kept.warnings
            .iter()
            .any(|w| w.contains(".state") && w.contains("No space left on device")),
        "{:?}",
        kept.warnings
    );
    let partial = assert_sound(&c, &dir);
    for (got, want) in partial.iter().zip(&expected) {
        if got.is_some() {
            assert_eq!(got, want, "a sample written on the full disk differs");
        }
    }
    assert!(partial.iter().any(Option::is_none));

    // space returns: the campaign resumes (from the states that were saved) and finishes
    disk.resize(64 << 20);
    let mut kept = Kept::default();
    let plan = runner.plan(&c.samples());
    assert!(!plan.todo.is_empty());
    let outcome = runner.run(&plan.todo, 1, &mut kept);
    assert!(outcome.failures.is_empty(), "{:?}", kept.failures);
    assert_eq!(assert_sound(&c, &dir), expected);
    assert!(
        !files_under(&dir)
            .iter()
            .any(|f| f.extension().is_some_and(|e| e == "state"))
    );
    drop(disk);
}

/// Environment variable that makes [`campaign_child`] run: the results directory.
const CHILD_DIR: &str = "BEAMFRAC_TEST_FULL_DISK_CHILD";

/// The fallback of the full-disk test: the tiny campaign run by a child process whose files
/// may not grow past the size of a sample file, so every state and some samples fail; then
/// run again without the limit, to the results of `expected`.
fn under_a_file_size_limit(
    c: &Campaign,
    reference: &Path,
    expected: &[Option<String>],
    no_tmpfs: &str,
) {
    let dir = tmp("file-size-limit");
    let sample = std::fs::metadata(store::sample_path(reference, &c.samples()[0]))
        .map(|m| m.len())
        .unwrap_or(4096);
    let child = under_file_size_limit(sample, std::env::current_exe().unwrap())
        .args([
            "--exact",
            "full_disk::campaign_child",
            "--include-ignored",
            "--nocapture",
        ])
        .env(CHILD_DIR, &dir)
        .output()
        .expect("sh runs");
    let stdout = String::from_utf8_lossy(&child.stdout);
    if !child.status.success() || !stdout.contains("CHILD RAN") {
        eprintln!(
            "SKIPPED a_campaign_on_a_full_disk_fails_clearly_and_resumes_with_the_same_results: \
             cannot mount a small tmpfs ({no_tmpfs}) nor run under a file size limit ({})",
            String::from_utf8_lossy(&child.stderr).trim()
        );
        return;
    }
    eprintln!("no tmpfs ({no_tmpfs}): a file size limit stands in for the full disk");
    let failures: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("FAILED "))
        .collect();
    let warnings: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("WARNING "))
        .collect();
    assert!(!failures.is_empty(), "{stdout}");
    assert!(
        failures.iter().all(|f| f.contains("File too large")),
        "{stdout}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains(".state") && w.contains("File too large")),
        "{stdout}"
    );
    assert_sound(c, &dir);
    let runner = Runner::new(c, &dir, "test");
    let outcome = runner.run(&runner.plan(&c.samples()).todo, 1, &mut Quiet);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
    assert_eq!(assert_sound(c, &dir), expected);
}

/// The child process of [`under_a_file_size_limit`]: runs the tiny campaign, a state after
/// every break, into the directory named by [`CHILD_DIR`], printing failures and warnings.
/// Without that variable (a plain `cargo test -- --ignored`) it does nothing: it is not a
/// test of its own, and its parent checks what it prints.
#[test]
#[ignore = "the child process of the full-disk test's fallback"]
fn campaign_child() {
    let Some(dir) = std::env::var_os(CHILD_DIR) else {
        return;
    };
    let c = tiny(2);
    let mut runner = Runner::new(&c, Path::new(&dir), "test");
    runner.hooks = Hooks {
        save_every: Some(1),
        ..Hooks::default()
    };
    let mut kept = Kept::default();
    runner.run(&runner.plan(&c.samples()).todo, 1, &mut kept);
    println!("CHILD RAN");
    for f in &kept.failures {
        println!("FAILED {f}");
    }
    for w in &kept.warnings {
        println!("WARNING {w}");
    }
}

/// A write whose last step fails names the step and the file, and leaves nothing behind:
/// here the rename, onto a directory that is in the way.
#[test]
fn a_failed_rename_names_the_file_and_leaves_no_temporary() {
    let dir = tmp("failed-rename");
    let target = dir.join("sample00000.json");
    std::fs::create_dir_all(target.join("in-the-way")).unwrap();
    let e = store::write_atomic(&target, b"{}").unwrap_err().chain();
    assert!(
        e.starts_with(&format!("cannot rename into place {}", target.display())),
        "{e}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("sample00000.json")]);
    assert!(
        target.is_dir(),
        "the directory in the way is left as it was"
    );
}
