//! The results store: committed sample files still load as finished; a run writes what a
//! survey then finds; the runner's plan skips finished samples.

use campaign::Campaign;
use campaign::run::{Checkpoint, Quiet, Runner};
use campaign::store::claim::Claimant;
use campaign::store::{self, Found, Manifest, StateFound};

use crate::common::{data, tiny, tmp};

/// Every committed sample file of the d4 campaign checks as finished against the campaign
/// file of today (same hash, seeds and records as when they were written).
#[test]
fn committed_samples_are_finished() {
    let d4 = Campaign::load(&data().join("campaigns/d4.toml")).unwrap();
    let dir = data().join("results/d4");
    let files = store::result_files(&dir).unwrap();
    assert!(files.len() > 100, "{} files", files.len());
    let found = store::survey(
        &dir,
        &d4.samples(),
        &d4.hash(),
        &d4.compat,
        &Claimant::this_process(),
    );
    let done = found
        .iter()
        .filter(|(_, f)| matches!(f, Found::Done(_)))
        .count();
    assert_eq!(done, files.len());
    assert!(
        !found.iter().any(|(_, f)| matches!(f, Found::Invalid(_))),
        "an invalid committed file"
    );
    // the committed manifest is the one the campaign file gives, up to the file's path
    let manifest = Manifest::read(&dir).unwrap().unwrap();
    assert_eq!(manifest.hash, d4.hash());
    assert_eq!(manifest.compat, d4.compat);
}

/// A run writes one record per sample; a second plan finds nothing left; the status text
/// counts them.
#[test]
fn a_run_is_found_finished() {
    let c = tiny(2);
    let dir = tmp("run-found");
    let runner = Runner::new(&c, &dir, "test");
    let all = c.samples();
    let plan = runner.plan(&all);
    assert_eq!(plan.todo, all);
    // largest first, and within a size in the selection's order
    let ordered = runner.plan(&all).largest_first().todo;
    let keys: Vec<(usize, usize)> = ordered.iter().map(|s| (s.l, s.index)).collect();
    assert_eq!(keys, [(4, 0), (4, 1), (3, 0), (3, 1)]);
    let outcome = runner.run(&plan.todo, 2, &mut Quiet);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
    assert_eq!(outcome.finished, all.len());
    assert!(runner.plan(&all).todo.is_empty());
    let found = store::survey(&dir, &all, &c.hash(), &c.compat, &runner.claimant);
    for (s, f) in &found {
        let Found::Done(r) = f else {
            panic!("{s:?}: {f:?}")
        };
        assert_eq!((r.seed, r.l, r.index), (s.seed, s.l, s.index));
        assert_eq!(r.campaign_hash, c.hash());
    }
    let text = campaign::status::status(&c, &dir, &found);
    assert!(text.contains("4 of 4 samples done"), "{text}");
    // no claim is left behind
    for s in &all {
        assert!(!store::claim::claim_path(&dir, s).exists());
    }
}

/// The status's CPU time left counts what a sample in progress has spent against its
/// estimate (at least zero), and its CPU time spent includes it.
#[test]
fn the_time_left_counts_what_samples_in_progress_spent() {
    let c = tiny(3);
    let dir = tmp("left-partial");
    let runner = Runner::new(&c, &dir, "test");
    let at_4: Vec<_> = c.samples().into_iter().filter(|s| s.l == 4).collect();
    let outcome = runner.run(&at_4[..1], 1, &mut Quiet);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
    let mut found = store::survey(&dir, &at_4, &c.hash(), &c.compat, &runner.claimant);
    // the finished sample costs 1000 s; sample 1 has spent 400 s, sample 2 nothing
    let Found::Done(r) = &mut found[0].1 else {
        panic!("{:?}", found[0].1)
    };
    r.provenance.cpu_time_s = Some(1000.0);
    let in_progress = |spent: f64| Found::Missing {
        state: StateFound::Resumable(Checkpoint {
            sample: at_4[1],
            breaks: 7,
            wall_time_s: 2.0 * spent,
            cpu_time_s: Some(spent),
        }),
        claimed: None,
    };
    found[1].1 = in_progress(400.0);
    let text = campaign::status::status(&c, &dir, &found);
    // left: 600 s of sample 1 and 1000 s of sample 2; spent: 1000 s + 400 s
    assert!(
        text.contains("CPU time left: 27 min on one thread"),
        "{text}"
    );
    assert!(text.contains(" 23 min "), "{text}");
    assert!(
        text.contains("1 of 3 samples done; left: 1 stopped with a saved state, 1 to start\n"),
        "{text}"
    );
    assert!(
        text.contains("\n  D = 2 L = 4 sample 1 after 7 breaks (7 min CPU so far)\n"),
        "{text}"
    );
    assert!(!text.contains('*'), "{text}");
    // a state saved before CPU times were recorded counts its wall time, marked as such in
    // the time spent (1000 s + 800 s) but not in the finished samples' mean
    let Found::Missing {
        state: StateFound::Resumable(at),
        ..
    } = &mut found[1].1
    else {
        unreachable!()
    };
    at.cpu_time_s = None;
    let text = campaign::status::status(&c, &dir, &found);
    assert!(text.contains(" 30 min* "), "{text}");
    assert!(text.contains(" 1000 s "), "{text}");
    assert!(text.contains("\n* includes wall times"), "{text}");
    // a sample that has spent more than the estimate has nothing left of it, not less
    found[1].1 = in_progress(5000.0);
    let text = campaign::status::status(&c, &dir, &found);
    assert!(
        text.contains("CPU time left: 17 min on one thread"),
        "{text}"
    );
}

