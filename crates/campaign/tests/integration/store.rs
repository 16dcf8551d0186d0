//! The results store: committed sample files still load as finished; a run writes what a
//! survey then finds; the runner's plan skips finished samples.

use campaign::Campaign;
use campaign::run::{Quiet, Runner};
use campaign::store::claim::Claimant;
use campaign::store::{self, Found, Manifest};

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
