//! Running a campaign's samples: resumable, shardable, bit-reproducible.
//!
//! - [`Runner::plan`] finds what is left of a selection: a sample whose result file is
//!   finished ([`store::check_sample`]) is skipped; corrupt or foreign files and temporary
//!   leftovers of a killed run are redone (the leftovers removed).
//! - [`Runner::run`] runs samples in parallel, one whole sample per worker thread, each worker
//!   with its own one-thread rayon pool: the breaking loop of a sample never crosses threads,
//!   so results are bit-identical for any number of threads, and throughput scales with the
//!   cores. Give the samples largest first to shorten the tail.
//! - Before a sample starts it is claimed ([`store::claim`]): a sample another live process
//!   claims is left to it, and one finished meanwhile is not run again, so processes whose
//!   selections overlap never run the same sample.
//! - A sample in progress saves its state every [`state::SAVE_INTERVAL`], and a stopped
//!   sample continues from it with the same result bit for bit ([`store::state`]). Each
//!   resume and each save on the way is reported ([`Progress::resumed`], [`Progress::saved`]),
//!   so that a log of a sample hours long shows where it stands.
//! - A stop ([`Runner::stop`], set by the caller's signal handler) starts no further sample;
//!   each sample in progress saves its state at its next break and ends there
//!   ([`Outcome::stopped`]), so a later run resumes it bit for bit. The flag is only read,
//!   never waited on: a signal handler may set it.
//! - A sample that fails (solver error) is reported and left missing; the others go on.
//! - Progress goes to the caller's [`Progress`]; nothing is printed here.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use fracture::{
    BreakEvent, Control, Ending, Progress as BreakProgress, RunSettings, SampleSummary,
    ThresholdSet,
};
use lattice::Lattice;

use crate::clock;
use crate::error::{CampaignError, Result};
use crate::spec::{Campaign, SampleId};
use crate::store::claim::{Attempt, Claim, ClaimGuard, Claimant};
pub use crate::store::state::Checkpoint;
use crate::store::{self, FileState, Provenance, SAMPLE_FORMAT, SampleRecord, state};

/// Test hooks of a run (all off by default): they make a kill and a resume testable at a
/// known point.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Hooks {
    /// Abort the process (no cleanup, like a kill) right after its `N`-th sample file is
    /// written.
    pub abort_after_samples: Option<usize>,
    /// Save a sample's state after every `N`-th break instead of by time.
    pub save_every: Option<usize>,
    /// Abort the process right after the `N`-th save of a state.
    pub abort_after_saves: Option<usize>,
    /// After a sample's `N`-th save of this run, wait until a stop is requested
    /// ([`Runner::stop`]) before the next break, so that a test's signal meets every sample
    /// of the run in progress (at most [`PAUSE_LIMIT`], then go on).
    pub pause_after_saves: Option<usize>,
    /// Sleep this long after every break: a sample of a few hundred breaks then outlasts a
    /// Slurm time limit of a minute (the real-Slurm test), with the same results.
    pub break_delay: Option<Duration>,
}

/// The longest a [`Hooks::pause_after_saves`] pause waits for a stop.
pub const PAUSE_LIMIT: Duration = Duration::from_secs(120);

/// What a run reports while it goes (called on the thread that called [`Runner::run`]).
pub trait Progress {
    /// A sample was finished and its file written.
    fn finished(&mut self, _sample: &SampleId, _record: &SampleRecord) {}
    /// A sample failed; it is left missing.
    fn failed(&mut self, _sample: &SampleId, _error: &CampaignError) {}
    /// A sample was left to another process: the claim of the process that runs it, or
    /// `None` when another process finished it since the plan was made.
    fn elsewhere(&mut self, _sample: &SampleId, _claim: Option<&Claim>) {}
    /// Something the user should know that does not stop the sample (a state that could not
    /// be loaded or saved).
    fn warning(&mut self, _message: &str) {}
    /// A sample was stopped by a stop request, its state saved (or not: `saved` false, and a
    /// [`Progress::warning`] said why).
    fn stopped(&mut self, _stopped: &StoppedSample) {}
    /// A sample continues from its saved state (where the earlier parts left it).
    fn resumed(&mut self, _at: &Checkpoint) {}
    /// A sample in progress saved its state on the way (every [`state::SAVE_INTERVAL`]); the
    /// save at a stop is reported by [`Progress::stopped`], a failed save by
    /// [`Progress::warning`].
    fn saved(&mut self, _at: &Checkpoint) {}
    /// About four times a second, and after each sample: the breaks of this run so far.
    fn tick(&mut self, _breaks: u64) {}
}

