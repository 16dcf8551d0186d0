//! `cargo xtask campaign FILE [--out DIR] [--shard I/N] [--threads N] [--quiet]`: many samples
//! over disorders and sizes, resumable, shardable, bit-reproducible.
//!
//! The campaign model is the `campaign` crate: the file format, the hash, the seed and shard
//! rules (`campaign::spec`), the results layout, states and claims (`campaign::store`) and the
//! runner (`campaign::run`). This command parses the arguments, shows the progress and calls
//! them.
//!
//! - Default output directory: `runs/campaigns/NAME` (relative to the current directory).
//! - The first run writes `DIR/campaign.json`; a later run whose campaign hash differs (other
//!   base seed, solver settings, beam constants, criterion) is refused, while growing
//!   `samples`, `sizes` or `disorders` is accepted and the manifest updated.
//! - Samples run one per thread (`--threads`, default: the available cores), largest first;
//!   a sample claimed by another live process (another shard or run whose selection
//!   overlaps) is left to it, and claims not refreshed for `--claim-max-age` hours are taken over.
//! - A progress bar on stderr shows samples done/total, breaks per second, the samples done of
//!   planned per (D, L) and the time left, estimated from this run's measured time per sample
//!   at each size (`campaign::Tally`); when stderr is not a terminal (batch jobs) one line per
//!   finished sample is printed instead (its breaks, W, wall and CPU seconds over all its
//!   parts), with the same tally, and one line per saved state
//!   (`saved: D = 4 L = 32 sample 1 after 12345 breaks (1 h 02 min CPU so far)`, every 10
//!   minutes of a sample), so that a log of hours-long samples shows them going. A sample
//!   resumed from its saved state says so (`resumed from its saved state: …`). `--quiet`
//!   prints nothing but errors.
//! - `--status` runs nothing and writes nothing: it prints what the results directory holds of
//!   the selected samples and the CPU time left, and where each sample in progress stood at
//!   its last save (`campaign::status`).
//! - A sample that fails (solver error) is reported and left missing; the other samples go on
//!   and the command then fails, so a re-run retries it.
//! - SIGTERM or SIGINT (Slurm's notice before a time limit, a Ctrl-C) stops the run cleanly:
//!   the handler only records the signal ([`StopSignal`]); no further sample starts, every
//!   sample in progress writes its exact-resume state at its next break and stops
//!   (`campaign::run::Runner::stop`); the command then names the samples saved and exits with
//!   128 + the signal's number (143 for SIGTERM, 130 for SIGINT) when work is left, 0 when the
//!   selection was finished anyway. A re-run (a requeued Slurm task) resumes the saved
//!   samples, with the same sample files as a run never stopped. A second signal ends the
//!   process at once with that status (a state is written atomically, so at worst the
//!   sample's previous state or none is left).
//! - Test hooks (`campaign::run::Hooks`): with [`ABORT_AFTER_ENV`] set to `N`, the process
//!   aborts (no cleanup, like a kill) right after its `N`-th sample file is written;
//!   [`SAVE_EVERY_ENV`] = `N` saves a state after every `N`-th break instead of by time;
//!   [`ABORT_AFTER_SAVES_ENV`] = `N` aborts right after the `N`-th save;
//!   [`PAUSE_AFTER_SAVES_ENV`] = `N` holds each sample after its `N`-th save until a stop
//!   is requested (a signal), so that a test's signal meets every sample in progress;
//!   [`BREAK_DELAY_ENV`] = `MS` sleeps that many milliseconds after every break, so that a
//!   tiny sample outlasts a Slurm time limit (`scripts/slurm-test.sh`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use campaign::run::{Checkpoint, Hooks, Outcome, Progress, Runner, StoppedSample};
use campaign::store::claim::{Claim, Claimant};
use campaign::store::{self, Manifest, SampleRecord};
use campaign::{Campaign, CampaignError, SampleId, Selection, Shard, Tally};
use indicatif::{ProgressBar, ProgressStyle};

/// The environment variable of the abort test hook (module docs).
pub const ABORT_AFTER_ENV: &str = "XTASK_CAMPAIGN_ABORT_AFTER";
/// Test hook: save after every this many breaks (module docs).
pub const SAVE_EVERY_ENV: &str = "XTASK_CAMPAIGN_SAVE_EVERY";
/// Test hook: abort after this many saves (module docs).
pub const ABORT_AFTER_SAVES_ENV: &str = "XTASK_CAMPAIGN_ABORT_AFTER_SAVES";
/// Test hook: pause each sample after this many saves until a signal comes (module docs).
pub const PAUSE_AFTER_SAVES_ENV: &str = "XTASK_CAMPAIGN_PAUSE_AFTER_SAVES";
/// Test hook: sleep this many milliseconds after every break (module docs).
pub const BREAK_DELAY_ENV: &str = "XTASK_CAMPAIGN_BREAK_DELAY_MS";

