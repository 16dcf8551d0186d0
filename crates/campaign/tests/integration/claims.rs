//! Claims (issue #37): two runners whose selections overlap run every sample exactly once; a
//! stale claim, or one of our own requeued Slurm task, is taken over; a live claim is left
//! alone and the status says the sample is in progress elsewhere.

use std::time::{Duration, SystemTime, UNIX_EPOCH};

use campaign::run::{Quiet, Runner};
use campaign::store::claim::{
    Attempt, CLAIM_FORMAT, Claim, Claimant, SlurmTask, Standing, claim_path,
};
use campaign::store::{self, Found, StateFound};
use campaign::{SampleId, Selection, Shard};

use crate::common::{tiny, tmp};

fn now() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs()
}

fn host() -> String {
    store::host_name().unwrap_or_default()
}

/// A claim of `host`/`pid` made `age` seconds ago.
fn claim_of(host: &str, pid: u32, age: u64, slurm: Option<SlurmTask>) -> Claim {
    Claim {
        format: CLAIM_FORMAT.into(),
        host: host.into(),
        pid,
        started_unix_s: now() - age,
        slurm,
        refreshed_unix_s: None,
    }
}

fn write_claim(dir: &std::path::Path, s: &SampleId, claim: &Claim) {
    let path = claim_path(dir, s);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, serde_json::to_string(claim).unwrap()).unwrap();
}

fn read_claim(dir: &std::path::Path, s: &SampleId) -> Option<Claim> {
    store::claim::read(&claim_path(dir, s)).unwrap()
}

/// A process id that does not exist on this host.
fn dead_pid() -> u32 {
    (4_000_000..u32::MAX)
        .find(|p| !std::path::Path::new(&format!("/proc/{p}")).exists())
        .unwrap()
}

fn task(job: &str, task: &str) -> Option<SlurmTask> {
    Some(SlurmTask {
        job: job.into(),
        task: task.into(),
    })
}

/// Two runners with separate store handles, on threads at once, with overlapping
/// selections (everything, and shard 0 of 2 with the largest size first): every sample is
/// run by exactly one of them, and the results are those of a single runner.
#[test]
fn overlapping_runners_run_every_sample_once() {
    let c = tiny(3);
    let dir = tmp("overlap");
    let all = c.samples();
    let half = Selection {
        shard: Shard { index: 0, count: 2 },
        ..Selection::default()
    }
    .select(&c)
    .unwrap();
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(|| {
            let r = Runner::new(&c, &dir, "a");
            let todo = r.plan(&all).todo;
            r.run(&todo, 2, &mut Quiet)
        });
        let b = scope.spawn(|| {
            let r = Runner::new(&c, &dir, "b");
            let mut todo = r.plan(&half).todo;
            todo.reverse();
            r.run(&todo, 1, &mut Quiet)
        });
        (a.join().unwrap(), b.join().unwrap())
    });
    assert!(a.failures.is_empty() && b.failures.is_empty());
    // every sample finished once: the finished counts add up to the list, and each sample
    // B did not run was left to A (claimed, or finished meanwhile)
    assert_eq!(a.finished + b.finished, all.len(), "a {a:?}, b {b:?}");
    assert_eq!(b.finished + b.elsewhere.len(), half.len());
    assert_eq!(a.finished + a.elsewhere.len(), all.len());
    let reference = tmp("overlap-reference");
    let single = Runner::new(&c, &reference, "a");
    assert_eq!(single.run(&all, 2, &mut Quiet).finished, all.len());
    let found = store::survey(&dir, &all, &c.hash(), &c.compat, &Claimant::this_process());
    let again = store::survey(
        &reference,
        &all,
        &c.hash(),
        &c.compat,
        &Claimant::this_process(),
    );
    let mut versions = std::collections::BTreeSet::new();
    for ((s, f), (_, g)) in found.iter().zip(&again) {
        match (f, g) {
            (Found::Done(f), Found::Done(g)) => {
                assert_eq!(f.summary, g.summary, "{s:?}");
                versions.insert(f.provenance.version.clone());
            }
            other => panic!("{s:?}: {other:?}"),
        }
        assert!(read_claim(&dir, s).is_none(), "claim left for {s:?}");
    }
    assert!(versions.contains("a"));
}

