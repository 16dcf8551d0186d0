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
//! # File format and checksum
//! A state file ([`STATE_FORMAT`]) is one header line, then the state as JSON:
//!
//! ```text
//! beamfrac-sample-state/2 sha256=<64 hex digits> bytes=<length of the JSON>
//! {"format":"beamfrac-sample-state/2","campaign_hash":…,"state":{…}}
//! ```
//!
//! [`load`] reads the JSON only when its length and SHA-256 are those of the header, so a
//! truncated file, a flipped bit anywhere in it, or bytes appended to it are refused with a
//! message naming the file and what is wrong (the runner then warns and runs the sample from
//! the start); a damaged state is never resumed from. The atomic write (temporary file,
//! fsync, rename) already keeps a crash or a full disk from leaving a partial file under
//! the final name; the checksum also catches what happens to the file after that (a damaged
//! disk, a copy cut short, a hand edit).
//!
//! States written before the checksum ([`LEGACY_STATE_FORMAT`]: the JSON alone, no header)
//! are still loaded, unverified, when they parse and belong to the sample. They were written
//! by the same atomic write, so a crash left none of them partial; a truncated one does not
//! parse (its outermost object is never closed), and a resume checks that the breaks fit
//! the lattice ([`fracture::Simulation::resume`]). Ignoring them would throw away the
//! progress of every sample in progress of a campaign that is upgraded while it runs
//! (hours at L = 32), to guard against a damaged disk, which the new format guards against
//! from the next save on.
//!
//! The runner's test hooks ([`crate::run::Hooks`]) can save after every `N`-th break instead
//! of by time, and abort the process (like a kill) right after the `N`-th save of the run.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use fracture::RunState;
use serde::{Deserialize, Serialize};

use crate::error::{CampaignError, Result};
use crate::spec::SampleId;
use crate::store;

/// Format tag of a state file: the first word of its header and the `format` of its JSON
/// (module docs, "File format and checksum").
pub const STATE_FORMAT: &str = "beamfrac-sample-state/2";

/// Format tag of the states written before the checksum: JSON alone, loaded unverified.
pub const LEGACY_STATE_FORMAT: &str = "beamfrac-sample-state/1";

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
    /// Whether this is a state of sample `s` of the campaign with hash `hash` (of this
    /// format or the legacy one).
    pub fn belongs_to(&self, s: &SampleId, hash: &str) -> bool {
        (self.format == STATE_FORMAT || self.format == LEGACY_STATE_FORMAT)
            && self.campaign_hash == hash
            && self.d.to_bits() == s.d.to_bits()
            && self.l == s.l
            && self.index == s.index
            && self.seed == s.seed
    }

    /// Where the sample stood when this state was saved.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            sample: SampleId {
                d: self.d,
                l: self.l,
                index: self.index,
                seed: self.seed,
            },
            breaks: self.state.events.len(),
            wall_time_s: self.wall_time_s,
            cpu_time_s: self.cpu_time_s,
        }
    }
}

/// Where a sample in progress stands: at a resume or in a survey, what its earlier parts did;
/// at a save, all its parts so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checkpoint {
    /// The sample.
    pub sample: SampleId,
    /// Its breaks so far.
    pub breaks: usize,
    /// Wall seconds spent on it so far.
    pub wall_time_s: f64,
    /// CPU seconds spent on it so far, where every part could measure them.
    pub cpu_time_s: Option<f64>,
}

impl Checkpoint {
    /// The CPU seconds spent so far, or the wall seconds where CPU time was not measured.
    pub fn spent_s(&self) -> f64 {
        self.cpu_time_s.unwrap_or(self.wall_time_s)
    }
}

/// `D = 4 L = 32 sample 2 after 39018 breaks (1 h 36 min CPU so far)`, or `… wall so far`
/// where CPU time was not measured.
impl fmt::Display for Checkpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let spent = match self.cpu_time_s {
            Some(cpu) => format!("{} CPU", crate::duration(cpu)),
            None => format!("{} wall", crate::duration(self.wall_time_s)),
        };
        write!(
            f,
            "{} after {} breaks ({spent} so far)",
            self.sample, self.breaks
        )
    }
}

/// Path of a sample's state file (beside its sample file).
pub fn state_path(dir: &Path, s: &SampleId) -> PathBuf {
    store::sample_path(dir, s).with_extension("state")
}

/// The saved state of sample `s`, if there is one of this campaign; a file that is damaged
/// (module docs, "File format and checksum"), does not parse, or belongs to another
/// campaign or sample is left alone and reported in the `Err` text (the caller runs the
/// sample from the start).
pub fn load(path: &Path, s: &SampleId, hash: &str) -> Result<Option<SavedState>> {
    let bytes = match std::fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(CampaignError::io("read", path, e)),
    };
    let saved = decode(&bytes).map_err(|e| e.in_file(path))?;
    crate::error::ensure!(
        saved.belongs_to(s, hash),
        "{} holds the state of another campaign or sample",
        path.display()
    );
    Ok(Some(saved))
}

/// The bytes of a state file: the header line with the JSON's length and SHA-256, then the
/// JSON (module docs, "File format and checksum"; [`fracture::seal_state`]).
pub fn encode(saved: &SavedState) -> Result<Vec<u8>> {
    Ok(fracture::seal_state(
        STATE_FORMAT,
        &serde_json::to_vec(saved)?,
    ))
}

/// The state in the bytes of a state file: of this format only when the header's length and
/// checksum match the JSON ([`fracture::unseal_state`]), or of the legacy format (JSON alone,
/// unverified). Does not check whose state it is ([`SavedState::belongs_to`]).
///
/// # Errors
/// [`CampaignError::Invalid`] naming what is wrong (no header, a header of another format,
/// a length or checksum that differs: the file is damaged or cut short);
/// the same for JSON that passed the checksum yet is not a state, or a legacy file that does
/// not parse (the parser's message).
pub fn decode(bytes: &[u8]) -> Result<SavedState> {
    if bytes.first() == Some(&b'{') {
        let saved: SavedState = serde_json::from_slice(bytes).map_err(not_a_state)?;
        crate::error::ensure!(
            saved.format == LEGACY_STATE_FORMAT,
            "a state without a checksum header has format `{}`, not {LEGACY_STATE_FORMAT}",
            saved.format
        );
        return Ok(saved);
    }
    let body = fracture::unseal_state(STATE_FORMAT, bytes)
        .map_err(|e| CampaignError::Invalid(e.to_string()))?;
    let saved: SavedState = serde_json::from_slice(body).map_err(not_a_state)?;
    crate::error::ensure!(
        saved.format == STATE_FORMAT,
        "the state's JSON has format `{}` under a {STATE_FORMAT} header",
        saved.format
    );
    Ok(saved)
}

/// The error of JSON that is not a [`SavedState`].
fn not_a_state(e: serde_json::Error) -> CampaignError {
    CampaignError::Invalid(format!("not a state file: {e}"))
}

/// Writes a state file atomically ([`encode`]).
pub fn save(path: &Path, saved: &SavedState) -> Result<()> {
    store::write_atomic(path, &encode(saved)?)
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
