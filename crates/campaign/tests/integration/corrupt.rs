//! Damaged files (issue #38): every reader of the results store (saved states, sample
//! records, the manifest, claims) and the campaign file, fed truncations, flipped bits and
//! values of the wrong type, answers with an error (or, for a claim, a stale claim of
//! nobody), never a panic; a damaged saved state is never resumed from.

use std::path::Path;

use campaign::run::{Checkpoint, Progress, Quiet, Runner};
use campaign::spec::SampleId;
use campaign::store::state::{self, LEGACY_STATE_FORMAT, STATE_FORMAT, SavedState};
use campaign::store::{self, FileState, Found, Manifest, SampleRecord, StateFound, claim};
use campaign::{Campaign, CampaignError};
use fracture::{
    BreakEvent, Control, Observer, Progress as BreakProgress, RunSettings, ThresholdSet,
};
use lattice::Lattice;
use proptest::prelude::*;
use test_support::damage::{config, cut_at, flip_bit, replace_field, wrong_value};

use crate::common::{tiny, tmp};

/// Stops a run after `after` breaks and keeps the state it hands out there.
struct StopAfter {
    after: usize,
    state: Option<fracture::RunState>,
}

impl Observer for StopAfter {
    fn on_break(&mut self, _: &BreakEvent, p: &BreakProgress) -> Control {
        if p.broken >= self.after {
            Control::Stop
        } else {
            Control::Continue
        }
    }

    fn wants_state(&mut self, p: &BreakProgress) -> bool {
        p.broken + 1 == self.after
    }

    fn on_state(&mut self, events: &[BreakEvent], displacement: &[f64]) {
        self.state = Some(fracture::RunState {
            events: events.to_vec(),
            displacement: displacement.to_vec(),
        });
    }
}

/// The state of sample `s` of campaign `c` after `after - 1` breaks, as the runner saves it.
fn saved_state(c: &Campaign, s: &SampleId, after: usize) -> SavedState {
    let compat = &c.compat;
    let lattice = Lattice::with_sides(s.l, compat.sides).unwrap();
    let thresholds = ThresholdSet::generate(&lattice, s.d, s.seed).unwrap();
    let settings = RunSettings {
        params: compat.params,
        solver: compat.solver,
        notch: compat.notch,
        sides: compat.sides,
    };
    let simulation = compat
        .criterion_kind()
        .unwrap()
        .simulation(&thresholds, settings)
        .unwrap();
    let mut observer = StopAfter { after, state: None };
    simulation.run(&mut observer).unwrap();
    let state = observer.state.expect("a state was handed out");
    assert_eq!(state.events.len(), after - 1);
    SavedState {
        format: STATE_FORMAT.into(),
        campaign_hash: c.hash(),
        d: s.d,
        l: s.l,
        index: s.index,
        seed: s.seed,
        wall_time_s: 1.5,
        cpu_time_s: Some(1.25),
        solver_iterations: 77,
        solver_recoveries: 0,
        state,
    }
}

/// Sample 0 at L = 4 of the tiny campaign, and its state after 4 breaks in file form.
fn state_fixture() -> (Campaign, SampleId, SavedState, Vec<u8>) {
    let c = tiny(1);
    let s = *c.samples().iter().find(|s| s.l == 4).unwrap();
    let saved = saved_state(&c, &s, 5);
    let bytes = state::encode(&saved).unwrap();
    (c, s, saved, bytes)
}

/// The saved state's file round-trips, starts with its header, and the legacy format (JSON
/// alone, written before the checksum) still loads; foreign or unknown formats do not.
#[test]
fn states_carry_a_checksum_and_old_states_still_load() {
    let (c, s, saved, bytes) = state_fixture();
    let header = String::from_utf8_lossy(&bytes[..bytes.iter().position(|&b| b == b'\n').unwrap()])
        .to_string();
    assert!(
        header.starts_with("beamfrac-sample-state/2 sha256="),
        "{header}"
    );
    assert_eq!(state::decode(&bytes).unwrap(), saved);

    let dir = tmp("state-formats");
    let path = dir.join("s.state");
    state::save(&path, &saved).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    assert_eq!(
        state::load(&path, &s, &c.hash()).unwrap(),
        Some(saved.clone())
    );
    // another campaign's hash: refused, naming the file
    let e = state::load(&path, &s, "0123").unwrap_err().to_string();
    assert!(
        e.contains("s.state") && e.contains("another campaign"),
        "{e}"
    );

    // a state of the format before checksums: plain JSON, loaded as it is
    let legacy = SavedState {
        format: LEGACY_STATE_FORMAT.into(),
        ..saved.clone()
    };
    std::fs::write(&path, serde_json::to_vec(&legacy).unwrap()).unwrap();
    assert_eq!(
        state::load(&path, &s, &c.hash()).unwrap(),
        Some(legacy.clone())
    );
    // … but plain JSON claiming the new format has lost its header: refused
    std::fs::write(&path, serde_json::to_vec(&saved).unwrap()).unwrap();
    let e = state::load(&path, &s, &c.hash()).unwrap_err().chain();
    assert!(e.contains("without a checksum header"), "{e}");
    // a header of a future format is refused by name
    let mut future = bytes.clone();
    future[STATE_FORMAT.len() - 1] = b'9';
    let e = state::decode(&future).unwrap_err().to_string();
    assert!(e.contains("beamfrac-sample-state/9"), "{e}");
    // an empty file
    assert!(state::decode(b"").is_err());
}

