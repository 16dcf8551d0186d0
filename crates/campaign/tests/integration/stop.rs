//! A stop request ([`Runner::stop`]): no sample starts after it, a sample in progress saves
//! its state at its next break and ends, and a later run resumes it to the same record.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use campaign::run::{Checkpoint, Hooks, Progress, Quiet, Runner, StoppedSample};
use campaign::store::{self, state};

use crate::common::{tiny, tmp};

/// The checkpoints a run reports: resumes and saves on the way.
#[derive(Default)]
struct Checkpoints {
    resumed: Vec<Checkpoint>,
    saved: Vec<Checkpoint>,
}

impl Progress for Checkpoints {
    fn resumed(&mut self, at: &Checkpoint) {
        self.resumed.push(*at);
    }
    fn saved(&mut self, at: &Checkpoint) {
        self.saved.push(*at);
    }
}

/// Requested before the run: nothing starts, nothing is written.
#[test]
fn a_stop_before_the_run_starts_nothing() {
    let c = tiny(2);
    let dir = tmp("stop-before");
    let runner = Runner::new(&c, &dir, "test");
    runner.stop.store(true, Ordering::SeqCst);
    let all = c.samples();
    let outcome = runner.run(&all, 2, &mut Quiet);
    assert_eq!(outcome.finished, 0);
    assert!(outcome.stopped.is_empty());
    assert_eq!(outcome.unstarted, all.len());
    assert!(outcome.work_left_by_stop());
    assert_eq!(runner.plan(&all).todo, all, "something was written");
}

/// Requested while the first sample is held after its first save (the pause hook, so the
/// request meets it in progress): it saves at its next break and ends there, its claim
/// released; the other samples do not start; a new runner resumes it and its record is the
/// one of a run never stopped. The save on the way is reported, the save at the stop is not
/// (the stop reports it), and the resume reports where the state left the sample.
#[test]
fn a_stop_saves_the_sample_in_progress_and_a_resume_gives_the_same_record() {
    let c = tiny(1);
    let dir = tmp("stop-during");
    let runner = Runner {
        hooks: Hooks {
            save_every: Some(10),
            pause_after_saves: Some(1),
            ..Hooks::default()
        },
        ..Runner::new(&c, &dir, "test")
    };
    // Largest first, as the campaign command orders them: L = 4 runs first.
    let mut all = c.samples();
    all.reverse();
    let first = all[0];
    assert_eq!(first.l, 4);
    let state_file = state::state_path(&dir, &first);
    let mut journal = Checkpoints::default();
    let outcome = std::thread::scope(|scope| {
        let stop = &runner.stop;
        let path = &state_file;
        scope.spawn(move || {
            let start = Instant::now();
            while !path.exists() && start.elapsed() < Duration::from_secs(60) {
                std::thread::sleep(Duration::from_millis(10));
            }
            stop.store(true, Ordering::SeqCst);
        });
        runner.run(&all, 1, &mut journal)
    });
    assert_eq!(outcome.finished, 0);
    assert_eq!(
        outcome.stopped,
        [StoppedSample {
            sample: first,
            breaks: 11,
            saved: true
        }]
    );
    assert_eq!(outcome.unstarted, all.len() - 1);
    let saved = state::load(&state_file, &first, &c.hash())
        .unwrap()
        .expect("a state");
    assert_eq!(saved.state.events.len(), 11);
    assert!(!store::claim::claim_path(&dir, &first).exists());
    assert!(journal.resumed.is_empty());
    assert_eq!(journal.saved.len(), 1, "{:?}", journal.saved);
    let on_the_way = journal.saved[0];
    assert_eq!((on_the_way.sample, on_the_way.breaks), (first, 10));
    assert!(on_the_way.wall_time_s > 0.0 && on_the_way.wall_time_s <= saved.wall_time_s);

    let mut journal = Checkpoints::default();
    let resumed = Runner::new(&c, &dir, "test").run(&all, 1, &mut journal);
    assert_eq!(
        journal.resumed,
        [Checkpoint {
            sample: first,
            breaks: 11,
            wall_time_s: saved.wall_time_s,
            cpu_time_s: saved.cpu_time_s,
        }]
    );
    // no save on the way: the interval is 10 minutes
    assert!(journal.saved.is_empty(), "{:?}", journal.saved);
    assert_eq!(resumed.finished, all.len());
    assert!(!state_file.exists());
    let clean = tmp("stop-clean");
    Runner::new(&c, &clean, "test").run(&all, 1, &mut Quiet);
    for s in &all {
        let read = |d: &std::path::Path| {
            let text = std::fs::read_to_string(store::sample_path(d, s)).unwrap();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            (
                v["summary"].clone(),
                v["provenance"]["solver_iterations"].clone(),
            )
        };
        assert_eq!(read(&dir), read(&clean), "{s:?}");
    }
}
