//! `cargo xtask campaign FILE [--out DIR] [--shard I/N] [--threads N] [--quiet]`: many samples
//! over disorders and sizes, resumable, shardable, bit-reproducible.
//!
//! - The campaign file format, the compatibility hash, the seed rule and the shard rule are
//!   documented in [`spec`]; the results layout and the atomic-write rules in [`store`].
//! - Default output directory: `runs/campaigns/NAME` (relative to the current directory).
//! - Samples run in parallel, one whole sample per worker thread, each worker with its own
//!   one-thread rayon pool: the breaking loop of a sample never crosses threads, so results
//!   are bit-identical for any `--threads` (default: the available cores), and throughput
//!   scales with the cores. The largest samples are started first to shorten the tail.
//! - Resume: a sample whose result file is finished (see [`store::check_sample`]) is skipped;
//!   corrupt or foreign files and temporary leftovers of a killed run are redone. A sample in
//!   progress saves its state every ten minutes, and a stopped sample continues from it, with
//!   the same result bit for bit ([`partial`]). The first run writes `DIR/campaign.json`; a
//!   later run whose campaign hash differs (other base seed, solver settings, beam constants,
//!   criterion) is refused, while growing `samples`, `sizes` or `disorders` is accepted and
//!   the manifest updated.
//! - A progress bar on stderr shows samples done/total, breaks per second, the samples done of
//!   planned per (D, L) and the time left, estimated from this run's measured time per sample
//!   at each size ([`tally`]); when stderr is not a terminal (batch jobs) one line per
//!   finished sample is printed instead, with the same tally.
//!   `--quiet` prints nothing but errors.
//! - `--status` runs nothing and writes nothing: it prints what the results directory holds of
//!   the selected samples and the CPU time left ([`status`]).
//! - A sample that fails (solver error) is reported and left missing; the other samples go on
//!   and the command then fails, so a re-run retries it.
//! - Test hook: with the environment variable [`ABORT_AFTER_ENV`] set to `N`, the process
//!   aborts (no cleanup, like a kill) right after its `N`-th sample file is written, so that
//!   resuming after a kill can be tested at a known point.

/// The environment variable of the abort test hook (module docs).
pub const ABORT_AFTER_ENV: &str = "XTASK_CAMPAIGN_ABORT_AFTER";

pub mod clock;
pub mod partial;
pub mod spec;
mod status;
pub mod store;
mod tally;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail, ensure};
use fracture::{BreakEvent, Control, Ending, Progress, RunSettings, SampleSummary, ThresholdSet};
use indicatif::{ProgressBar, ProgressStyle};
use lattice::Lattice;

use spec::{Campaign, SampleId, Shard};
use store::{FileState, Manifest, Provenance, SAMPLE_FORMAT, SampleRecord};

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
    /// Run nothing: print the samples done and left per (D, L) of this selection (--shard,
    /// --min-size, --max-size) and the CPU time they took and are estimated to take; writes
    /// nothing.
    #[arg(long)]
    pub status: bool,
    /// No progress bar or messages.
    #[arg(long)]
    pub quiet: bool,
}

/// Everything a worker needs to run and record a sample.
struct RunContext {
    campaign: Campaign,
    hash: String,
    dir: PathBuf,
    git_commit: Option<String>,
    host: Option<String>,
    quiet: bool,
}