/// A [`Progress`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Progress for Quiet {}

/// What is left to run of a selection ([`Runner::plan`]).
#[derive(Debug, Clone, Default)]
pub struct Plan {
    /// Samples without a finished result, in the selection's order.
    pub todo: Vec<SampleId>,
    /// Of those, the ones whose file is there but invalid, with the file and the reason.
    pub redo: Vec<(PathBuf, String)>,
    /// Temporary files of interrupted writes that were removed.
    pub leftovers: usize,
}

impl Plan {
    /// The plan with its samples to run ordered largest first (stable: the order among
    /// samples of one size stays the selection's), the order the campaign commands give
    /// [`Runner::run`], so that the longest samples do not make the tail of a run.
    pub fn largest_first(mut self) -> Self {
        self.todo.sort_by_key(|s| std::cmp::Reverse(s.l));
        self
    }
}

/// The workers of a run of `samples` samples: `requested`, or else the available cores, and
/// never more than the samples (at least 1). The campaign commands' rule.
pub fn worker_threads(requested: Option<usize>, samples: usize) -> usize {
    requested
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(samples.max(1))
}

/// A sample in progress that a stop request ended ([`Outcome::stopped`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StoppedSample {
    /// The sample.
    pub sample: SampleId,
    /// Its breaks so far (earlier parts included): where a resume continues.
    pub breaks: usize,
    /// Whether its state at the stop was saved; if not, a resume starts from its last saved
    /// state, or from the beginning.
    pub saved: bool,
}

/// How a run ended ([`Runner::run`]).
#[derive(Debug, Default)]
pub struct Outcome {
    /// Samples finished by this run.
    pub finished: usize,
    /// Samples that failed, with the error.
    pub failures: Vec<(SampleId, CampaignError)>,
    /// Samples left to other processes (their claim, or `None` if finished meanwhile).
    pub elsewhere: Vec<(SampleId, Option<Claim>)>,
    /// Samples in progress when a stop was requested, in sample order (D, L, index), not in
    /// the order the workers happened to stop.
    pub stopped: Vec<StoppedSample>,
    /// Samples of the list not started because a stop was requested first.
    pub unstarted: usize,
}

impl Outcome {
    /// Whether samples of the list are left undone because of a stop (stopped or not started).
    pub fn work_left_by_stop(&self) -> bool {
        !self.stopped.is_empty() || self.unstarted > 0
    }
}

/// Runs the samples of one campaign into one results directory.
#[derive(Debug, Clone)]
pub struct Runner<'a> {
    /// The campaign.
    pub campaign: &'a Campaign,
    /// Its hash ([`Campaign::hash`]).
    pub hash: String,
    /// The results directory.
    pub dir: PathBuf,
    /// Version of the running program, for the provenance.
    pub version: String,
    /// Commit of the running program, if known, for the provenance.
    pub git_commit: Option<String>,
    /// Host name, if known, for the provenance.
    pub host: Option<String>,
    /// Who claims the samples (this process, by default).
    pub claimant: Claimant,
    /// Test hooks.
    pub hooks: Hooks,
    /// A stop request: once set (by a signal handler, say), no further sample starts and each
    /// sample in progress saves its state at its next break and ends ([`Outcome::stopped`]).
    pub stop: Arc<AtomicBool>,
}

/// What a worker reports back.
enum Message {
    Done(SampleId, Box<SampleRecord>),
    Failed(SampleId, CampaignError),
    Elsewhere(SampleId, Option<Claim>),
    Stopped(StoppedSample),
    Resumed(Checkpoint),
    Saved(Checkpoint),
    Warning(String),
}

/// How one claimed sample ended.
enum SampleEnd {
    /// Finished, its file written.
    Done(Box<SampleRecord>),
    /// Stopped by a stop request.
    Stopped(StoppedSample),
}

