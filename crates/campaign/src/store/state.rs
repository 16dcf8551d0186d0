//! The saved state of a sample in progress, so that a stopped campaign loses at most a few
//! minutes of each sample it was running.
//!
//! While a sample runs, its state ([`fracture::RunState`]: the breaks so far and the
//! displacement) is written every [`SAVE_INTERVAL`] of its wall time to
//! `DIR/D{d}/L{l}/sample{index:05}.state` (atomically, as the sample files), with the time
//! and solver iterations spent so far. A later run of the campaign that finds the file of a
//! sample it has to run resumes from it ([`fracture::Simulation::resume`]: the same events,
//! bit for bit, as a run never stopped) and adds the earlier part's times and iterations to
//! the sample's provenance; the file is removed once the sample file is written. A state of
//! another campaign hash, seed or format is ignored (the sample runs from the start), with a
//! message. The file name does not match `sample*.json`, so reports never read it; the
//! files are large (about 15 MB at L = 32) and belong to the working tree, not to git.
//!
//! The runner's test hooks ([`crate::run::Hooks`]) can save after every `N`-th break instead
//! of by time, and abort the process (like a kill) right after the `N`-th save of the run.

use std::path::{Path, PathBuf};
use std::time::Duration;

use fracture::RunState;
use serde::{Deserialize, Serialize};

use crate::error::{CampaignError, Result};
use crate::spec::SampleId;
use crate::store;

/// Format tag of a state file.
pub const STATE_FORMAT: &str = "beamfrac-sample-state/1";

/// Wall time of a sample between two saves of its state.
pub const SAVE_INTERVAL: Duration = Duration::from_secs(10 * 60);

/// What a state file holds: whose state it is, what it cost so far, and the state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    /// [`STATE_FORMAT`].
    pub format: String,
    /// The campaign hash of the run that saved it.
    pub campaign_hash: String,
    /// Disorder, size, index and seed of the sample.
    pub d: f64,
    /// Lattice size.
    pub l: usize,
    /// Sample index at (D, L).
    pub index: usize,
    /// Seed of the thresholds.
    pub seed: u64,
    /// Wall time spent on the sample up to this state, over every earlier part.
    pub wall_time_s: f64,
    /// CPU time spent up to this state (`None` where the platform does not measure it).
    pub cpu_time_s: Option<f64>,
    /// CG iterations of the breaks so far.
    pub solver_iterations: u64,
    /// Recovered solves among the breaks so far.
    pub solver_recoveries: u64,
    /// The run's state.
    pub state: RunState,
}

impl SavedState {
    /// Whether this is a state of sample `s` of the campaign with hash `hash`.
    pub fn belongs_to(&self, s: &SampleId, hash: &str) -> bool {
        self.format == STATE_FORMAT
            && self.campaign_hash == hash
            && self.d.to_bits() == s.d.to_bits()
            && self.l == s.l
            && self.index == s.index
            && self.seed == s.seed
    }
}

/// Path of a sample's state file (beside its sample file).
pub fn state_path(dir: &Path, s: &SampleId) -> PathBuf {
    store::sample_path(dir, s).with_extension("state")
}

/// The saved state of sample `s`, if there is one of this campaign; a file that does not
/// parse or belongs to another campaign or sample is left alone and reported in the `Err`
/// text (the caller runs the sample from the start).
pub fn load(path: &Path, s: &SampleId, hash: &str) -> Result<Option<SavedState>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(CampaignError::io("read", path, e)),
    };
    let saved: SavedState = serde_json::from_str(&text).map_err(|source| CampaignError::Parse {
        path: path.to_path_buf(),
        what: "a state file",
        source,
    })?;
    crate::error::ensure!(
        saved.belongs_to(s, hash),
        "{} holds the state of another campaign or sample",
        path.display()
    );
    Ok(Some(saved))
}

/// Writes a state file atomically.
pub fn save(path: &Path, saved: &SavedState) -> Result<()> {
    store::write_atomic(path, serde_json::to_string(saved)?.as_bytes())
}

/// Removes a state file (once its sample file is written); absent is fine.
pub fn remove(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(CampaignError::io("remove", path, e))
        }
        _ => Ok(()),
    }
}
