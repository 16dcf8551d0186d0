//! `cargo xtask bench`: machine, operator, solver and whole-sample benchmarks.
//!
//! Prints a report and writes it as Markdown (default `target/bench/benchmarks.md`; the
//! curated log `docs/benchmarks.md` takes its tables by hand, with the host's state and the
//! decision they led to, so a run never overwrites it unless `--out` names it). Every speed in
//! the report is measured in this run; ratios compare figures measured in the same run on the
//! same machine. Sections (select with `--sections`):
//!
//! 1. machine: STREAM-like triad bandwidth, one thread and all threads;
//! 2. operator apply: assembled CSR against the matrix-free [`beam_fem::LatticeOperator`];
//! 3. conjugate gradients from a cold start: time per iteration, iterations to 1e-8;
//! 4. CG iterations per solve along real fracture runs, per preconditioner;
//! 5. whole-sample time and breaks per second;
//! 6. campaign throughput on one core and on all cores;
//! 7. cost of the connectivity check after a break, against one operator apply;
//! 8. the model variants (criteria, notch) against the paper's model, per break;
//! 9. whole samples of this build against a baseline binary (`--baseline`), alternated
//!    (not in the default set).

mod baseline;
mod cg;
mod connectivity;
mod fixtures;
mod machine;
mod operator;
mod samples;
mod table;
mod timing;
mod variants;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};

use self::samples::RunCache;
use self::timing::Timer;

/// Arguments of `cargo xtask bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Small sizes and few repetitions (about a minute in all).
    #[arg(long)]
    pub quick: bool,
    /// Add L = 24 and 32 to the whole-sample benchmark (section 5); may take very long.
    #[arg(long)]
    pub full: bool,
    /// Lattice sizes for sections 2–5, replacing each section's own list.
    #[arg(long, value_delimiter = ',')]
    pub sizes: Option<Vec<usize>>,
    /// Lattice sizes of the fracture runs of sections 4–5 only (overrides `--sizes` there).
    #[arg(long, value_delimiter = ',')]
    pub run_sizes: Option<Vec<usize>>,
    /// Sections to run (1 machine, 2 operator, 3 CG, 4 iterations vs damage, 5 samples,
    /// 6 campaign, 7 connectivity, 8 model variants, 9 against `--baseline`; 9 is not in the
    /// default set).
    #[arg(long, value_delimiter = ',', default_values_t = [1, 2, 3, 4, 5, 6, 7, 8])]
    pub sections: Vec<u8>,
    /// Section 9: the baseline `beamfrac` binary to compare this build with (built from any
    /// commit, e.g. in a `git worktree`).
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// Section 9: alternated pairs of runs per size (default 3).
    #[arg(long, default_value_t = 3)]
    pub pairs: usize,
    /// Where to write the Markdown report [default: target/bench/benchmarks.md in the
    /// workspace root; `docs/benchmarks.md` is the curated log, written only when named here].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Wall-clock budget per fracture sample in seconds (sections 4 and 5): a sample that
    /// runs longer is stopped and reported as partial; 0 = no budget. Default: 10 (quick) or 300.
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Timed repetitions per measurement (the median is reported). Default: 3 (quick) or 7.
    #[arg(long)]
    pub reps: Option<usize>,
    /// Samples in the campaign-throughput batch (section 6). Default: 4 (quick) or 8.
    #[arg(long)]
    pub campaign_samples: Option<u64>,
}

/// Everything the sections need to know, resolved from the arguments.
#[derive(Debug, Clone)]
pub struct Config {
    /// Whether `--quick` was given.
    pub quick: bool,
    /// Timing policy of the micro-benchmarks.
    pub timer: Timer,
    /// Sizes of section 2 (operator apply) and 3 (CG).
    pub kernel_sizes: Vec<usize>,
    /// Sizes of section 4 (iterations along a run).
    pub iteration_sizes: Vec<usize>,
    /// Sizes of section 5 (whole samples).
    pub sample_sizes: Vec<usize>,
    /// Per-sample wall-clock budget of sections 4–5.
    pub budget: Option<Duration>,
    /// Threads of the "all threads" measurements.
    pub threads: usize,
    /// Size of the campaign batch of section 6.
    pub campaign_samples: u64,
}

impl Config {
    /// 1 and, when there are more, all threads.
    pub fn thread_counts(&self) -> Vec<usize> {
        if self.threads > 1 {
            vec![1, self.threads]
        } else {
            vec![1]
        }
    }

