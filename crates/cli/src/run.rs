//! `beamfrac run`.

use std::io::Write;

use anyhow::{Context, Result, bail};
use fracture::{
    AnySimulation, CriterionKind, Ending, FractureError, PreconditionerKind, RunResult,
    RunSettings, SampleSummary, SolverSettings, ThresholdSet, default_rel_tol,
};
use lattice::Lattice;

use crate::args::{PreconditionerChoice, RunArgs, SolverChoice};
use crate::dir_claim;
use crate::output::{
    AtomicFile, EVENTS_FILE, SUMMARY_FILE, THRESHOLDS_FILE, event_line, prepare_dir, summary_bytes,
    write_atomic,
};
use crate::progress::{Observed, RunObserver};
use crate::saved_run::{SavedRun, StateSaver, state_path};
use crate::stop::{Interrupted, StopSignal};
use campaign::store::claim::ClaimGuard;

/// Default size, disorder and seed when neither flags nor a thresholds file give them (the
/// `--help` texts of `RunArgs` name them: keep the two equal).
const DEFAULT_SIZE: usize = 8;
const DEFAULT_DISORDER: f64 = 2.0;
const DEFAULT_SEED: u64 = 1;

fn thresholds(args: &RunArgs) -> Result<ThresholdSet> {
    if let Some(path) = &args.thresholds {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let set =
            ThresholdSet::from_json(&text).with_context(|| format!("in {}", path.display()))?;
        let l = set.lattice().size();
        if args.size.is_some_and(|s| s != l) {
            bail!(
                "--size {} contradicts the thresholds file (L = {l})",
                args.size.unwrap_or(0)
            );
        }
        if args.disorder.is_some_and(|d| d != set.disorder()) {
            bail!(
                "--disorder contradicts the thresholds file (D = {})",
                set.disorder()
            );
        }
        if args.seed.is_some_and(|s| s != set.seed()) {
            bail!(
                "--seed contradicts the thresholds file (seed = {})",
                set.seed()
            );
        }
        let sides = set.lattice().sides();
        if let Some(asked) = args.sides.filter(|&s| s != sides) {
            bail!(
                "--sides {asked} contradicts {} (a lattice with {sides} sides)",
                path.display()
            );
        }
        let geometry = set.lattice().geometry();
        if let Some(asked) = args.geometry.filter(|&g| g != geometry) {
            bail!(
                "--geometry {asked} contradicts {} (a lattice cut to a {geometry})",
                path.display()
            );
        }
        return Ok(set);
    }
    let l = args.size.unwrap_or(DEFAULT_SIZE);
    if l < 3 {
        bail!(
            "--size {l} is too small: need L ≥ 3, so that free nodes lie between the clamped planes"
        );
    }
    let d = args.disorder.unwrap_or(DEFAULT_DISORDER);
    if !d.is_finite() {
        bail!("--disorder must be a finite number, not {d}");
    }
    let lattice = Lattice::with_geometry(
        l,
        args.sides.unwrap_or_default(),
        args.geometry.unwrap_or_default(),
    )?;
    Ok(ThresholdSet::generate(
        &lattice,
        d,
        args.seed.unwrap_or(DEFAULT_SEED),
    )?)
}

fn solver_settings(args: &RunArgs, l: usize) -> SolverSettings {
    match args.solver {
        SolverChoice::Direct => SolverSettings::Direct,
        SolverChoice::Cg => SolverSettings::Cg {
            preconditioner: match args.preconditioner {
                PreconditionerChoice::Jacobi => PreconditionerKind::Jacobi,
                PreconditionerChoice::BlockJacobi => PreconditionerKind::BlockJacobi,
                PreconditionerChoice::Amg => PreconditionerKind::Amg,
            },
            rel_tol: args.tol.unwrap_or_else(|| default_rel_tol(l)),
            lambda_tol: args.lambda_tol.0,
            max_iter: args.max_iter,
        },
    }
}