/// What a worker reports back.
enum Message {
    Done {
        sample: SampleId,
        breaks: usize,
        wall: f64,
    },
    Failed {
        sample: SampleId,
        error: anyhow::Error,
    },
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
    if !args.quiet {
        warn_loose_tolerance(&campaign);
    }
    if let (Some(min), Some(max)) = (args.min_size, args.max_size) {
        ensure!(
            min <= max,
            "--min-size {min} is above --max-size {max}: no size would run"
        );
    }
    let hash = campaign.hash();
    let mut mine = shard.select(&campaign.samples());
    mine.retain(|s| args.min_size.is_none_or(|min| s.l >= min));
    mine.retain(|s| args.max_size.is_none_or(|max| s.l <= max));
    if args.status {
        manifest_update(&campaign, &args.file, &dir)?;
        print!("{}", status::status(&campaign, &dir, &mine, &hash));
        return Ok(());
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    if let Some(manifest) = manifest_update(&campaign, &args.file, &dir)? {
        let text = serde_json::to_string_pretty(&manifest)?;
        store::write_atomic(&dir.join(store::MANIFEST_FILE), text.as_bytes())?;
    }

    // What is left to do in this shard.
    let (mut todo, mut redone, mut leftovers) = (Vec::new(), 0usize, 0usize);
    for s in &mine {
        let path = store::sample_path(&dir, s);
        if let Some(parent) = path.parent() {
            leftovers += store::remove_leftovers(parent, &store::sample_file_name(s.index));
            if let Some(state) = partial::state_path(&dir, s).file_name() {
                leftovers += store::remove_leftovers(parent, &state.to_string_lossy());
            }
        }
        match store::check_sample(&path, s, &hash, &campaign.compat) {
            FileState::Done(_) => {}
            FileState::Missing => todo.push(*s),
            FileState::Invalid(why) => {
                if !args.quiet {
                    eprintln!("redoing {}: {why}", path.display());
                }
                redone += 1;
                todo.push(*s);
            }
        }
    }
    let already = mine.len() - todo.len();
    if !args.quiet && leftovers > 0 {
        eprintln!("removed {leftovers} temporary file(s) left by an interrupted run");
    }
    // Largest first (stable, so the order is still deterministic) to shorten the tail.
    todo.sort_by_key(|s| std::cmp::Reverse(s.l));

    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(todo.len().max(1));
    let ctx = RunContext {
        campaign,
        hash,
        dir: dir.clone(),
        git_commit: store::git_commit(),
        host: store::host_name(),
        quiet: args.quiet,
    };
    let label = format!(
        "campaign {} (shard {}/{}): {} samples, {} already done{}, {} to run on {} thread(s)",
        ctx.campaign.name,
        shard.index,
        shard.count,
        mine.len(),
        already,
        if redone > 0 {
            format!(", {redone} invalid")
        } else {
            String::new()
        },
        todo.len(),
        threads
    );
    if !args.quiet {
        eprintln!("{label}");
    }
    let failures = execute(&ctx, &mine, &todo, threads, args.quiet)?;
    if !failures.is_empty() {
        for (s, e) in &failures {
            eprintln!(
                "error: D = {} L = {} sample {} (seed {}): {e:#}",
                s.d, s.l, s.index, s.seed
            );
        }
        bail!(
            "{} sample(s) failed; re-run the campaign to retry them",
            failures.len()
        );
    }
    if !args.quiet {
        eprintln!(
            "campaign {}: shard {}/{} complete, results in {}",
            ctx.campaign.name,
            shard.index,
            shard.count,
            dir.display()
        );
    }
    Ok(())
}

/// The manifest `DIR/campaign.json` should hold, when it differs from the stored one (none
/// yet, or a grown campaign); refuses a directory that holds an incompatible campaign.
fn manifest_update(campaign: &Campaign, file: &Path, dir: &Path) -> Result<Option<Manifest>> {
    let new = Manifest::of(campaign, file);
    if let Some(old) = Manifest::read(dir)? {
        if old.hash != new.hash {
            let diffs = old.compat.differences(&new.compat).join("; ");
            bail!(
                "{} holds results of campaign `{}` (hash {}), which are incompatible with {} \
                 (hash {}): {}. Mixing them would combine samples computed with different \
                 physics. Use another --out directory, or restore the campaign file. (Growing \
                 samples, sizes or disorders is allowed; base_seed, [solver] and [params] are not.)",
                dir.display(),
                old.name,
                &old.hash[..12],
                file.display(),
                &new.hash[..12],
                if diffs.is_empty() {
                    "format differs".to_string()
                } else {
                    format!("stored vs now: {diffs}")
                }
            );
        }
        if old == new {
            return Ok(None);
        }
    }
    Ok(Some(new))
}

/// Relative cost of a sample of size `l` for the progress bar's ETA (time per sample grows
/// about as L⁷: L³ breaks, each a CG solve of L³ unknowns in O(L) iterations).
fn cost(l: usize) -> u64 {
    (l as u64).saturating_pow(7)
}

/// Runs the samples on `threads` workers; returns the failures.
fn execute(
    ctx: &RunContext,
    selected: &[SampleId],
    todo: &[SampleId],
    threads: usize,
    quiet: bool,
) -> Result<Vec<(SampleId, anyhow::Error)>> {
    let next = AtomicUsize::new(0);
    let breaks = AtomicU64::new(0);
    let written = AtomicUsize::new(0);
    let abort_after: Option<usize> = std::env::var(ABORT_AFTER_ENV)
        .ok()
        .and_then(|v| v.parse().ok());
    let (tx, rx) = mpsc::channel::<Message>();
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
    let start = Instant::now();
    let mut failures = Vec::new();
    let mut tally = tally::Tally::new(selected, todo, threads);
    std::thread::scope(|scope| -> Result<()> {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, breaks, written) = (&next, &breaks, &written);
            scope.spawn(move || {
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
                    Ok(p) => p,
                    Err(e) => {
                        if let Some(&sample) = todo.get(next.fetch_add(1, Ordering::SeqCst)) {
                            let _ = tx.send(Message::Failed {
                                sample,
                                error: e.into(),
                            });
                        }
                        return;
                    }
                };
                while let Some(&sample) = todo.get(next.fetch_add(1, Ordering::SeqCst)) {
                    let msg = match run_sample(ctx, &sample, &pool, breaks) {
                        Ok(r) => {
                            let count = written.fetch_add(1, Ordering::SeqCst) + 1;
                            if abort_after == Some(count) {
                                std::process::abort();
                            }
                            Message::Done {
                                sample,
                                breaks: r.summary.broken,
                                wall: r.provenance.wall_time_s,
                            }
                        }
                        Err(error) => Message::Failed { sample, error },
                    };
                    if tx.send(msg).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut finished = 0usize;
        bar.set_message(format!("0/{} samples", todo.len()));
        loop {
            match rx.recv_timeout(Duration::from_millis(250)) {
                Ok(Message::Done {
                    sample,
                    breaks: b,
                    wall,
                }) => {
                    finished += 1;
                    bar.inc(cost(sample.l));
                    tally.finished(&sample, wall);
                    if !quiet && !tty {
                        eprintln!(
                            "[{finished}/{}] D = {} L = {} sample {}: {b} breaks, {wall:.2} s · {}",
                            todo.len(),
                            sample.d,
                            sample.l,
                            sample.index,
                            tally.line()
                        );
                    }
                }
                Ok(Message::Failed { sample, error }) => {
                    finished += 1;
                    bar.inc(cost(sample.l));
                    tally.failed(&sample);
                    if !quiet {
                        bar.suspend(|| {
                            eprintln!(
                                "failed: D = {} L = {} sample {}: {error:#}",
                                sample.d, sample.l, sample.index
                            )
                        });
                    }
                    failures.push((sample, error));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            let rate =
                breaks.load(Ordering::Relaxed) as f64 / start.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!(
                "{finished}/{} samples · {rate:.0} breaks/s · {}",
                todo.len(),
                tally.line()
            ));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(failures)
}

/// Runs one sample on a one-thread pool and writes its record atomically.
fn run_sample(
    ctx: &RunContext,
    s: &SampleId,
    pool: &rayon::ThreadPool,
    breaks: &AtomicU64,
) -> Result<SampleRecord> {
    let compat = &ctx.campaign.compat;
    let lattice = Lattice::with_sides(s.l, compat.sides)?;
    let thresholds = ThresholdSet::generate(&lattice, s.d, s.seed)?;
    let settings = RunSettings {
        params: compat.params,
        solver: compat.solver,
        notch: compat.notch,
        sides: compat.sides,
    };
    let criterion = compat.criterion_kind()?;
    let simulation = criterion.simulation(&thresholds, settings)?;
    let state_file = partial::state_path(&ctx.dir, s);
    let saved = partial::load(&state_file, s, &ctx.hash).unwrap_or_else(|e| {
        if !ctx.quiet {
            eprintln!("warning: {e:#}; the sample runs from the start");
        }
        None
    });
    let clock = Instant::now();
    let mut observer = SampleObserver {
        breaks,
        iterations: saved.as_ref().map_or(0, |p| p.solver_iterations),
        recoveries: saved.as_ref().map_or(0, |p| p.solver_recoveries),
        saver: Saver {
            ctx,
            sample: *s,
            path: &state_file,
            every: std::env::var(partial::SAVE_EVERY_ENV)
                .ok()
                .and_then(|v| v.parse().ok()),
            abort_after: std::env::var(partial::ABORT_AFTER_SAVES_ENV)
                .ok()
                .and_then(|v| v.parse().ok()),
            saves: 0,
            clock,
            last: clock,
            cpu_start: None,
            before: saved
                .as_ref()
                .map_or((0.0, Some(0.0)), |p| (p.wall_time_s, p.cpu_time_s)),
        },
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
    ensure!(
        result.ending == Ending::Split,
        "the run stopped before the cube split"
    );
    let summary = SampleSummary::new(
        &thresholds,
        &result,
        compat.params,
        compat.solver,
        criterion.name(),
    )
    .context("a split run has a summary")?
    .with_notch(compat.notch);
    let record = SampleRecord {
        format: SAMPLE_FORMAT.into(),
        campaign: ctx.campaign.name.clone(),
        campaign_hash: ctx.hash.clone(),
        d: s.d,
        l: s.l,
        index: s.index,
        seed: s.seed,
        provenance: Provenance {
            version: env!("CARGO_PKG_VERSION").into(),
            git_commit: ctx.git_commit.clone(),
            wall_time_s: wall,
            cpu_time_s: cpu,
            threads: 1,
            solver_iterations: iterations,
            solver_recoveries: recoveries,
            host: ctx.host.clone(),
            finished_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        },
        summary,
    };
    let text = serde_json::to_string_pretty(&record)?;
    store::write_atomic(&store::sample_path(&ctx.dir, s), text.as_bytes())?;
    if let Err(e) = std::fs::remove_file(&state_file)
        && e.kind() != std::io::ErrorKind::NotFound
    {
        return Err(e).with_context(|| format!("cannot remove {}", state_file.display()));
    }
    Ok(record)
}

/// Counts a sample's breaks and iterations and saves its state now and then
/// ([`partial`]).
struct SampleObserver<'a> {
    breaks: &'a AtomicU64,
    iterations: u64,
    recoveries: u64,
    saver: Saver<'a>,
}

/// When and where a sample's state is saved, and what its earlier parts cost.
struct Saver<'a> {
    ctx: &'a RunContext,
    sample: SampleId,
    path: &'a Path,
    /// Test hook: save every this many breaks instead of by time.
    every: Option<usize>,
    /// Test hook: abort after this many saves.
    abort_after: Option<usize>,
    saves: usize,
    clock: Instant,
    last: Instant,
    /// Thread CPU time when this part started (the pool thread's).
    cpu_start: Option<f64>,
    /// Wall and CPU time of the earlier parts.
    before: (f64, Option<f64>),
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
    fn on_break(&mut self, e: &BreakEvent, p: &Progress) -> Control {
        self.breaks.fetch_add(1, Ordering::Relaxed);
        self.iterations += p.iterations as u64;
        self.recoveries += u64::from(e.recovery.is_some());
        Control::Continue
    }

    fn wants_state(&mut self, p: &Progress) -> bool {
        match self.saver.every {
            Some(n) => n > 0 && p.broken.is_multiple_of(n),
            None => self.saver.last.elapsed() >= partial::SAVE_INTERVAL,
        }
    }

    fn on_state(&mut self, events: &[BreakEvent], displacement: &[f64]) {
        let v = &mut self.saver;
        let (wall, cpu) = v.spent();
        let saved = partial::SavedState {
            format: partial::STATE_FORMAT.into(),
            campaign_hash: v.ctx.hash.clone(),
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
        if let Err(e) = partial::save(v.path, &saved)
            && !v.ctx.quiet
        {
            eprintln!("warning: {e:#}");
        }
        v.last = Instant::now();
        v.saves += 1;
        if v.abort_after == Some(v.saves) {
            std::process::abort();
        }
    }
}