impl<'a> Runner<'a> {
    /// A runner of `campaign` into `dir` as this process, for a program of this `version`,
    /// without test hooks or a commit.
    pub fn new(campaign: &'a Campaign, dir: &Path, version: &str) -> Self {
        Self {
            campaign,
            hash: campaign.hash(),
            dir: dir.to_path_buf(),
            version: version.into(),
            git_commit: None,
            host: store::host_name(),
            claimant: Claimant::this_process(),
            hooks: Hooks::default(),
            stop: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Whether a stop was requested.
    fn stopping(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// What is left to run of `selected`; removes the temporary leftovers of interrupted
    /// writes of those samples' files, states and claims ([`store::remove_leftovers`]).
    pub fn plan(&self, selected: &[SampleId]) -> Plan {
        let mut plan = Plan::default();
        for s in selected {
            let path = store::sample_path(&self.dir, s);
            if let Some(parent) = path.parent() {
                for file in [
                    path.clone(),
                    state::state_path(&self.dir, s),
                    store::claim::claim_path(&self.dir, s),
                ] {
                    if let Some(name) = file.file_name() {
                        plan.leftovers += store::remove_leftovers(parent, &name.to_string_lossy());
                    }
                }
            }
            match store::check_sample(&path, s, &self.hash, &self.campaign.compat) {
                FileState::Done(_) => {}
                FileState::Missing => plan.todo.push(*s),
                FileState::Invalid(why) => {
                    plan.redo.push((path, why));
                    plan.todo.push(*s);
                }
            }
        }
        plan
    }

    /// Runs the `todo` samples on `threads` workers (at least 1), in that order of starts.
    pub fn run(&self, todo: &[SampleId], threads: usize, progress: &mut dyn Progress) -> Outcome {
        let threads = threads.max(1);
        let next = AtomicUsize::new(0);
        let breaks = AtomicU64::new(0);
        let written = AtomicUsize::new(0);
        let (tx, rx) = mpsc::channel::<Message>();
        let mut outcome = Outcome::default();
        let started = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                let tx = tx.clone();
                let counters = Counters {
                    next: &next,
                    started: &started,
                    breaks: &breaks,
                    written: &written,
                };
                scope.spawn(move || self.worker(todo, counters, &tx));
            }
            drop(tx);
            loop {
                match rx.recv_timeout(Duration::from_millis(250)) {
                    Ok(Message::Done(sample, record)) => {
                        outcome.finished += 1;
                        progress.finished(&sample, &record);
                    }
                    Ok(Message::Failed(sample, error)) => {
                        progress.failed(&sample, &error);
                        outcome.failures.push((sample, error));
                    }
                    Ok(Message::Elsewhere(sample, claim)) => {
                        progress.elsewhere(&sample, claim.as_ref());
                        outcome.elsewhere.push((sample, claim));
                    }
                    Ok(Message::Stopped(stopped)) => {
                        progress.stopped(&stopped);
                        outcome.stopped.push(stopped);
                    }
                    Ok(Message::Resumed(at)) => progress.resumed(&at),
                    Ok(Message::Saved(at)) => progress.saved(&at),
                    Ok(Message::Warning(text)) => progress.warning(&text),
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
                progress.tick(breaks.load(Ordering::Relaxed));
            }
        });
        outcome.unstarted = todo.len().saturating_sub(started.load(Ordering::SeqCst));
        outcome.stopped.sort_by(|a, b| {
            let key = |s: &StoppedSample| (s.sample.l, s.sample.index);
            a.sample.d.total_cmp(&b.sample.d).then(key(a).cmp(&key(b)))
        });
        outcome
    }

    /// The next sample of `todo` for a worker, unless a stop was requested or none is left.
    fn take<'t>(&self, todo: &'t [SampleId], c: &Counters<'_>) -> Option<&'t SampleId> {
        if self.stopping() {
            return None;
        }
        let sample = todo.get(c.next.fetch_add(1, Ordering::SeqCst))?;
        c.started.fetch_add(1, Ordering::SeqCst);
        Some(sample)
    }

    /// One worker: takes the next sample until none is left or a stop is requested.
    fn worker(&self, todo: &[SampleId], c: Counters<'_>, tx: &mpsc::Sender<Message>) {
        let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
            Ok(p) => p,
            Err(e) => {
                if let Some(&sample) = self.take(todo, &c) {
                    let _ = tx.send(Message::Failed(sample, e.into()));
                }
                return;
            }
        };
        while let Some(&sample) = self.take(todo, &c) {
            let msg = match self.claimed_sample(&sample, &pool, c.breaks, tx) {
                Ok(Some(SampleEnd::Done(record))) => {
                    let count = c.written.fetch_add(1, Ordering::SeqCst) + 1;
                    if self.hooks.abort_after_samples == Some(count) {
                        std::process::abort();
                    }
                    Message::Done(sample, record)
                }
                Ok(Some(SampleEnd::Stopped(stopped))) => Message::Stopped(stopped),
                Ok(None) => continue,
                Err(error) => Message::Failed(sample, error),
            };
            if tx.send(msg).is_err() {
                return;
            }
        }
    }