/// Threads of one sample when `--threads` is not given: one. On one thread the multigrid's
/// fine level streams the matrix-free product into the smoother (one pass over the vectors);
/// several threads do not stream and wait for each other in the ~30 short parallel sections
/// of every CG iteration, so one sample on two threads was measured slower than on one at
/// every size tried (`docs/benchmarks.md` 5c and 8). A second core pays as a
/// second sample (`cargo xtask campaign`).
pub const DEFAULT_THREADS: usize = 1;

/// A run's inputs checked and made concrete: its thresholds, settings, criterion and threads.
///
/// Everything `beamfrac run` refuses about its arguments (sizes, disorders, seeds, contradictions
/// with a thresholds file, a criterion that needs thresholds the file lacks) is refused here,
/// before anything is written; the Python package plans its runs with it too.
pub struct RunPlan {
    /// The beams' thresholds (drawn, or replayed from `--thresholds`).
    pub thresholds: ThresholdSet,
    /// Solver, notch and sides.
    pub settings: RunSettings,
    /// The failure criterion.
    pub criterion: CriterionKind,
    /// Worker threads of the sample.
    pub threads: usize,
    /// The thresholds file replayed, if any (named in errors).
    thresholds_file: Option<std::path::PathBuf>,
}

impl RunPlan {
    /// Checks `args` and draws (or reads) the thresholds.
    pub fn of(args: &RunArgs) -> Result<Self> {
        if args.resume {
            bail!(
                "--resume continues a run saved in an output directory: that is `beamfrac run \
                 --out DIR --resume`, not a new run"
            );
        }
        if args.threads == Some(0) {
            bail!("--threads must be at least 1");
        }
        let thresholds = thresholds(args)?;
        let settings = RunSettings {
            solver: solver_settings(args, thresholds.lattice().size()),
            notch: args.notch,
            sides: thresholds.lattice().sides(),
            ..RunSettings::default()
        };
        let plan = Self {
            thresholds,
            settings,
            criterion: args.criterion,
            threads: args.threads.unwrap_or(DEFAULT_THREADS),
            thresholds_file: args.thresholds.clone(),
        };
        // the criterion's and the notch's checks, before anything is written
        plan.simulation()?;
        Ok(plan)
    }

    /// The plan of the run saved in `dir`: the thresholds of its `thresholds.json`
    /// (`thresholds_json`, checked against the state by [`SavedRun::load`]), the saved
    /// settings and criterion, and the threads of `args`.
    pub fn resumed(args: &RunArgs, saved: &SavedRun, thresholds_json: &[u8]) -> Result<Self> {
        let path = args.out.join(THRESHOLDS_FILE);
        let text = std::str::from_utf8(thresholds_json)
            .with_context(|| format!("{} is not text", path.display()))?;
        let thresholds =
            ThresholdSet::from_json(text).with_context(|| format!("in {}", path.display()))?;
        let plan = Self {
            thresholds,
            settings: saved.settings,
            criterion: saved.criterion()?,
            threads: args.threads.unwrap_or(DEFAULT_THREADS),
            thresholds_file: Some(path),
        };
        plan.simulation()?;
        Ok(plan)
    }

    /// The breaking loop of this run (its checks' errors name the thresholds file).
    pub fn simulation(&self) -> Result<AnySimulation<'_>> {
        self.criterion
            .simulation(&self.thresholds, self.settings)
            .map_err(|e| match (&e, &self.thresholds_file) {
                (FractureError::MissingShearTorsion(_), Some(path)) => {
                    anyhow::Error::new(e).context(format!("in {}", path.display()))
                }
                _ => e.into(),
            })
    }

    /// The worker threads the run executes in (inside the pool, so that with one thread no
    /// work crosses threads).
    pub fn pool(&self) -> Result<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .context("cannot start worker threads")
    }

    /// The `summary.json` of a run that split.
    pub fn summary(&self, result: &RunResult) -> Result<SampleSummary> {
        Ok(SampleSummary::new(
            &self.thresholds,
            result,
            self.settings.params,
            self.settings.solver,
            self.criterion,
        )
        .context("a split run has a summary")?
        .with_notch(self.settings.notch))
    }
}