    fn from_args(args: &BenchArgs) -> Result<Self> {
        let quick = args.quick;
        let pick = |quick_sizes: &[usize], default: &[usize]| -> Vec<usize> {
            match &args.sizes {
                Some(s) => s.clone(),
                None if quick => quick_sizes.to_vec(),
                None => default.to_vec(),
            }
        };
        let mut sample_sizes = pick(&[8, 12], &[8, 12, 16]);
        if args.full && args.sizes.is_none() {
            sample_sizes.extend([24, 32]);
        }
        let (mut iteration_sizes, mut sample_sizes) = (pick(&[8], &[8, 12, 16]), sample_sizes);
        if let Some(s) = &args.run_sizes {
            iteration_sizes = s.clone();
            sample_sizes = s.clone();
        }
        if let Some(bad) = args
            .sizes
            .iter()
            .chain(&args.run_sizes)
            .flatten()
            .find(|&&l| l < 3)
        {
            bail!("--sizes: L = {bad} is too small (need L ≥ 3)");
        }
        let seconds = args.max_seconds.unwrap_or(if quick { 10.0 } else { 300.0 });
        if !(seconds.is_finite() && seconds >= 0.0) {
            bail!("--max-seconds must be a non-negative number of seconds");
        }
        let reps = args.reps.unwrap_or(if quick { 3 } else { 7 });
        if reps == 0 {
            bail!("--reps must be at least 1");
        }
        let campaign_samples = args.campaign_samples.unwrap_or(if quick { 4 } else { 8 });
        if campaign_samples == 0 {
            bail!("--campaign-samples must be at least 1");
        }
        Ok(Self {
            quick,
            timer: if quick {
                Timer::quick(reps)
            } else {
                Timer::thorough(reps)
            },
            kernel_sizes: pick(&[8, 16], &[8, 16, 24, 32]),
            iteration_sizes,
            sample_sizes,
            budget: (seconds > 0.0).then(|| Duration::from_secs_f64(seconds)),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            campaign_samples,
        })
    }
}

/// Runs the selected sections, prints the report and writes it to `args.out`.
pub fn run(args: BenchArgs) -> Result<()> {
    let config = Config::from_args(&args)?;
    let sections: BTreeSet<u8> = args.sections.iter().copied().collect();
    if let Some(bad) = sections.iter().find(|&&s| !(1..=9).contains(&s)) {
        bail!("--sections: there is no section {bad} (sections are 1 to 9)");
    }
    let baseline = match (sections.contains(&9), &args.baseline) {
        (true, None) => {
            bail!("--sections 9 needs --baseline BIN (a beamfrac binary to compare with)")
        }
        (false, Some(_)) => bail!("--baseline is used by section 9 only: add 9 to --sections"),
        (true, Some(b)) if !b.is_file() => bail!("--baseline {}: no such file", b.display()),
        _ => args.baseline.clone(),
    };
    if args.pairs == 0 {
        bail!("--pairs must be at least 1");
    }
    let clock = Instant::now();
    let mut report = machine::header(&config)?;
    println!("{report}");
    let mut cache = RunCache::default();
    for &s in &sections {
        eprintln!("[bench] section {s} …");
        let started = Instant::now();
        let text = match s {
            1 => machine::section(&config)?,
            2 => operator::section(&config)?,
            3 => cg::section(&config)?,
            4 => samples::iterations_section(&config, &mut cache)?,
            5 => samples::throughput_section(&config, &mut cache)?,
            6 => samples::campaign_section(&config)?,
            7 => connectivity::section(&config)?,
            8 => variants::section(&config)?,
            9 => baseline::section(
                &config,
                baseline.as_deref().expect("checked above"),
                args.pairs,
            )?,
            _ => unreachable!("checked above"),
        };
        eprintln!(
            "[bench] section {s} done in {:.1} s",
            started.elapsed().as_secs_f64()
        );
        println!("{text}");
        report.push_str(&text);
    }
    report.push_str(&format!(
        "\n---\nTotal benchmark time: {:.1} s. Load average at the end: {}.\n",
        clock.elapsed().as_secs_f64(),
        machine::load_average()
    ));
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("target/bench/benchmarks.md"));
    write_report(&out, &report)?;
    eprintln!("[bench] report written to {}", out.display());
    Ok(())
}

/// The workspace root (the parent of this crate's folder).
pub fn workspace_root() -> PathBuf {
    let xtask = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    xtask.parent().map_or(xtask.clone(), PathBuf::from)
}

/// Writes the report, creating its folder if missing.
fn write_report(path: &std::path::Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}
