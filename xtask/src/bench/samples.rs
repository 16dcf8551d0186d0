//! Sections 4–6: real fracture runs — CG iterations along a run, whole-sample throughput,
//! and campaign throughput on one and on all cores.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use fracture::{
    BreakEvent, Control, CriterionKind, Ending, Observer, PreconditionerKind, Progress,
    RunSettings, Silent, Simulation, SolverSettings, ThresholdSet,
};
use lattice::Lattice;

use super::Config;
use super::fixtures::{
    cg_settings_with, default_preconditioner, preconditioner_kinds, preconditioner_label,
};
use super::table::{Align, Table, heading, num, opt_num, ratio};
use super::timing::{median_usize, with_threads};
use campaign::clock::thread_cpu_seconds;

/// Disorders of the fracture runs.
const DISORDERS: [f64; 2] = [2.0, 4.0];
/// Seed of the single sample per (L, D) of sections 4 and 5.
const SAMPLE_SEED: u64 = 1;
/// How often a long run reports progress on stderr.
const PROGRESS_EVERY: Duration = Duration::from_secs(10);

/// Lattice size and disorder of the campaign batch (seeds 1, 2, …).
const CAMPAIGN_L: usize = 8;
const CAMPAIGN_D: f64 = 2.0;

/// A window of the break sequence: breaks `i` (from 1 of `n`) with `lo ≤ i/n ≤ hi`.
#[derive(Debug, Clone, Copy)]
struct Window {
    label: &'static str,
    lo: f64,
    hi: f64,
}

/// The damage windows of section 4: the first 10 % of the breaks, then ±5 % around 25, 50,
/// 75 and 90 %, and the last 5 %.
const WINDOWS: [Window; 6] = [
    Window {
        label: "0–10 %",
        lo: 0.0,
        hi: 0.10,
    },
    Window {
        label: "25 %",
        lo: 0.20,
        hi: 0.30,
    },
    Window {
        label: "50 %",
        lo: 0.45,
        hi: 0.55,
    },
    Window {
        label: "75 %",
        lo: 0.70,
        hi: 0.80,
    },
    Window {
        label: "90 %",
        lo: 0.85,
        hi: 0.95,
    },
    Window {
        label: "100 %",
        lo: 0.95,
        hi: 1.0,
    },
];

impl Window {
    /// The values of the breaks in this window.
    fn select<'a>(&self, per_break: &'a [usize]) -> impl Iterator<Item = usize> + 'a {
        let n = per_break.len() as f64;
        let (lo, hi) = (self.lo, self.hi);
        per_break.iter().enumerate().filter_map(move |(i, &v)| {
            let f = (i + 1) as f64 / n;
            (f >= lo - 1e-12 && f <= hi + 1e-12).then_some(v)
        })
    }
}

/// The model variant of a benchmark run (docs/model.md "Model variants"); the default is the paper's.
#[derive(Debug, Clone, Copy, Default)]
pub struct Model {
    /// Failure criterion.
    pub criterion: CriterionKind,
    /// Edge notch depth (0: none).
    pub notch: usize,
    /// Open or periodic sides.
    pub sides: lattice::Sides,
}

/// One fracture sample as run by the benchmark.
#[derive(Debug, Clone)]
pub struct SampleRecord {
    /// Breaks done.
    pub breaks: usize,
    /// Beams of the lattice.
    pub beams: usize,
    /// Wall time of `Simulation::run` (seconds).
    pub seconds: f64,
    /// CPU time of the thread that ran it (seconds; `None` where it cannot be read): with
    /// one thread per sample, the figure a loaded machine disturbs least.
    pub cpu_seconds: Option<f64>,
    /// CG iterations of each break's solve, decision-check refinements included.
    pub iterations: Vec<usize>,
    /// Whether the cube split (false: stopped by the time budget).
    pub complete: bool,
}

impl SampleRecord {
    pub(super) fn status(&self) -> &'static str {
        if self.complete {
            "complete"
        } else {
            "partial (budget)"
        }
    }
}

/// Identifies a run: size, disorder bits, seed, preconditioner.
type RunKey = (usize, u64, u64, String);

/// Runs shared between sections 4 and 5 (the default-preconditioner runs are the same).
#[derive(Debug, Default)]
pub struct RunCache {
    runs: HashMap<RunKey, SampleRecord>,
}

impl RunCache {
    /// The run of `(l, d, seed)` with preconditioner `kind`, run now unless already done.
    fn get_or_run(
        &mut self,
        l: usize,
        d: f64,
        seed: u64,
        kind: PreconditionerKind,
        config: &Config,
    ) -> Result<SampleRecord> {
        let key = (l, d.to_bits(), seed, preconditioner_label(kind));
        if let Some(r) = self.runs.get(&key) {
            return Ok(r.clone());
        }
        let solver = cg_settings_with(kind, l);
        let r = run_sample(
            l,
            d,
            seed,
            solver,
            Model::default(),
            config,
            &preconditioner_label(kind),
        )?;
        self.runs.insert(key, r.clone());
        Ok(r)
    }
}