proptest! {
    #![proptest_config(config(64))]

    /// A state cut short anywhere is refused.
    #[test]
    fn truncated_states_are_refused(cut in 0.0..1.0f64) {
        let (_, _, _, bytes) = fixture();
        prop_assert!(state::decode(&bytes[..cut_at(bytes.len(), cut)]).is_err());
    }

    /// A flipped bit anywhere, header or JSON, is refused (or, were it to leave the meaning
    /// unchanged, gives back the very same state: never another one).
    #[test]
    fn flipped_bits_never_load_another_state(at in 0.0..1.0f64, bit in 0..8u8) {
        let (_, _, saved, mut bytes) = fixture();
        flip_bit(&mut bytes, at, bit);
        match state::decode(&bytes) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(loaded) => prop_assert_eq!(loaded, saved),
        }
    }

    /// Bytes added after the JSON are refused.
    #[test]
    fn appended_bytes_are_refused(extra in proptest::collection::vec(any::<u8>(), 1..16)) {
        let (_, _, _, mut bytes) = fixture();
        bytes.extend_from_slice(&extra);
        let e = state::decode(&bytes).unwrap_err().to_string();
        prop_assert!(e.contains("bytes added"), "{}", e);
    }

    /// A field of the wrong type, under a header whose checksum is right, is refused when
    /// the state is loaded for its sample.
    #[test]
    fn states_with_wrong_types_are_refused(k in 0..64usize, by in wrong_value()) {
        let (c, s, saved, _) = fixture();
        let mut value = serde_json::to_value(&saved).unwrap();
        let (path, _) = replace_field(&mut value, k, by);
        let body = serde_json::to_vec(&value).unwrap();
        let mut bytes = format!(
            "{STATE_FORMAT} sha256={} bytes={}\n",
            campaign::spec::hex(&sha256(&body)),
            body.len()
        )
        .into_bytes();
        bytes.extend_from_slice(&body);
        let dir = tmp(&format!("state-types-{k}"));
        let file = dir.join("x.state");
        std::fs::write(&file, &bytes).unwrap();
        prop_assert!(state::load(&file, &s, &c.hash()).is_err(), "{} accepted", path);
    }
}

fn sha256(bytes: &[u8]) -> Vec<u8> {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).to_vec()
}

/// [`state_fixture`], computed once for all the cases.
fn fixture() -> (Campaign, SampleId, SavedState, Vec<u8>) {
    static ONCE: std::sync::OnceLock<(SampleId, SavedState, Vec<u8>)> = std::sync::OnceLock::new();
    let (s, saved, bytes) = ONCE.get_or_init(|| {
        let (_, s, saved, bytes) = state_fixture();
        (s, saved, bytes)
    });
    (tiny(1), *s, saved.clone(), bytes.clone())
}

/// Warnings of a run, kept.
#[derive(Default)]
struct Warnings(Vec<String>);

impl Progress for Warnings {
    fn warning(&mut self, message: &str) {
        self.0.push(message.to_string());
    }
}

/// The physics of a record (provenance left out: wall times differ between runs).
fn physics(r: &SampleRecord) -> String {
    serde_json::to_string(&(&r.campaign_hash, r.seed, &r.summary)).unwrap()
}

/// A run of every sample of `c` in `dir`; the records by sample, in order.
fn run_all(c: &Campaign, dir: &Path, progress: &mut dyn Progress) -> Vec<String> {
    let runner = Runner::new(c, dir, "test");
    let plan = runner.plan(&c.samples());
    let outcome = runner.run(&plan.todo, 1, progress);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
    records(c, dir)
}