/// Issue #38: a campaign file with `samples = 0` is refused when loaded, naming the rule and
/// the file.
#[test]
fn zero_samples_are_refused_in_a_file() {
    let dir = tmp("zero-samples");
    let file = dir.join("zero.toml");
    std::fs::write(
        &file,
        "name = \"z\"\ndisorders = [2.0]\nsizes = [4]\nsamples = 0\nbase_seed = 1\n\
         fit = { min_l = 4, max_l = 4 }\n",
    )
    .unwrap();
    let err = Campaign::load(&file).unwrap_err();
    assert!(err.to_string().contains("zero.toml"), "{err}");
    let cause = std::error::Error::source(&err).expect("the rule is the source");
    assert!(
        cause.to_string().starts_with("samples must be at least 1"),
        "{cause}"
    );
}

/// The name a temporary file of this host carries (as `store::write_atomic` writes it).
fn this_host() -> String {
    store::host_name()
        .unwrap_or_default()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect()
}

/// Leftovers of interrupted writes are removed when their writer is gone (this host, process
/// ended) or, when it cannot be asked (another host), once they are old; a write that may be
/// in progress (a live process of this host, a fresh file of another host) is left alone,
/// so that a process starting beside another never pulls a file from under it.
#[test]
fn only_the_leftovers_of_writers_that_are_gone_are_removed() {
    let dir = tmp("leftovers");
    let host = this_host();
    let mut ended = std::process::Command::new("true").spawn().unwrap();
    let gone = ended.id();
    ended.wait().unwrap();
    let mut sleeper = std::process::Command::new("sleep")
        .arg("30")
        .spawn()
        .unwrap();
    let name = "sample00000.json";
    let file = |writer: &str| dir.join(format!(".{name}.{writer}.tmp"));
    let dead = file(&format!("{host}-{gone}"));
    let dead_claim = dir.join(format!(".sample00000.claim.{host}-{gone}.3.tmp"));
    let live = file(&format!("{host}-{}", sleeper.id()));
    let ours = file(&format!("{host}-{}", std::process::id()));
    let elsewhere = file("another-host-7");
    let unnamed = file("4242");
    let other_sample = dir.join(format!(".sample00001.json.{host}-{gone}.tmp"));
    for f in [
        &dead,
        &dead_claim,
        &live,
        &ours,
        &elsewhere,
        &unnamed,
        &other_sample,
    ] {
        std::fs::write(f, b"{\"partial\": ").unwrap();
    }
    assert_eq!(store::remove_leftovers(&dir, name), 1);
    assert!(!dead.exists());
    assert_eq!(store::remove_leftovers(&dir, "sample00000.claim"), 1);
    assert!(!dead_claim.exists());
    for kept in [&live, &ours, &elsewhere, &unnamed, &other_sample] {
        assert!(kept.exists(), "{}", kept.display());
    }
    // a file older than the limit is a crash's, whoever wrote it
    let old =
        std::time::SystemTime::now() - store::LEFTOVER_AGE - std::time::Duration::from_secs(60);
    for f in [&elsewhere, &unnamed] {
        std::fs::File::options()
            .write(true)
            .open(f)
            .unwrap()
            .set_modified(old)
            .unwrap();
    }
    assert_eq!(store::remove_leftovers(&dir, name), 2);
    assert!(!elsewhere.exists() && !unnamed.exists());
    // the live process's write is taken once the process has ended
    sleeper.kill().unwrap();
    sleeper.wait().unwrap();
    assert_eq!(store::remove_leftovers(&dir, name), 1);
    assert!(!live.exists() && ours.exists() && other_sample.exists());
    // the manifest's write takes away what a killed writer of the manifest left
    let manifest = dir.join(format!(".campaign.json.{host}-{gone}.tmp"));
    std::fs::write(&manifest, b"{").unwrap();
    Manifest::of(&tiny(1), std::path::Path::new("tiny.toml"))
        .write(&dir)
        .unwrap();
    assert!(!manifest.exists() && dir.join("campaign.json").is_file());
}