/// A run's directory made ready: its plan, the saved state it resumes (if any), the SHA-256
/// of its `thresholds.json` and the directory's claim.
struct Opened {
    plan: RunPlan,
    resumed: Option<SavedRun>,
    thresholds_sha256: String,
    claim: ClaimGuard,
}

/// Claims the output directory (every process that writes there does so first,
/// [`dir_claim`]), then loads the saved run (`--resume`) or checks the inputs, prepares the
/// directory and writes `thresholds.json` (a new run).
fn open(args: &RunArgs) -> Result<Opened> {
    if args.resume {
        if !args.out.is_dir() {
            bail!(
                "{} does not exist: there is no saved run to resume",
                args.out.display()
            );
        }
        let claim = dir_claim::claim(&args.out)?;
        let (saved, thresholds_json) = SavedRun::load(&args.out)?;
        if args.out.join(SUMMARY_FILE).exists() {
            bail!(
                "{} holds a finished run ({SUMMARY_FILE}): there is nothing to resume",
                args.out.display()
            );
        }
        let plan = RunPlan::resumed(args, &saved, &thresholds_json)?;
        crate::vtk::remove_stale(&args.out)?;
        Ok(Opened {
            plan,
            thresholds_sha256: saved.thresholds_sha256.clone(),
            resumed: Some(saved),
            claim,
        })
    } else {
        let plan = RunPlan::of(args)?;
        let claim = dir_claim::claim(&args.out)?;
        prepare_dir(&args.out, args.force)?;
        crate::vtk::remove_stale(&args.out)?;
        let json = plan.thresholds.to_json().into_bytes();
        write_atomic(&args.out.join(THRESHOLDS_FILE), &json)?;
        Ok(Opened {
            plan,
            resumed: None,
            thresholds_sha256: fracture::sha256_hex(&json),
            claim,
        })
    }
}