/// A claim of a process gone from this host is stale: the next claimant takes it over, and
/// a runner runs the sample.
#[test]
fn a_stale_claim_is_taken_over() {
    let c = tiny(1);
    let dir = tmp("stale");
    let s = c.samples()[0];
    let me = Claimant::this_process();
    let dead = claim_of(&host(), dead_pid(), 5, None);
    assert_eq!(me.judge(&dead, now()), Standing::Stale);
    write_claim(&dir, &s, &dead);
    match me.claim(&dir, &s).unwrap() {
        Attempt::Claimed(guard) => {
            let held = read_claim(&dir, &s).unwrap();
            assert_eq!(held.pid, std::process::id());
            guard.release().unwrap();
        }
        Attempt::Busy(c) => panic!("stale claim kept: {c:?}"),
    }
    assert!(read_claim(&dir, &s).is_none());
    // an old claim of another host is stale too, by age; a young one is live
    let old = claim_of("elsewhere", 1, 25 * 3600, None);
    assert_eq!(me.judge(&old, now()), Standing::Stale);
    let young = claim_of("elsewhere", 1, 1800, None);
    assert_eq!(me.judge(&young, now()), Standing::Live);
    let strict = Claimant {
        max_age: Duration::from_secs(600),
        ..me.clone()
    };
    assert_eq!(strict.judge(&young, now()), Standing::Stale);
    // the runner takes over the dead claim and runs the sample
    write_claim(&dir, &s, &dead);
    let outcome = Runner::new(&c, &dir, "t").run(&[s], 1, &mut Quiet);
    assert_eq!((outcome.finished, outcome.elsewhere.len()), (1, 0));
    assert!(read_claim(&dir, &s).is_none());
}

/// A claim is judged by its last refresh: an old claim refreshed lately is live on another
/// host; a holder's refresh keeps its own claim (and leaves one that another process took
/// over as it is).
#[test]
fn a_refreshed_claim_stays_live() {
    let c = tiny(1);
    let dir = tmp("refresh");
    let s = c.samples()[0];
    let me = Claimant::this_process();
    let mut old = claim_of("elsewhere", 1, 3 * 3600, None);
    assert_eq!(me.judge(&old, now()), Standing::Stale);
    old.refreshed_unix_s = Some(now() - 300);
    assert_eq!(me.judge(&old, now()), Standing::Live);
    let Attempt::Claimed(mut guard) = me.claim(&dir, &s).unwrap() else {
        panic!("a free sample was not claimed");
    };
    let before = read_claim(&dir, &s).unwrap();
    assert_eq!(before.refreshed_unix_s, None);
    guard.refresh().unwrap();
    let after = read_claim(&dir, &s).unwrap();
    assert!(
        after
            .refreshed_unix_s
            .is_some_and(|r| r >= before.started_unix_s)
    );
    assert_eq!(
        (after.pid, after.started_unix_s),
        (before.pid, before.started_unix_s)
    );
    // taken over meanwhile: the refresh leaves the other claim, the release too
    let other = claim_of("elsewhere", 7, 0, None);
    write_claim(&dir, &s, &other);
    guard.refresh().unwrap();
    assert_eq!(read_claim(&dir, &s), Some(other.clone()));
    guard.release().unwrap();
    assert_eq!(read_claim(&dir, &s), Some(other));
}