fn records(c: &Campaign, dir: &Path) -> Vec<String> {
    c.samples()
        .iter()
        .map(
            |s| match store::check_sample(&store::sample_path(dir, s), s, &c.hash(), &c.compat) {
                FileState::Done(r) => physics(&r),
                other => panic!("{s:?}: {other:?}"),
            },
        )
        .collect()
}

/// A damaged state file in a results directory: the runner warns, naming the file and the
/// damage, runs the sample from the start and gets the result of a run never stopped; an
/// intact state is resumed with the same result (its earlier iterations added).
#[test]
fn a_damaged_state_is_not_resumed_and_the_sample_starts_over() {
    let c = tiny(1);
    let reference = run_all(&c, &tmp("damaged-state-reference"), &mut Quiet);
    let s = *c.samples().iter().find(|s| s.l == 4).unwrap();
    let saved = saved_state(&c, &s, 5);
    let mut bytes = state::encode(&saved).unwrap();

    // intact: resumed (the provenance holds the iterations of the saved part)
    let dir = tmp("intact-state");
    let path = state::state_path(&dir, &s);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, &bytes).unwrap();
    let mut warnings = Warnings::default();
    assert_eq!(run_all(&c, &dir, &mut warnings), reference);
    assert!(warnings.0.is_empty(), "{:?}", warnings.0);
    assert!(
        !path.exists(),
        "the state is removed with the sample written"
    );
    let FileState::Done(r) =
        store::check_sample(&store::sample_path(&dir, &s), &s, &c.hash(), &c.compat)
    else {
        panic!("not finished")
    };
    assert!(r.provenance.solver_iterations > saved.solver_iterations);
    assert!(r.provenance.wall_time_s >= saved.wall_time_s);

    // one flipped bit in a displacement: refused, the sample runs from the start
    let dir = tmp("damaged-state");
    let path = state::state_path(&dir, &s);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let at = bytes.len() - 40;
    bytes[at] ^= 0x01;
    std::fs::write(&path, &bytes).unwrap();
    let mut warnings = Warnings::default();
    assert_eq!(run_all(&c, &dir, &mut warnings), reference);
    assert_eq!(warnings.0.len(), 1, "{:?}", warnings.0);
    let w = &warnings.0[0];
    assert!(
        w.contains("sample00000.state") && w.contains("damaged") && w.contains("from the start"),
        "{w}"
    );
    let FileState::Done(r) =
        store::check_sample(&store::sample_path(&dir, &s), &s, &c.hash(), &c.compat)
    else {
        panic!("not finished")
    };
    assert!(
        r.provenance.wall_time_s < saved.wall_time_s,
        "the damaged state's time was not added: {}",
        r.provenance.wall_time_s
    );
}

/// A finished sample record of the tiny campaign (L = 3, index 0) and its file bytes.
fn sample_fixture() -> (Campaign, SampleId, Vec<u8>) {
    static ONCE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    let c = tiny(1);
    let s = c.samples()[0];
    let bytes = ONCE.get_or_init(|| {
        let dir = tmp("sample-fixture");
        run_all(&c, &dir, &mut Quiet);
        std::fs::read(store::sample_path(&dir, &s)).unwrap()
    });
    (c, s, bytes.clone())
}

fn check_bytes(c: &Campaign, s: &SampleId, bytes: &[u8], name: &str) -> FileState {
    let dir = tmp(name);
    let path = store::sample_path(&dir, s);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, bytes).unwrap();
    store::check_sample(&path, s, &c.hash(), &c.compat)
}

/// A manifest of the tiny campaign in file form.
fn manifest_bytes() -> Vec<u8> {
    let c = tiny(2);
    serde_json::to_vec_pretty(&Manifest::of(&c, Path::new("tiny.toml"))).unwrap()
}

fn read_manifest(bytes: &[u8], name: &str) -> campaign::Result<Option<Manifest>> {
    let dir = tmp(name);
    std::fs::write(dir.join(store::MANIFEST_FILE), bytes).unwrap();
    Manifest::read(&dir)
}