    /// Claims sample `s` and runs it; `None` when it is left to another process (reported).
    fn claimed_sample(
        &self,
        s: &SampleId,
        pool: &rayon::ThreadPool,
        breaks: &AtomicU64,
        tx: &mpsc::Sender<Message>,
    ) -> Result<Option<SampleEnd>> {
        let mut guard = match self.claimant.claim(&self.dir, s)? {
            Attempt::Claimed(guard) => guard,
            Attempt::Busy(claim) => {
                let _ = tx.send(Message::Elsewhere(*s, Some(claim)));
                return Ok(None);
            }
        };
        // Finished by another process between the plan and the claim: not again.
        let path = store::sample_path(&self.dir, s);
        if let FileState::Done(_) = store::check_sample(&path, s, &self.hash, &self.campaign.compat)
        {
            guard.release()?;
            let _ = tx.send(Message::Elsewhere(*s, None));
            return Ok(None);
        }
        let end = self.run_sample(s, pool, breaks, tx, &mut guard)?;
        guard.release()?;
        Ok(Some(end))
    }

    /// Runs one sample on a one-thread pool and writes its record atomically; a stop request
    /// ends it at its next break with its state saved instead.
    fn run_sample(
        &self,
        s: &SampleId,
        pool: &rayon::ThreadPool,
        breaks: &AtomicU64,
        tx: &mpsc::Sender<Message>,
        claim: &mut ClaimGuard,
    ) -> Result<SampleEnd> {
        let compat = &self.campaign.compat;
        let lattice = Lattice::with_geometry(s.l, compat.sides, compat.geometry)?;
        let thresholds = ThresholdSet::generate(&lattice, s.d, s.seed)?;
        let settings = RunSettings {
            params: compat.params,
            solver: compat.solver,
            notch: compat.notch,
            sides: compat.sides,
        };
        let criterion = compat.criterion_kind()?;
        let simulation = criterion.simulation(&thresholds, settings)?;
        let state_file = state::state_path(&self.dir, s);
        let saved = state::load(&state_file, s, &self.hash).unwrap_or_else(|e| {
            let _ = tx.send(Message::Warning(format!(
                "{}; the sample runs from the start",
                e.chain()
            )));
            None
        });
        if let Some(p) = &saved {
            let _ = tx.send(Message::Resumed(p.checkpoint()));
        }
        let clock = Instant::now();
        let mut observer = SampleObserver {
            breaks,
            iterations: saved.as_ref().map_or(0, |p| p.solver_iterations),
            recoveries: saved.as_ref().map_or(0, |p| p.solver_recoveries),
            saver: Saver {
                runner: self,
                sample: *s,
                path: &state_file,
                claim,
                tx,
                saves: 0,
                clock,
                last: clock,
                cpu_start: None,
                before: saved
                    .as_ref()
                    .map_or((0.0, Some(0.0)), |p| (p.wall_time_s, p.cpu_time_s)),
                last_saved: false,
            },
            stopping: false,
        };
        let (result, (wall, cpu)) = pool.install(|| {
            observer.saver.cpu_start = clock::thread_cpu_seconds();
            let result = match &saved {
                Some(p) => simulation.resume(&p.state, &mut observer),
                None => simulation.run(&mut observer),
            };
            (result, observer.saver.spent())
        });
        let result = result?;
        let (iterations, recoveries) = (observer.iterations, observer.recoveries);
        if observer.stopping && result.ending == Ending::Interrupted {
            return Ok(SampleEnd::Stopped(StoppedSample {
                sample: *s,
                breaks: result.events.len(),
                saved: observer.saver.last_saved,
            }));
        }
        if result.ending != Ending::Split {
            return Err(CampaignError::NotSplit);
        }
        let summary = SampleSummary::new(
            &thresholds,
            &result,
            compat.params,
            compat.solver,
            criterion,
        )
        .ok_or(CampaignError::NotSplit)?
        .with_notch(compat.notch);
        let record = SampleRecord {
            format: SAMPLE_FORMAT.into(),
            campaign: self.campaign.name.clone(),
            campaign_hash: self.hash.clone(),
            d: s.d,
            l: s.l,
            index: s.index,
            seed: s.seed,
            provenance: Provenance {
                version: self.version.clone(),
                git_commit: self.git_commit.clone(),
                wall_time_s: wall,
                cpu_time_s: cpu,
                threads: 1,
                solver_iterations: iterations,
                solver_recoveries: recoveries,
                host: self.host.clone(),
                finished_unix_s: SystemTime::now()
                    .duration_since(UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs()),
            },
            summary,
        };
        let text = serde_json::to_string_pretty(&record)?;
        store::write_atomic(&store::sample_path(&self.dir, s), text.as_bytes())?;
        state::remove(&state_file)?;
        Ok(SampleEnd::Done(Box::new(record)))
    }
}