/// A requeued Slurm array task is a new process of the same array job and task, maybe on
/// another host: its old claim is ours and taken over. Another task's claim is live.
#[test]
fn a_requeued_shard_takes_over_its_claim() {
    let c = tiny(1);
    let dir = tmp("requeue");
    let s = c.samples()[1];
    // the old claim: another node, a process id that may well exist there, claimed just now
    let old = claim_of("node-17", 1, 0, task("4242", "3"));
    write_claim(&dir, &s, &old);
    let mut requeued = Claimant::this_process();
    requeued.claim.slurm = task("4242", "3");
    assert_eq!(requeued.judge(&old, now()), Standing::Ours);
    let mut other_task = requeued.clone();
    other_task.claim.slurm = task("4242", "4");
    assert_eq!(other_task.judge(&old, now()), Standing::Live);
    assert!(matches!(
        other_task.claim(&dir, &s).unwrap(),
        Attempt::Busy(c) if c == old
    ));
    match requeued.claim(&dir, &s).unwrap() {
        Attempt::Claimed(guard) => {
            let held = read_claim(&dir, &s).unwrap();
            assert_eq!(held.pid, std::process::id());
            assert_eq!(held.slurm, task("4242", "3"));
            drop(guard);
        }
        Attempt::Busy(c) => panic!("own claim kept: {c:?}"),
    }
    assert!(
        read_claim(&dir, &s).is_none(),
        "dropping the guard removes it"
    );

    // A claim of the same task made on this host by another process that exists is a
    // second process of the task beside this one: live, not ours. Once that process is
    // gone, the claim is ours again.
    let mut beside = std::process::Command::new("sleep")
        .arg("30")
        .spawn()
        .unwrap();
    let host = requeued.claim.host.clone();
    let twin = claim_of(&host, beside.id(), 0, task("4242", "3"));
    assert_eq!(requeued.judge(&twin, now()), Standing::Live);
    beside.kill().unwrap();
    beside.wait().unwrap();
    assert_eq!(requeued.judge(&twin, now()), Standing::Ours);
}

/// A live claim (a process of this host that exists, here this one) is left alone: the run
/// skips the sample and says so, the status counts it as running in another process, and the
/// claim file is untouched.
#[test]
fn a_live_claim_is_skipped() {
    let c = tiny(1);
    let dir = tmp("live");
    let all = c.samples();
    let s = all[0];
    let live = claim_of(&host(), std::process::id(), 60, None);
    write_claim(&dir, &s, &live);
    let runner = Runner::new(&c, &dir, "t");
    let outcome = runner.run(&all, 1, &mut Quiet);
    assert_eq!(outcome.finished, all.len() - 1);
    assert_eq!(outcome.elsewhere.len(), 1);
    assert_eq!(outcome.elsewhere[0].0, s);
    assert_eq!(outcome.elsewhere[0].1.as_ref(), Some(&live));
    assert_eq!(read_claim(&dir, &s), Some(live.clone()));
    let found = store::survey(&dir, &all, &c.hash(), &c.compat, &runner.claimant);
    assert!(matches!(
        &found[0].1,
        Found::Missing { claimed: Some(claim), state: StateFound::Absent } if *claim == live
    ));
    let text = campaign::status::status(&c, &dir, &found);
    assert!(
        text.contains("1 of 2 samples done; left: 1 running in another process (claimed)\n"),
        "{text}"
    );
    // a claimed sample with a saved state counts once, as running elsewhere
    let at = store::state::Checkpoint {
        sample: s,
        breaks: 7,
        wall_time_s: 2.0,
        cpu_time_s: Some(1.0),
    };
    let mut saved = found.clone();
    saved[0].1 = Found::Missing {
        claimed: Some(live.clone()),
        state: StateFound::Resumable(at),
    };
    let text = campaign::status::status(&c, &dir, &saved);
    assert!(
        text.contains(
            "1 of 2 samples done; left: 1 running in another process (claimed, 1 with a saved state)\n"
        ),
        "{text}"
    );
    // a takeover in progress (its guard file) is left alone too, even over a stale claim
    let dead = claim_of(&host(), dead_pid(), 5, None);
    write_claim(&dir, &s, &dead);
    let mut guard = claim_path(&dir, &s).into_os_string();
    guard.push(".takeover");
    std::fs::write(&guard, b"").unwrap();
    assert!(matches!(
        runner.claimant.claim(&dir, &s).unwrap(),
        Attempt::Busy(_)
    ));
    assert_eq!(read_claim(&dir, &s), Some(dead));
}