#[derive(Debug, clap::Args)]
pub struct CampaignArgs {
    /// Campaign file (TOML), e.g. data/campaigns/smoke.toml.
    pub file: PathBuf,
    /// Results directory [default: runs/campaigns/NAME].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard I of N (0-based: I = 0…N−1, as SLURM_ARRAY_TASK_ID with --array=0-(N−1));
    /// shard I owns the samples at positions I, I+N, I+2N, … of the campaign's sample list.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Samples run at the same time, one per thread [default: available cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only the samples of sizes L ≤ this, this time (the manifest still records the whole
    /// campaign): lets a session grow the cheap sizes first and the largest ones later.
    #[arg(long, value_name = "L")]
    pub max_size: Option<usize>,
    /// Run only the samples of sizes L ≥ this, this time: with --max-size, one size alone
    /// (the run takes the largest sizes first, so this fills a new size before a larger one).
    #[arg(long, value_name = "L")]
    pub min_size: Option<usize>,
    /// Claims of other processes not refreshed for this many hours are stale and taken over
    /// (a runner refreshes its claim at each state save, every ten minutes; a claim of a
    /// process gone from this host, or of an earlier run of this Slurm array task, is taken
    /// over at once).
    #[arg(long, value_name = "HOURS", default_value_t = 1.0)]
    pub claim_max_age: f64,
    /// Run nothing: print the samples done and left per (D, L) of this selection (--shard,
    /// --min-size, --max-size) and the CPU time they took and are estimated to take; writes
    /// nothing.
    #[arg(long)]
    pub status: bool,
    /// No progress bar or messages.
    #[arg(long)]
    pub quiet: bool,
}

/// Warns (stderr) when the campaign's solver settings may leave λ_c off by more than 1e-6 at
/// some of its sizes ([`Campaign::loosely_solved_sizes`]).
pub fn warn_loose_tolerance(campaign: &Campaign) {
    let loose = campaign.loosely_solved_sizes();
    if let Some(&largest) = loose.last() {
        eprintln!(
            "warning: the [solver] rel_tol may leave λ_c off by more than 1e-6 at L = {loose:?}; \
             set rel_tol = {:.2e} (fracture::default_rel_tol({largest})) or lambda_tol = 1e-8",
            fracture::default_rel_tol(largest)
        );
    }
}

/// An environment variable as a number, if set and valid.
fn env_number(name: &str) -> Option<usize> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