/// The counters the workers of one [`Runner::run`] share.
#[derive(Clone, Copy)]
struct Counters<'a> {
    /// Position of the next sample to take in the list.
    next: &'a AtomicUsize,
    /// Samples taken.
    started: &'a AtomicUsize,
    /// Breaks of the run so far.
    breaks: &'a AtomicU64,
    /// Sample files written.
    written: &'a AtomicUsize,
}

/// Counts a sample's breaks and iterations and saves its state now and then
/// ([`store::state`]).
struct SampleObserver<'a> {
    breaks: &'a AtomicU64,
    iterations: u64,
    recoveries: u64,
    saver: Saver<'a>,
    /// A stop was seen at the last break: its state is saved and the run ends there.
    stopping: bool,
}

/// When and where a sample's state is saved, and what its earlier parts cost.
struct Saver<'a> {
    runner: &'a Runner<'a>,
    sample: SampleId,
    path: &'a Path,
    /// The sample's claim, refreshed at each save (`store::claim`, "Live, stale, ours").
    claim: &'a mut ClaimGuard,
    tx: &'a mpsc::Sender<Message>,
    saves: usize,
    clock: Instant,
    last: Instant,
    /// Thread CPU time when this part started (the pool thread's).
    cpu_start: Option<f64>,
    /// Wall and CPU time of the earlier parts.
    before: (f64, Option<f64>),
    /// Whether the last save of the state succeeded.
    last_saved: bool,
}

impl Saver<'_> {
    /// Wall and CPU seconds spent on the sample so far, earlier parts included (called on
    /// the pool thread that runs it: the CPU clock is the thread's).
    fn spent(&self) -> (f64, Option<f64>) {
        let cpu = self
            .cpu_start
            .zip(clock::thread_cpu_seconds())
            .zip(self.before.1)
            .map(|((start, now), before)| before + now - start);
        (self.before.0 + self.clock.elapsed().as_secs_f64(), cpu)
    }
}

impl fracture::Observer for SampleObserver<'_> {
    fn on_break(&mut self, e: &BreakEvent, p: &BreakProgress) -> Control {
        self.breaks.fetch_add(1, Ordering::Relaxed);
        self.iterations += p.iterations as u64;
        self.recoveries += u64::from(e.recovery.is_some());
        if let Some(delay) = self.saver.runner.hooks.break_delay {
            std::thread::sleep(delay);
        }
        if self.saver.runner.stopping() {
            self.stopping = true;
            Control::Stop
        } else {
            Control::Continue
        }
    }

    fn wants_state(&mut self, p: &BreakProgress) -> bool {
        if self.stopping {
            return true;
        }
        match self.saver.runner.hooks.save_every {
            Some(n) => n > 0 && p.broken.is_multiple_of(n),
            None => self.saver.last.elapsed() >= state::SAVE_INTERVAL,
        }
    }

    fn on_state(&mut self, events: &[BreakEvent], displacement: &[f64]) {
        let v = &mut self.saver;
        let (wall, cpu) = v.spent();
        let saved = state::SavedState {
            format: state::STATE_FORMAT.into(),
            campaign_hash: v.runner.hash.clone(),
            d: v.sample.d,
            l: v.sample.l,
            index: v.sample.index,
            seed: v.sample.seed,
            wall_time_s: wall,
            cpu_time_s: cpu,
            solver_iterations: self.iterations,
            solver_recoveries: self.recoveries,
            state: fracture::RunState {
                events: events.to_vec(),
                displacement: displacement.to_vec(),
            },
        };
        // A failed save costs only the protection it would have given: say so, go on.
        v.last_saved = match state::save(v.path, &saved) {
            Ok(()) => true,
            Err(e) => {
                let _ = v.tx.send(Message::Warning(e.chain()));
                false
            }
        };
        if v.last_saved && !self.stopping {
            let _ = v.tx.send(Message::Saved(Checkpoint {
                sample: v.sample,
                breaks: events.len(),
                wall_time_s: wall,
                cpu_time_s: cpu,
            }));
        }
        if let Err(e) = v.claim.refresh() {
            let _ = v.tx.send(Message::Warning(e.chain()));
        }
        v.last = Instant::now();
        v.saves += 1;
        if v.runner.hooks.abort_after_saves == Some(v.saves) {
            std::process::abort();
        }
        if v.runner.hooks.pause_after_saves == Some(v.saves) && !self.stopping {
            let start = Instant::now();
            while !v.runner.stopping() && start.elapsed() < PAUSE_LIMIT {
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}