/// `beamfrac run`: a new run, or with `--resume` the run saved in `--out` (module
/// [`crate::saved_run`]).
pub fn run(args: RunArgs) -> Result<()> {
    // Before anything is written: a signal from here on stops the run cleanly (`stop`).
    let stop = StopSignal::install()?;
    let Opened {
        plan,
        resumed,
        thresholds_sha256,
        claim,
    } = open(&args)?;
    let pool = plan.pool()?;
    let simulation = plan.simulation()?;
    let thresholds = &plan.thresholds;
    let settings = plan.settings;

    let lattice = *thresholds.lattice();
    let mut events = AtomicFile::create(&args.out.join(EVENTS_FILE))?;
    let saver = StateSaver::new(
        &args.out,
        thresholds_sha256,
        settings,
        plan.criterion,
        resumed.as_ref().map_or(0.0, |s| s.wall_time_s),
        args.state_every.map(|n| n as usize),
        Some(claim),
    );
    if let Some(saved) = &resumed {
        // the replayed breaks are not reported to the observer: their lines come first
        for event in &saved.state.events {
            events
                .writer()
                .write_all(event_line(event).as_bytes())
                .with_context(|| {
                    format!("cannot write {}", args.out.join(EVENTS_FILE).display())
                })?;
        }
        if !args.quiet {
            eprintln!(
                "resuming from {}: {} breaks done, {:.0} s of wall time so far",
                state_path(&args.out).display(),
                saved.state.events.len(),
                saved.wall_time_s
            );
        }
    }
    let mut observer = RunObserver::new(
        lattice.beam_count(),
        events,
        args.quiet,
        Some(stop.clone()),
        saver,
    );
    let result = pool.install(|| match &resumed {
        Some(saved) => simulation.resume(&saved.state, &mut observer),
        None => simulation.run(&mut observer),
    });
    let Observed {
        events,
        write_error,
        saver,
    } = observer.finish();
    let result = result?;
    if let Some(e) = write_error {
        let breaks = result.events.len();
        if saver.saved_after(breaks).is_ok() {
            bail!(
                "cannot write events.jsonl: {e}; the state after break {breaks} is saved in {}, \
                 and `beamfrac run --out {} --resume` continues the run",
                state_path(&args.out).display(),
                args.out.display()
            );
        }
        return Err(e).context("cannot write events.jsonl");
    }
    if result.ending != Ending::Split {
        // `events` is dropped uncommitted: its temporary file goes with it.
        if let Some(signal) = stop.received() {
            let breaks = result.events.len();
            return Err(Interrupted {
                signal,
                breaks,
                last_lambda: result.events.last().map(|e| e.lambda),
                out: args.out.clone(),
                saved: saver.saved_after(breaks),
            }
            .into());
        }
        bail!("the run stopped before the cube split; no results written");
    }
    events.commit()?;
    let summary = plan.summary(&result)?;
    write_atomic(&args.out.join(SUMMARY_FILE), &summary_bytes(&summary)?)?;
    saver.remove()?;
    if args.vtk {
        let heights = result
            .heights
            .as_ref()
            .context("a split run has a crack surface")?;
        crate::vtk::RunPicture::new(thresholds, &result.events, heights, settings.notch)?
            .write(&args.out)?;
    }
    let elapsed = saver.wall_time_s();
    if !args.quiet {
        // the cylinder's load is a torque and its λ a twist angle (docs/model.md "Torsion")
        let (load, factor) = match lattice.geometry() {
            lattice::Geometry::Cube => ("force", "λ"),
            lattice::Geometry::Cylinder => ("torque", "twist λ"),
        };
        let morphology = summary.morphology.map_or(String::new(), |m| {
            format!(
                " Crack inclination θ = {:.1}°, helix angle ψ = {:+.1}°, roughness about its \
                 mean surface w_⊥ = {:.4}.",
                m.surface.inclination_deg, m.surface.helix_angle_deg, m.surface.w_normal
            )
        });
        println!(
            "L = {}, D = {}, seed {}: {} of {} beams broke before the {} split. Peak {load} {:.6} \
             at {factor} = {:.6}. Crack roughness W_x = {:.4}, W_y = {:.4}, W = {:.4}.{morphology} \
             Wall time {:.2} s. Results in {}.",
            summary.l,
            summary.d,
            summary.seed,
            summary.broken,
            lattice.beam_count(),
            lattice.geometry(),
            summary.peak_force,
            summary.lambda_at_peak,
            summary.w_x,
            summary.w_y,
            summary.w,
            elapsed,
            args.out.display()
        );
        let recovered = result
            .events
            .iter()
            .filter(|e| e.recovery.is_some())
            .count();
        if recovered > 0 {
            println!(
                "{recovered} solves were recovered after a breakdown of conjugate gradients \
                 (the events with a \"recovery\" field in events.jsonl)."
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;
    use crate::args::{Cli, Command};

    fn settings_of(words: &[&str], l: usize) -> SolverSettings {
        let cli = Cli::try_parse_from(["beamfrac", "run", "-o", "x"].iter().chain(words)).unwrap();
        let Command::Run(args) = cli.command else {
            panic!("not a run")
        };
        solver_settings(&args, l)
    }

    #[test]
    fn tolerance_follows_the_size_unless_given() {
        assert_eq!(settings_of(&[], 12), SolverSettings::for_size(12));
        assert_eq!(settings_of(&[], 32), SolverSettings::for_size(32));
        // the rule of 5j written out: 1e-8 up to L = 16, then 1e-8 · (16 / L)^2.5
        assert_eq!(settings_of(&[], 12).initial_tolerance(), 1e-8);
        let at_32 = settings_of(&[], 32).initial_tolerance();
        assert!((at_32 - 1e-8 / 2f64.powf(2.5)).abs() <= 1e-22, "{at_32}");
        assert_eq!(at_32, default_rel_tol(32));
        assert_eq!(settings_of(&[], 12).refinement(), Some(1e-6));
        assert_eq!(
            settings_of(&["--tol", "3e-9"], 32).initial_tolerance(),
            3e-9
        );
        assert_eq!(settings_of(&["--lambda-tol", "off"], 8).refinement(), None);
        assert_eq!(
            settings_of(&["--lambda-tol", "1e-7"], 8).refinement(),
            Some(1e-7)
        );
    }
}