pub fn run(args: CampaignArgs) -> Result<()> {
    let campaign = Campaign::load(&args.file)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("runs/campaigns").join(&campaign.name));
    let shard = args.shard.unwrap_or(Shard::ALL);
    if args.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    if !(args.claim_max_age.is_finite() && args.claim_max_age >= 0.0) {
        bail!("--claim-max-age must be a number of hours ≥ 0");
    }
    if !args.quiet {
        warn_loose_tolerance(&campaign);
    }
    let selection = Selection {
        shard,
        min_size: args.min_size,
        max_size: args.max_size,
    };
    let mine = selection.select(&campaign)?;
    let mut claimant = Claimant::this_process();
    claimant.max_age = Duration::from_secs_f64(args.claim_max_age * 3600.0);
    if args.status {
        Manifest::update(&campaign, &args.file, &dir)?;
        let found = store::survey(&dir, &mine, &campaign.hash(), &campaign.compat, &claimant);
        print!("{}", campaign::status::status(&campaign, &dir, &found));
        return Ok(());
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    if let Some(manifest) = Manifest::update(&campaign, &args.file, &dir)? {
        manifest.write(&dir)?;
    }
    let runner = Runner {
        git_commit: git_commit(),
        claimant,
        hooks: Hooks {
            abort_after_samples: env_number(ABORT_AFTER_ENV),
            save_every: env_number(SAVE_EVERY_ENV),
            abort_after_saves: env_number(ABORT_AFTER_SAVES_ENV),
            pause_after_saves: env_number(PAUSE_AFTER_SAVES_ENV),
            break_delay: env_number(BREAK_DELAY_ENV).map(|ms| Duration::from_millis(ms as u64)),
        },
        ..Runner::new(&campaign, &dir, env!("CARGO_PKG_VERSION"))
    };
    let signal = StopSignal::install(Arc::clone(&runner.stop))?;

    // What is left to do in this selection.
    let plan = runner.plan(&mine).largest_first();
    if !args.quiet {
        for (path, why) in &plan.redo {
            eprintln!("redoing {}: {why}", path.display());
        }
        if plan.leftovers > 0 {
            eprintln!(
                "removed {} temporary file(s) left by an interrupted run",
                plan.leftovers
            );
        }
    }
    let todo = plan.todo;
    let already = mine.len() - todo.len();
    let threads = campaign::run::worker_threads(args.threads, todo.len());
    if !args.quiet {
        eprintln!(
            "campaign {} (shard {}/{}): {} samples, {} already done{}, {} to run on {} thread(s)",
            campaign.name,
            shard.index,
            shard.count,
            mine.len(),
            already,
            if plan.redo.is_empty() {
                String::new()
            } else {
                format!(", {} invalid", plan.redo.len())
            },
            todo.len(),
            threads
        );
    }
    let mut display = Display::new(&mine, &todo, threads, args.quiet);
    let outcome = runner.run(&todo, threads, &mut display);
    display.bar.finish_and_clear();
    if let Some(sig) = signal.received() {
        let stopped = Stopped::new(sig, &outcome);
        if outcome.work_left_by_stop() {
            report_failures(&outcome);
            return Err(stopped.into());
        }
        if !args.quiet {
            eprintln!("{stopped}");
        }
    }
    if !args.quiet && !outcome.elsewhere.is_empty() {
        eprintln!(
            "{} sample(s) left to other processes that run (or ran) them",
            outcome.elsewhere.len()
        );
    }
    if !outcome.failures.is_empty() {
        report_failures(&outcome);
        bail!(
            "{} sample(s) failed; re-run the campaign to retry them",
            outcome.failures.len()
        );
    }
    if !args.quiet {
        eprintln!(
            "campaign {}: shard {}/{} complete, results in {}",
            campaign.name,
            shard.index,
            shard.count,
            dir.display()
        );
    }
    Ok(())
}

/// Prints the samples that failed (stderr).
fn report_failures(outcome: &Outcome) {
    for (s, e) in &outcome.failures {
        eprintln!("error: {s} (seed {}): {}", s.seed, e.chain());
    }
}

/// The signals that stop a campaign.
const STOP_SIGNALS: [i32; 2] = [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM];

/// The name of a stop signal.
fn signal_name(signal: i32) -> &'static str {
    match signal {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// Which stop signal has come, if any.
///
/// Contract: the handlers only store flags (which signal; the runner's stop request), so
/// nothing is cut in the middle; the runner reads the request between breaks. A second
/// signal exits the process at once with 128 + its number.
struct StopSignal {
    signal: Arc<AtomicUsize>,
}

impl StopSignal {
    /// Installs the handlers of SIGINT and SIGTERM for the rest of the process; each sets
    /// `stop` and records its signal.
    fn install(stop: Arc<AtomicBool>) -> Result<Self> {
        let signal = Arc::new(AtomicUsize::new(0));
        let once = Arc::new(AtomicBool::new(false));
        for sig in STOP_SIGNALS {
            // In order of registration: a second signal exits, the first only records.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&once))
                .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&once)))
                .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&stop)))
                .and_then(|_| {
                    signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)
                })
                .with_context(|| format!("cannot install the handler of {}", signal_name(sig)))?;
        }
        Ok(Self { signal })
    }

    /// The signal received, if one was.
    fn received(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => i32::try_from(s).ok(),
        }
    }
}

/// A campaign run stopped by a signal: what it saved and what it left.
#[derive(Debug)]
pub struct Stopped {
    /// The signal's number.
    signal: i32,
    /// The samples in progress at the stop.
    stopped: Vec<StoppedSample>,
    /// Samples not started.
    unstarted: usize,
}

impl Stopped {
    fn new(signal: i32, outcome: &Outcome) -> Self {
        Self {
            signal,
            stopped: outcome.stopped.clone(),
            unstarted: outcome.unstarted,
        }
    }