/// Records iterations per break, reports progress, and stops the run past its budget.
struct BudgetObserver {
    label: String,
    start: Instant,
    budget: Option<Duration>,
    last_report: Instant,
    iterations: Vec<usize>,
}

impl Observer for BudgetObserver {
    fn on_break(&mut self, event: &BreakEvent, progress: &Progress) -> Control {
        self.iterations.push(event.iterations.unwrap_or(0));
        if self.last_report.elapsed() >= PROGRESS_EVERY {
            self.last_report = Instant::now();
            eprintln!(
                "[bench]     {}: {} breaks, {} intact, {:.0} s",
                self.label,
                progress.broken,
                progress.intact,
                self.start.elapsed().as_secs_f64()
            );
        }
        match self.budget {
            Some(b) if self.start.elapsed() >= b => Control::Stop,
            _ => Control::Continue,
        }
    }
}

/// Threads of one sample in sections 4 and 5: one, as in a campaign (one sample per core)
/// and in the targets; one sample is also not faster on two threads (the fine level
/// of the V-cycle streams the operator only on one, and the parallel sections of a CG
/// iteration are short).
const SAMPLE_THREADS: usize = 1;

/// Runs one sample inside a rayon pool of [`SAMPLE_THREADS`] threads (as the CLI does),
/// timing `Simulation::run`, stopped past `config.budget`.
pub(super) fn run_sample(
    l: usize,
    d: f64,
    seed: u64,
    solver: SolverSettings,
    model: Model,
    config: &Config,
    solver_label: &str,
) -> Result<SampleRecord> {
    let lattice = Lattice::with_sides(l, model.sides)?;
    let thresholds = ThresholdSet::generate(&lattice, d, seed)?;
    let settings = RunSettings {
        solver,
        notch: model.notch,
        sides: model.sides,
        ..RunSettings::for_size(l)
    };
    let label = format!("L={l} D={d} seed={seed} {solver_label}");
    eprintln!("[bench]   sample {label} …");
    let start = Instant::now();
    let mut observer = BudgetObserver {
        label: label.clone(),
        start,
        budget: config.budget,
        last_report: start,
        iterations: Vec::new(),
    };
    let (result, cpu_seconds) = with_threads(SAMPLE_THREADS, || {
        let t0 = thread_cpu_seconds();
        let result = model
            .criterion
            .simulation(&thresholds, settings)
            .and_then(|s| s.run(&mut observer));
        (result, t0.zip(thread_cpu_seconds()).map(|(a, b)| b - a))
    })?;
    let result = result?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "[bench]   sample {label}: {} breaks in {seconds:.1} s",
        result.events.len()
    );
    Ok(SampleRecord {
        breaks: result.events.len(),
        beams: lattice.beam_count(),
        seconds,
        cpu_seconds,
        iterations: observer.iterations,
        complete: result.ending == Ending::Split,
    })
}

/// Section 4: CG iterations per solve along real runs, per preconditioner.
pub fn iterations_section(config: &Config, cache: &mut RunCache) -> Result<String> {
    let mut columns = vec![
        ("L", Align::Right),
        ("D", Align::Right),
        ("preconditioner", Align::Left),
        ("breaks", Align::Right),
        ("status", Align::Left),
        ("ms/break", Align::Right),
        ("mean it./solve", Align::Right),
    ];
    columns.extend(WINDOWS.iter().map(|w| (w.label, Align::Right)));
    let mut table = Table::new(&columns);
    let kinds = preconditioner_kinds();
    for &l in &config.iteration_sizes {
        for d in DISORDERS.iter().rev().copied() {
            for &kind in &kinds {
                let r = cache.get_or_run(l, d, SAMPLE_SEED, kind, config)?;
                let total: usize = r.iterations.iter().sum();
                let mut row = vec![
                    l.to_string(),
                    num(d),
                    preconditioner_label(kind),
                    r.breaks.to_string(),
                    r.status().into(),
                    num(1e3 * r.seconds / r.breaks.max(1) as f64),
                    num(total as f64 / r.breaks.max(1) as f64),
                ];
                row.extend(WINDOWS.iter().map(|w| {
                    let v: Vec<usize> = w.select(&r.iterations).collect();
                    opt_num(median_usize(&v))
                }));
                table.push(row);
            }
        }
    }
    Ok(format!(
        "{}One sample (seed {SAMPLE_SEED}) per (L, D) and preconditioner, run with \
         `fracture::Simulation` and the default CG settings but for the preconditioner \
         (`fracture::default_rel_tol(L)` with the λ decision check, warm start; 1e-8 up to L = 16, \
         `1e-8·(16/L)^2.5` above since 2026-12-19; earlier tables used 1e-8 at every L), in a rayon pool of {} thread. \
         The iterations of a break are those of its solve, decision-check refinements included \
         (`BreakEvent::iterations`). Columns 0–10 % … 100 % give the median iterations per solve \
         over the breaks whose index `i` of `n` satisfies `i/n ∈ [p − 5 %, p + 5 %]` (first \
         window `[0, 10 %]`, last `[95 %, 100 %]`). For a partial run (stopped by the \
         `--max-seconds` budget, {}), `n` is the number of breaks done, so the windows are \
         fractions of the part done, not of the whole run. ms/break = run wall time / breaks.\n\n{}",
        heading("4. CG iterations per solve along a fracture run"),
        SAMPLE_THREADS,
        budget_text(config),
        table.markdown()
    ))
}