/// The tiny campaign's file.
const CAMPAIGN: &str = "name = \"tiny\"\ndisorders = [2.0, -4]\nsizes = [3, 4]\nsamples = 2\n\
    base_seed = 5\ncriterion = \"hhr\"\nnotch = 0\n\n[samples_per_size]\n\"4\" = 1\n\n[solver]\n\
    kind = \"cg\"\nrel_tol = 1e-8\nlambda_tol = 1e-6\nmax_iter = 50000\n\n[params]\nalpha = 1.0\n\n\
    [fit]\nmin_l = 3\nmax_l = 4\n";

proptest! {
    #![proptest_config(config(32))]

    /// A sample record cut short is never finished (it is redone).
    #[test]
    fn truncated_sample_records_are_redone(cut in 0.0..1.0f64) {
        let (c, s, bytes) = sample_fixture();
        let found = check_bytes(&c, &s, &bytes[..cut_at(bytes.len(), cut)], "sample-cut");
        prop_assert!(matches!(found, FileState::Invalid(_)), "{:?}", found);
    }

    /// A field of the wrong type makes a sample record invalid.
    #[test]
    fn sample_records_with_wrong_types_are_redone(k in 0..4096usize, by in wrong_value()) {
        let (c, s, bytes) = sample_fixture();
        let mut value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        let (path, same_type) = replace_field(&mut value, k, by);
        let found = check_bytes(&c, &s, &serde_json::to_vec(&value).unwrap(), "sample-types");
        // `git_commit` and `host` are `Option<String>` (null here): a string there is fine
        let free_text = path.ends_with("/git_commit") || path.ends_with("/host");
        prop_assert!(
            same_type || free_text || matches!(found, FileState::Invalid(_)),
            "{} accepted",
            path
        );
    }

    /// A flipped bit never panics the check; what it accepts is a record of this very
    /// sample (the sample format has no checksum: a flip inside a number is not seen, see
    /// the store's module docs).
    #[test]
    fn flipped_bits_in_sample_records_never_panic(at in 0.0..1.0f64, bit in 0..8u8) {
        let (c, s, mut bytes) = sample_fixture();
        flip_bit(&mut bytes, at, bit);
        match check_bytes(&c, &s, &bytes, "sample-flip") {
            FileState::Done(r) => prop_assert_eq!((r.seed, r.l, r.index), (s.seed, s.l, s.index)),
            FileState::Invalid(why) => prop_assert!(!why.is_empty()),
            FileState::Missing => prop_assert!(false, "a file is there"),
        }
    }

    /// A manifest cut short or with a field of the wrong type is an error naming the file.
    #[test]
    fn damaged_manifests_are_errors(cut in 0.0..1.0f64, k in 0..256usize, by in wrong_value()) {
        let bytes = manifest_bytes();
        let e = read_manifest(&bytes[..cut_at(bytes.len(), cut)], "manifest-cut").unwrap_err();
        prop_assert!(e.to_string().contains(store::MANIFEST_FILE), "{}", e);
        let mut value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        let (path, same_type) = replace_field(&mut value, k, by);
        let typed = read_manifest(&serde_json::to_vec(&value).unwrap(), "manifest-types");
        prop_assert!(same_type || typed.is_err(), "{} accepted", path);
    }

    /// A flipped bit in a manifest never panics; what it accepts has the manifest format.
    #[test]
    fn flipped_bits_in_manifests_never_panic(at in 0.0..1.0f64, bit in 0..8u8) {
        let mut bytes = manifest_bytes();
        flip_bit(&mut bytes, at, bit);
        match read_manifest(&bytes, "manifest-flip") {
            Ok(Some(m)) => prop_assert_eq!(m.format, store::MANIFEST_FORMAT),
            Ok(None) => prop_assert!(false, "a file is there"),
            Err(e) => prop_assert!(e.to_string().contains(store::MANIFEST_FILE)),
        }
    }

    /// A damaged claim file is a claim of nobody, stale, so it is taken over: a damaged
    /// claim never blocks a sample.
    #[test]
    fn damaged_claims_are_stale(cut in 0.0..1.0f64, at in 0.0..1.0f64, bit in 0..8u8) {
        let me = claim::Claimant::this_process();
        let bytes = serde_json::to_vec_pretty(&me.claim).unwrap();
        let dir = tmp("claim-damaged");
        let path = dir.join("x.claim");
        std::fs::write(&path, &bytes[..cut_at(bytes.len(), cut)]).unwrap();
        let found = claim::read(&path).unwrap().unwrap();
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_secs();
        prop_assert_eq!(me.judge(&found, now), claim::Standing::Stale);
        let mut flipped = bytes.clone();
        flip_bit(&mut flipped, at, bit);
        std::fs::write(&path, &flipped).unwrap();
        prop_assert!(claim::read(&path).unwrap().is_some());
    }

    /// A campaign file cut short, with a flipped bit or a value of the wrong type is either
    /// refused with a message or, where what is left is still a campaign, parsed: never a
    /// panic. A wrong type in the solver or the seeds is always refused.
    #[test]
    fn damaged_campaign_files_never_panic(cut in 0.0..1.0f64, at in 0.0..1.0f64, bit in 0..8u8) {
        let bytes = CAMPAIGN.as_bytes();
        let n = ((bytes.len() as f64) * cut) as usize;
        let cut_text = String::from_utf8_lossy(&bytes[..n]);
        if let Err(e) = Campaign::parse(&cut_text, String::new()) {
            prop_assert!(!e.to_string().is_empty());
        }
        let mut flipped = bytes.to_vec();
        flip_bit(&mut flipped, at, bit);
        if let Err(e) = Campaign::parse(&String::from_utf8_lossy(&flipped), String::new()) {
            prop_assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn campaign_values_of_the_wrong_type_are_refused(
        key in prop::sample::select(vec![
            "base_seed", "samples", "sizes", "disorders", "rel_tol", "lambda_tol", "max_iter",
            "alpha", "min_l", "notch", "criterion",
        ]),
        by in prop::sample::select(vec!["true", "\"text\"", "{ k = 1 }", "[[1], \"x\"]", "-3.5"]),
    ) {
        let text: String = CAMPAIGN
            .lines()
            .map(|line| match line.split_once(" = ") {
                Some((k, _)) if k == key => format!("{k} = {by}\n"),
                _ => format!("{line}\n"),
            })
            .collect();
        prop_assert!(text != CAMPAIGN, "{} not in the file", key);
        let e = Campaign::parse(&text, String::new());
        prop_assert!(e.is_err(), "{} = {} accepted", key, by);
    }
}

/// The campaign file of these tests parses, so that its damaged copies test the damage.
#[test]
fn the_campaign_of_these_tests_parses() {
    let c = Campaign::parse(CAMPAIGN, String::new()).unwrap();
    assert_eq!(c.samples().len(), 2 * (2 + 1));
    assert!(matches!(
        Campaign::parse("name = \"x\"", String::new()),
        Err(CampaignError::Invalid(_) | CampaignError::Toml(_))
    ));
}

/// A survey reads each saved state: a good one gives where its sample stands (breaks and
/// time so far) and the status lists it; a damaged one is reported as a state a run would not
/// resume from, with why, and is not counted in progress.
#[test]
fn a_survey_says_where_saved_states_stand() {
    let (c, s, saved, bytes) = state_fixture();
    let dir = tmp("survey-states");
    let path = state::state_path(&dir, &s);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, &bytes).unwrap();
    let claimant = claim::Claimant::this_process();
    let survey = |sel: &[SampleId]| store::survey(&dir, sel, &c.hash(), &c.compat, &claimant);
    let found = survey(&[s]);
    let expected = Checkpoint {
        sample: s,
        breaks: 4,
        wall_time_s: saved.wall_time_s,
        cpu_time_s: saved.cpu_time_s,
    };
    assert_eq!(
        found[0].1,
        Found::Missing {
            state: StateFound::Resumable(expected),
            claimed: None
        }
    );
    let text = campaign::status::status(&c, &dir, &found);
    assert!(
        text.contains("0 of 1 samples done; left: 1 stopped with a saved state\n"),
        "{text}"
    );
    assert!(
        text.contains("\n  D = 2 L = 4 sample 0 after 4 breaks (1 s CPU so far)\n"),
        "{text}"
    );

    let mut damaged = bytes.clone();
    let near_end = damaged.len() - 3;
    damaged[near_end] ^= 4;
    std::fs::write(&path, damaged).unwrap();
    let found = survey(&[s]);
    let Found::Missing {
        state: StateFound::Unusable(why),
        claimed: None,
    } = &found[0].1
    else {
        panic!("{:?}", found[0].1)
    };
    assert!(why.contains("SHA-256"), "{why}");
    let text = campaign::status::status(&c, &dir, &found);
    assert!(
        text.contains("0 of 1 samples done; left: 1 to start\n"),
        "{text}"
    );
    assert!(
        text.contains(
            "would not resume from (it starts the sample over):\n  D = 2 L = 4 sample 0: "
        ),
        "{text}"
    );
}