    /// The exit status: 128 + the signal's number, the shell's convention.
    pub fn exit_code(&self) -> u8 {
        u8::try_from(128 + self.signal).unwrap_or(u8::MAX)
    }
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped by {}", signal_name(self.signal))?;
        let (saved, lost): (Vec<_>, Vec<_>) = self.stopped.iter().partition(|s| s.saved);
        let list = |v: &[&StoppedSample]| {
            v.iter()
                .map(|s| format!("{} after {} breaks", s.sample, s.breaks))
                .collect::<Vec<_>>()
                .join("; ")
        };
        if saved.is_empty() {
            write!(f, ": no sample in progress")?;
        } else {
            write!(
                f,
                ": saved the state of {} sample(s) in progress ({})",
                saved.len(),
                list(&saved)
            )?;
        }
        if !lost.is_empty() {
            write!(
                f,
                "; could not save the state of {} ({}): they resume from their last saved state \
                 or the start",
                lost.len(),
                list(&lost)
            )?;
        }
        if self.unstarted > 0 {
            write!(f, "; {} sample(s) not started", self.unstarted)?;
        }
        if saved.is_empty() && lost.is_empty() && self.unstarted == 0 {
            write!(f, "; the selection is complete")
        } else {
            write!(f, "; run the campaign again to resume")
        }
    }
}

impl std::error::Error for Stopped {}

/// Relative cost of a sample of size `l` for the progress bar's ETA (time per sample grows
/// about as L⁷: L³ breaks, each a CG solve of L³ unknowns in O(L) iterations).
fn cost(l: usize) -> u64 {
    (l as u64).saturating_pow(7)
}

/// The progress bar (on a terminal) or the lines (in batch jobs) of a run.
struct Display {
    bar: ProgressBar,
    tally: Tally,
    tty: bool,
    quiet: bool,
    total: usize,
    finished: usize,
    start: Instant,
}

impl Display {
    fn new(selected: &[SampleId], todo: &[SampleId], threads: usize, quiet: bool) -> Self {
        let tty = std::io::stderr().is_terminal();
        let bar = if quiet || !tty {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(todo.iter().map(|s| cost(s.l)).sum());
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar}\n{msg}")
                    .expect("valid template"),
            );
            bar.enable_steady_tick(Duration::from_millis(250));
            bar
        };
        bar.set_message(format!("0/{} samples", todo.len()));
        Self {
            bar,
            tally: Tally::new(selected, todo, threads),
            tty,
            quiet,
            total: todo.len(),
            finished: 0,
            start: Instant::now(),
        }
    }
}

impl Progress for Display {
    fn finished(&mut self, sample: &SampleId, record: &SampleRecord) {
        self.finished += 1;
        self.bar.inc(cost(sample.l));
        let wall = record.provenance.wall_time_s;
        self.tally.finished(sample, wall);
        if !self.quiet && !self.tty {
            let cpu = record
                .provenance
                .cpu_time_s
                .map_or(String::new(), |t| format!(", {t:.2} s CPU"));
            eprintln!(
                "[{}/{}] {sample}: {} breaks, W = {:.4}, {wall:.2} s wall{cpu} · {}",
                self.finished,
                self.total,
                record.summary.broken,
                record.summary.w,
                self.tally.line()
            );
        }
    }

    fn failed(&mut self, sample: &SampleId, error: &CampaignError) {
        self.finished += 1;
        self.bar.inc(cost(sample.l));
        self.tally.failed(sample);
        if !self.quiet {
            let text = error.chain();
            self.bar.suspend(|| eprintln!("failed: {sample}: {text}"));
        }
    }

    fn elsewhere(&mut self, sample: &SampleId, claim: Option<&Claim>) {
        self.finished += 1;
        self.bar.inc(cost(sample.l));
        self.tally.elsewhere(sample);
        if !self.quiet {
            let who = match claim {
                Some(c) => format!("running in another process (claimed by {})", c.holder()),
                None => "finished elsewhere".to_string(),
            };
            self.bar.suspend(|| eprintln!("skipped: {sample}: {who}"));
        }
    }

    fn warning(&mut self, message: &str) {
        if !self.quiet {
            self.bar.suspend(|| eprintln!("warning: {message}"));
        }
    }

    fn resumed(&mut self, at: &Checkpoint) {
        if !self.quiet {
            let line = format!("resumed from its saved state: {at}");
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }

    fn saved(&mut self, at: &Checkpoint) {
        // on a terminal the bar shows the run going; a batch log gets a line per save
        if !self.quiet && !self.tty {
            eprintln!("saved: {at}");
        }
    }

    fn tick(&mut self, breaks: u64) {
        let rate = breaks as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!(
            "{}/{} samples · {rate:.0} breaks/s · {}",
            self.finished,
            self.total,
            self.tally.line()
        ));
    }
}

/// Program version and the workspace's git commit at run time (`-dirty` when the work tree
/// has changes), if git is available.
pub fn git_commit() -> Option<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent()?;
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let commit = String::from_utf8(out.stdout).ok()?.trim().to_string();
    let dirty = std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .is_some_and(|o| o.status.success() && !o.stdout.is_empty());
    Some(if dirty {
        format!("{commit}-dirty")
    } else {
        commit
    })
}
