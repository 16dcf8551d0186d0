//! The saved state of a `beamfrac run` in progress, from which `beamfrac run --out DIR
//! --resume` continues it: a stopped run (a signal, a job's time limit, a crash) loses at most
//! the breaks since its last save.
//!
//! While a run breaks beams, it writes `DIR/run.state` ([`RUN_STATE_FILE`]) every
//! [`SAVE_INTERVAL`] of wall time, and once more when a signal stops it. The file holds
//! the breaks so far and the displacement ([`fracture::RunState`]), the run's settings and
//! criterion, and the SHA-256 of the `thresholds.json` beside it, under the checked header of
//! [`fracture::seal_state`] (format [`RUN_STATE_FORMAT`]): a damaged or cut-short file is
//! refused, never resumed from. It is written atomically, as every file of a run, and removed
//! once `summary.json` is written. In a batch log (stderr not a terminal) each save prints
//! a `saved: N breaks …` line, so a run of hours shows it is going.
//!
//! `--resume` takes every input from the directory (the thresholds from `thresholds.json`,
//! whose checksum must be the state's; the settings and criterion from the state), so the
//! flags that set inputs are refused beside it; `--threads`, `--quiet` and `--vtk` may
//! differ, since the results do not depend on them. The resumed run breaks the same beams
//! with the same events, bit for bit, as the run never stopped ([`fracture::Simulation::resume`]),
//! so its `events.jsonl` and `summary.json` are those of an uninterrupted run (tests).
//!
//! # Example
//! A state saved beside its `thresholds.json` and loaded back; a changed thresholds file is
//! refused:
//! ```
//! use beamfrac_cli::saved_run::{RUN_STATE_FORMAT, SavedRun};
//! use fracture::{RunSettings, RunState};
//!
//! let dir = std::env::temp_dir().join(format!("saved-run-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let thresholds = br#"{"L":3}"#; // the bytes of the run's thresholds.json
//! std::fs::write(dir.join("thresholds.json"), thresholds).unwrap();
//! let saved = SavedRun {
//!     format: RUN_STATE_FORMAT.into(),
//!     thresholds_sha256: fracture::sha256_hex(thresholds),
//!     settings: RunSettings::for_size(3),
//!     criterion: "hhr".into(),
//!     wall_time_s: 12.5,
//!     state: RunState { events: Vec::new(), displacement: vec![0.0; 6] },
//! };
//! saved.save(&dir).unwrap();
//! let (loaded, bytes) = SavedRun::load(&dir).unwrap();
//! assert_eq!((loaded, bytes.as_slice()), (saved, &thresholds[..]));
//! std::fs::write(dir.join("thresholds.json"), br#"{"L":4}"#).unwrap();
//! assert!(SavedRun::load(&dir).is_err());
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```
//!
//! # Reference
//! The file layout is in `docs/model.md`, "Files"; the exactness of a resume is that of
//! [`fracture::Simulation::resume`].

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use campaign::store::claim::ClaimGuard;
use fracture::{BreakEvent, CriterionKind, RunSettings, RunState};
use serde::{Deserialize, Serialize};

use crate::output::{THRESHOLDS_FILE, write_atomic};

/// The state file of a run in progress, in its output directory.
pub const RUN_STATE_FILE: &str = "run.state";

/// Format tag of [`RUN_STATE_FILE`]: the first word of its header and the `format` of its JSON.
pub const RUN_STATE_FORMAT: &str = "beamfrac-run-state/1";

/// Wall time of a run between two saves of its state: a campaign sample's
/// ([`campaign::store::state::SAVE_INTERVAL`]).
pub const SAVE_INTERVAL: Duration = campaign::store::state::SAVE_INTERVAL;

/// What [`RUN_STATE_FILE`] holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedRun {
    /// [`RUN_STATE_FORMAT`].
    pub format: String,
    /// SHA-256 (lower-case hex) of the bytes of the run's `thresholds.json`.
    pub thresholds_sha256: String,
    /// The run's settings (solver, notch, sides, beam constants).
    pub settings: RunSettings,
    /// The failure criterion's name ([`CriterionKind`]).
    pub criterion: String,
    /// Wall time spent on the run up to this state, over every earlier part.
    pub wall_time_s: f64,
    /// The breaks so far and the displacement after the last.
    pub state: RunState,
}

impl SavedRun {
    /// The failure criterion.
    pub fn criterion(&self) -> Result<CriterionKind> {
        self.criterion
            .parse()
            .with_context(|| format!("in the saved state's criterion `{}`", self.criterion))
    }

    /// Writes the state into `dir` (atomically).
    pub fn save(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_vec(self)?;
        write_atomic(
            &state_path(dir),
            &fracture::seal_state(RUN_STATE_FORMAT, &json),
        )
    }

    /// The saved state in `dir` and the bytes of the `thresholds.json` it belongs to.
    ///
    /// # Errors
    /// No state file (with what writes one), a damaged one (what is wrong, from
    /// [`fracture::unseal_state`]), JSON that is not a state, a missing `thresholds.json`, or
    /// one whose checksum is not the state's (the directory's files are of two runs).
    pub fn load(dir: &Path) -> Result<(Self, Vec<u8>)> {
        let path = state_path(dir);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
                "{} holds no saved run to resume ({RUN_STATE_FILE} is written every {} minutes \
                 of a run and when a signal stops it)",
                dir.display(),
                SAVE_INTERVAL.as_secs() / 60
            ),
            Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
        };
        let json = fracture::unseal_state(RUN_STATE_FORMAT, &bytes)
            .with_context(|| format!("cannot resume from {}", path.display()))?;
        let saved: SavedRun = serde_json::from_slice(json)
            .with_context(|| format!("{} is not a saved run", path.display()))?;
        if saved.format != RUN_STATE_FORMAT {
            bail!(
                "{} has format `{}` under a {RUN_STATE_FORMAT} header",
                path.display(),
                saved.format
            );
        }
        let thresholds_path = dir.join(THRESHOLDS_FILE);
        let thresholds = std::fs::read(&thresholds_path)
            .with_context(|| format!("cannot read {}", thresholds_path.display()))?;
        if fracture::sha256_hex(&thresholds) != saved.thresholds_sha256 {
            bail!(
                "{} is not the thresholds file of the run saved in {}: the directory holds \
                 files of two runs (pass --force without --resume to start over)",
                thresholds_path.display(),
                path.display()
            );
        }
        Ok((saved, thresholds))
    }
}

/// Where a run's state is saved.
pub fn state_path(dir: &Path) -> PathBuf {
    dir.join(RUN_STATE_FILE)
}

/// Saves a run's state now and then: every [`SAVE_INTERVAL`] of wall time, at a stop, and
/// (a test hook) after every `every`-th break.
pub struct StateSaver {
    dir: PathBuf,
    thresholds_sha256: String,
    settings: RunSettings,
    criterion: CriterionKind,
    earlier_wall_s: f64,
    start: Instant,
    last_save: Instant,
    every: Option<usize>,
    /// Breaks of the last state written, or the error of the last save if it failed.
    last: Option<std::result::Result<usize, String>>,
    /// The claim of the directory, refreshed at each save (released when the saver goes).
    claim: Option<ClaimGuard>,
}

impl StateSaver {
    /// A saver into `dir` for the run whose `thresholds.json` there has the SHA-256
    /// `thresholds_sha256` ([`fracture::sha256_hex`]),
    /// after `earlier_wall_s` seconds spent in earlier parts of the run (0 for a new run);
    /// it refreshes `claim`, the directory's ([`crate::dir_claim`]), at each save and holds
    /// it until dropped.
    pub fn new(
        dir: &Path,
        thresholds_sha256: String,
        settings: RunSettings,
        criterion: CriterionKind,
        earlier_wall_s: f64,
        every: Option<usize>,
        claim: Option<ClaimGuard>,
    ) -> Self {
        let now = Instant::now();
        Self {
            dir: dir.to_path_buf(),
            thresholds_sha256,
            settings,
            criterion,
            earlier_wall_s,
            start: now,
            last_save: now,
            every,
            last: None,
            claim,
        }
    }

    /// Whether to save after break `broken`: at a stop, every [`SAVE_INTERVAL`], or at the
    /// test hook's breaks.
    pub fn due(&self, broken: usize, stopping: bool) -> bool {
        stopping
            || self.last_save.elapsed() >= SAVE_INTERVAL
            || self.every.is_some_and(|n| broken.is_multiple_of(n))
    }

    /// Writes the state after `events` with `displacement` into the directory.
    pub fn save(&mut self, events: &[BreakEvent], displacement: &[f64]) -> Result<()> {
        self.last_save = Instant::now();
        let saved = SavedRun {
            format: RUN_STATE_FORMAT.to_string(),
            thresholds_sha256: self.thresholds_sha256.clone(),
            settings: self.settings,
            criterion: self.criterion.to_string(),
            wall_time_s: self.wall_time_s(),
            state: RunState {
                events: events.to_vec(),
                displacement: displacement.to_vec(),
            },
        };
        let done = saved.save(&self.dir);
        self.last = Some(match &done {
            Ok(()) => Ok(events.len()),
            Err(e) => Err(format!("{e:#}")),
        });
        done?;
        if let Some(claim) = &mut self.claim {
            claim
                .refresh()
                .context("the state is saved, but the directory's claim was not refreshed")?;
        }
        Ok(())
    }

    /// Whether the state after break `breaks` was the last written; if not, why not (the
    /// error of the last save, or that none was made after that break).
    pub fn saved_after(&self, breaks: usize) -> std::result::Result<(), String> {
        match &self.last {
            Some(Ok(n)) if *n == breaks => Ok(()),
            Some(Err(e)) => Err(e.clone()),
            _ => Err(format!("no state after break {breaks} was written")),
        }
    }

    /// Wall time of the run so far, over every part.
    pub fn wall_time_s(&self) -> f64 {
        self.earlier_wall_s + self.start.elapsed().as_secs_f64()
    }

    /// Removes the state file (once the run's summary is written); absent is fine.
    pub fn remove(&self) -> Result<()> {
        Ok(campaign::store::state::remove(&state_path(&self.dir))?)
    }
}