/// Section 5: whole-sample time and breaks per second.
pub fn throughput_section(config: &Config, cache: &mut RunCache) -> Result<String> {
    let Some(kind) = default_preconditioner() else {
        return Ok(format!(
            "{}The default solver is not CG; nothing to measure.\n",
            heading("5. Whole samples")
        ));
    };
    let mut table = Table::new(&[
        ("L", Align::Right),
        ("D", Align::Right),
        ("beams", Align::Right),
        ("breaks", Align::Right),
        ("status", Align::Left),
        ("wall (s)", Align::Right),
        ("breaks/s", Align::Right),
        ("ms/break", Align::Right),
        ("mean CG it./break", Align::Right),
    ]);
    for &l in &config.sample_sizes {
        for d in DISORDERS {
            let r = cache.get_or_run(l, d, SAMPLE_SEED, kind, config)?;
            let total: usize = r.iterations.iter().sum();
            table.push(vec![
                l.to_string(),
                num(d),
                r.beams.to_string(),
                r.breaks.to_string(),
                r.status().into(),
                num(r.seconds),
                num(r.breaks as f64 / r.seconds),
                num(1e3 * r.seconds / r.breaks.max(1) as f64),
                num(total as f64 / r.breaks.max(1) as f64),
            ]);
        }
    }
    Ok(format!(
        "{}One sample (seed {SAMPLE_SEED}) per (L, D) with the default run settings \
         (preconditioner {}), in a rayon pool of {} thread; wall time of `Simulation::run` \
         (runs are shared with section 4 where both ran). A sample that exceeds the budget \
         ({}) is stopped through its observer and reported as partial: breaks/s is then over \
         the part done (early breaks are not representative of the whole run).\n\n{}",
        heading("5. Whole samples"),
        preconditioner_label(kind),
        SAMPLE_THREADS,
        budget_text(config),
        table.markdown()
    ))
}

fn budget_text(config: &Config) -> String {
    config.budget.map_or("none".into(), |b| {
        format!("{} s per sample", b.as_secs_f64())
    })
}

/// Section 6: a fixed batch of independent samples on one core and on all cores.
pub fn campaign_section(config: &Config) -> Result<String> {
    let seeds: Vec<u64> = (1..=config.campaign_samples).collect();
    let mut layouts = vec![(1, 1)];
    if config.threads > 1 {
        layouts.push((config.threads, 1));
        layouts.push((1, config.threads));
    }
    let mut table = Table::new(&[
        ("samples at a time", Align::Right),
        ("threads per sample", Align::Right),
        ("cores used", Align::Right),
        ("wall (s)", Align::Right),
        ("samples/s", Align::Right),
        ("× one core", Align::Right),
    ]);
    let mut base = f64::NAN;
    for (workers, threads) in layouts {
        eprintln!("[bench]   campaign: {workers} sample(s) at a time × {threads} thread(s)");
        let seconds = campaign(&seeds, workers, threads)?;
        let rate = seeds.len() as f64 / seconds;
        if workers == 1 && threads == 1 {
            base = rate;
        }
        table.push(vec![
            workers.to_string(),
            threads.to_string(),
            (workers * threads).to_string(),
            num(seconds),
            num(rate),
            ratio(rate / base),
        ]);
    }
    Ok(format!(
        "{}A batch of {} independent samples (L = {CAMPAIGN_L}, D = {CAMPAIGN_D}, seeds 1–{}, \
         default run settings). \"samples at a time\" worker threads each take the next seed and \
         run it inside their own rayon pool of \"threads per sample\" threads; the last row runs \
         the samples one after another with the in-sample parallelism instead.\n\n{}",
        heading("6. Campaign throughput"),
        seeds.len(),
        seeds.len(),
        table.markdown()
    ))
}

/// Wall seconds to run every seed with `workers` concurrent samples of `threads` threads.
fn campaign(seeds: &[u64], workers: usize, threads: usize) -> Result<f64> {
    let lattice = Lattice::new(CAMPAIGN_L)?;
    let next = AtomicUsize::new(0);
    let start = Instant::now();
    std::thread::scope(|scope| -> Result<()> {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| -> Result<()> {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&seed) = seeds.get(i) else {
                            return Ok(());
                        };
                        let thresholds = ThresholdSet::generate(&lattice, CAMPAIGN_D, seed)?;
                        with_threads(threads, || -> Result<()> {
                            Simulation::new(&thresholds, RunSettings::for_size(CAMPAIGN_L))?
                                .run(&mut Silent)?;
                            Ok(())
                        })??;
                    }
                })
            })
            .collect();
        for h in handles {
            h.join()
                .map_err(|_| anyhow!("a campaign worker panicked"))??;
        }
        Ok(())
    })?;
    Ok(start.elapsed().as_secs_f64())
}
