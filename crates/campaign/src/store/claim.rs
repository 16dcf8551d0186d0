//! Claims: no two processes run the same sample, whatever their selections.
//!
//! Before a sample starts, its runner claims it: `DIR/D{D}/L{L}/sample{index:05}.claim`
//! beside the sample file, a small JSON record ([`Claim`]) of who runs it (host, process id,
//! start time, and the Slurm array job and task when there is one). The claim is created
//! atomically: written complete under a temporary name, then hard-linked to its final name,
//! which fails when the name exists, so of two processes exactly one gets it and nobody reads
//! a half-written claim. The claim is removed when the sample file is written, when the
//! sample fails, or when the run stops after saving its state; a claim left by a killed
//! process is found stale and taken over.
//!
//! # Live, stale, ours
//! A claim found in place is judged by [`Claimant::judge`]:
//! - **ours**: it names the Slurm array job and task this process runs as (a requeued task
//!   is a new process of the same task, on any host): taken over, unless it was made on
//!   this host by another process that exists (two processes of one task side by side, as
//!   two `beamfrac run` into one directory): that one is judged as below;
//! - **stale**: it was last refreshed longer ago than the age limit ([`DEFAULT_MAX_AGE`],
//!   configurable), or it was made on this host by a process that no longer exists
//!   (`/proc/PID` absent): taken over;
//! - **live** otherwise (a process of this host that exists, or one of another host younger
//!   than the limit): the sample is left to it, and the status counts it as in progress
//!   elsewhere.
//!
//! A runner refreshes its claim ([`ClaimGuard::refresh`]) each time it saves the sample's
//! state, so a claim of a live process on another host (a Slurm task) is never older than
//! about one save interval, and one whose process died is stale after the age limit, not
//! after a day.
//!
//! Taking over is guarded by a second file, `sample{index:05}.claim.takeover`, created with
//! `create_new`: the process that creates it checks that the claim is still the one it judged,
//! replaces it with its own and removes the guard; another process that finds the guard
//! leaves the sample alone this time. A guard older than [`TAKEOVER_TIMEOUT`] (its process
//! died between the two steps) is removed.
//!
//! Limits: liveness by `/proc/PID` needs Linux and can mistake a reused process id for the
//! claimant (until the age limit); claims of another host are judged by age (or by the Slurm
//! ids) only. Claim files are git-ignored like the states: they describe a run, not a result.

use std::fs;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::error::{CampaignError, Result};
use crate::spec::SampleId;

/// Format tag of a claim file.
pub const CLAIM_FORMAT: &str = "beamfrac-claim/1";

/// Age since its last refresh after which a claim is stale on any host: six intervals of the
/// state saves that refresh it ([`super::state::SAVE_INTERVAL`]), so a live claim is not taken
/// over and a dead one on another host waits an hour, not a Slurm time limit.
pub const DEFAULT_MAX_AGE: Duration = Duration::from_secs(3600);

/// Age after which a takeover guard left by a dead process is removed.
pub const TAKEOVER_TIMEOUT: Duration = Duration::from_secs(60);

/// The Slurm array job and task of a process (`SLURM_ARRAY_JOB_ID`, `SLURM_ARRAY_TASK_ID`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SlurmTask {
    /// The array job id.
    pub job: String,
    /// The task id within the array.
    pub task: String,
}

impl SlurmTask {
    /// The array job and task of this process, from the environment (`None` outside an
    /// array task).
    pub fn from_env() -> Option<Self> {
        let job = std::env::var("SLURM_ARRAY_JOB_ID").ok()?;
        let task = std::env::var("SLURM_ARRAY_TASK_ID").ok()?;
        (!job.is_empty() && !task.is_empty()).then_some(Self { job, task })
    }
}

/// What a claim file holds: who runs the sample, since when.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Claim {
    /// [`CLAIM_FORMAT`].
    pub format: String,
    /// Host name of the claimant (empty if unknown).
    pub host: String,
    /// Process id of the claimant.
    pub pid: u32,
    /// Seconds since the Unix epoch when the claim was made.
    pub started_unix_s: u64,
    /// The claimant's Slurm array job and task, if it runs as one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmTask>,
    /// Seconds since the Unix epoch of the claimant's last refresh (none yet: `null`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refreshed_unix_s: Option<u64>,
}

impl Claim {
    /// Who holds the claim, as messages name it: `HOST pid PID`.
    pub fn holder(&self) -> String {
        format!("{} pid {}", self.host, self.pid)
    }

    /// When the claimant last showed it was alive: the later of the claim and its refresh.
    pub fn last_seen_unix_s(&self) -> u64 {
        self.refreshed_unix_s
            .map_or(self.started_unix_s, |r| r.max(self.started_unix_s))
    }
}

/// How a found claim stands for a would-be claimant ([`Claimant::judge`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standing {
    /// Made by an earlier run of our own Slurm task: ours to take over.
    Ours,
    /// Its process is gone or it is too old: to be taken over.
    Stale,
    /// Its process may be running the sample: left alone.
    Live,
}

/// Who claims: this process (or, in tests, a pretended one), with the age limit it applies.
#[derive(Debug, Clone)]
pub struct Claimant {
    /// The claim this claimant writes (its start time is refreshed at each claim).
    pub claim: Claim,
    /// Claims older than this are stale.
    pub max_age: Duration,
}

/// The result of [`Claimant::claim`].
#[derive(Debug)]
pub enum Attempt {
    /// The sample is ours to run until the guard is dropped (or [`ClaimGuard::release`]d).
    Claimed(ClaimGuard),
    /// Another process runs it: its claim.
    Busy(Claim),
}

impl Claimant {
    /// This process: its host name, process id and Slurm task, with [`DEFAULT_MAX_AGE`].
    pub fn this_process() -> Self {
        Self {
            claim: Claim {
                format: CLAIM_FORMAT.into(),
                host: super::host_name().unwrap_or_default(),
                pid: std::process::id(),
                started_unix_s: now_unix_s(),
                slurm: SlurmTask::from_env(),
                refreshed_unix_s: None,
            },
            max_age: DEFAULT_MAX_AGE,
        }
    }

    /// How `found` stands for this claimant at `now_unix_s` (module docs, "Live, stale, ours").
    pub fn judge(&self, found: &Claim, now_unix_s: u64) -> Standing {
        let this_host = !found.host.is_empty() && found.host == self.claim.host;
        if found.slurm.is_some() && found.slurm == self.claim.slurm {
            // A requeued task is a new process of the same task; another process of this
            // host that exists is a second process of the task running beside this one.
            let beside = this_host && found.pid != self.claim.pid && process_exists(found.pid);
            if !beside {
                return Standing::Ours;
            }
        }
        if now_unix_s.saturating_sub(found.last_seen_unix_s()) > self.max_age.as_secs() {
            return Standing::Stale;
        }
        if this_host && !process_exists(found.pid) {
            return Standing::Stale;
        }
        Standing::Live
    }

    /// Claims sample `s` of the results directory `dir`: creates its claim, or takes over a
    /// stale one (or one of our own Slurm task); a live claim is returned as
    /// [`Attempt::Busy`].
    pub fn claim(&self, dir: &Path, s: &SampleId) -> Result<Attempt> {
        self.claim_file(claim_path(dir, s))
    }

    /// Claims whatever the claim file `path` guards (a sample's, for [`Claimant::claim`];
    /// `beamfrac run` claims its output directory so): the same creation, judgement and
    /// takeover as a sample's claim (module docs).
    pub fn claim_file(&self, path: PathBuf) -> Result<Attempt> {
        let parent = path.parent().expect("a claim path has a parent");
        fs::create_dir_all(parent).map_err(|e| CampaignError::io("create", parent, e))?;
        let mine = Claim {
            started_unix_s: now_unix_s(),
            ..self.claim.clone()
        };
        let text = serde_json::to_string_pretty(&mine)?;
        // A few rounds: a claim can vanish (released) or change (taken over) between looks.
        for _ in 0..4 {
            if create_linked(&path, text.as_bytes())? {
                return Ok(Attempt::Claimed(ClaimGuard { path, claim: mine }));
            }
            let Some(found) = read(&path)? else {
                continue; // released meanwhile: try again
            };
            if self.judge(&found, now_unix_s()) == Standing::Live {
                return Ok(Attempt::Busy(found));
            }
            match take_over(&path, &found, text.as_bytes())? {
                TakeOver::Done => return Ok(Attempt::Claimed(ClaimGuard { path, claim: mine })),
                TakeOver::Changed => continue,
                TakeOver::Guarded => return Ok(Attempt::Busy(found)),
            }
        }
        // Still contended: leave it to the others this time.
        match read(&path)? {
            Some(found) => Ok(Attempt::Busy(found)),
            None => Ok(Attempt::Busy(mine)),
        }
    }

    /// The live claim of sample `s`, if another process holds one (for the status).
    pub fn live_claim(&self, dir: &Path, s: &SampleId) -> Option<Claim> {
        let found = read(&claim_path(dir, s)).ok().flatten()?;
        (self.judge(&found, now_unix_s()) == Standing::Live).then_some(found)
    }
}

/// A held claim; dropping it removes the claim file (if it is still ours).
#[derive(Debug)]
pub struct ClaimGuard {
    path: PathBuf,
    claim: Claim,
}

impl ClaimGuard {
    /// The claim file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the claim file now (as dropping does), reporting a failure.
    pub fn release(mut self) -> Result<()> {
        let out = self.remove();
        self.path = PathBuf::new();
        out
    }

    /// Records now as the claim's last sign of life, if the claim file is still ours (a
    /// process that judged it stale may have replaced it: then it is left as it is). The
    /// new claim replaces the old one by a rename, so a reader never sees half of it.
    pub fn refresh(&mut self) -> Result<()> {
        if self.path.as_os_str().is_empty() || read(&self.path)?.as_ref() != Some(&self.claim) {
            return Ok(());
        }
        let refreshed = Claim {
            refreshed_unix_s: Some(now_unix_s()),
            ..self.claim.clone()
        };
        let text = serde_json::to_string_pretty(&refreshed)?;
        super::write_atomic(&self.path, text.as_bytes())?;
        self.claim = refreshed;
        Ok(())
    }

    fn remove(&self) -> Result<()> {
        if self.path.as_os_str().is_empty() {
            return Ok(());
        }
        // Only our own claim: a process that judged ours stale may have replaced it.
        if read(&self.path).ok().flatten().as_ref() != Some(&self.claim) {
            return Ok(());
        }
        match fs::remove_file(&self.path) {
            Err(e) if e.kind() != ErrorKind::NotFound => {
                Err(CampaignError::io("remove", &self.path, e))
            }
            _ => Ok(()),
        }
    }
}

impl Drop for ClaimGuard {
    fn drop(&mut self) {
        let _ = self.remove();
    }
}

/// Path of a sample's claim file (beside its sample file).
pub fn claim_path(dir: &Path, s: &SampleId) -> PathBuf {
    super::sample_path(dir, s).with_extension("claim")
}

/// Reads a claim file (`None` if absent). A file that does not parse as a claim is returned
/// as a claim of nobody, made at the epoch: stale, so it is taken over.
pub fn read(path: &Path) -> Result<Option<Claim>> {
    let text = match fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(CampaignError::io("read", path, e)),
    };
    Ok(Some(serde_json::from_slice(&text).unwrap_or(Claim {
        format: String::new(),
        host: String::new(),
        pid: 0,
        started_unix_s: 0,
        slurm: None,
        refreshed_unix_s: None,
    })))
}

/// Whether process `pid` exists on this host (`/proc/PID`; on systems without `/proc`, every
/// process is taken to exist, so claims of this host are judged by age only).
pub(crate) fn process_exists(pid: u32) -> bool {
    if !Path::new("/proc/self").exists() {
        return true;
    }
    Path::new("/proc").join(pid.to_string()).exists()
}

fn now_unix_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Writes `bytes` to a temporary file and hard-links it to `path`; `false` if `path` exists.
fn create_linked(path: &Path, bytes: &[u8]) -> Result<bool> {
    // Unique per call, so that threads of one process claiming the same sample (separate
    // runners) never share a temporary file.
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let tmp = super::temporary_path(path).map_err(|e| CampaignError::io("write", path, e))?;
    let tmp = tmp.with_extension(format!("{}.tmp", CALLS.fetch_add(1, Ordering::Relaxed)));
    let write = || -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    };
    let linked = write().and_then(|()| fs::hard_link(&tmp, path));
    let _ = fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(CampaignError::io("write", path, e)),
    }
}

enum TakeOver {
    Done,
    /// The claim changed before the guard was taken: judge again.
    Changed,
    /// Another process is taking it over.
    Guarded,
}

/// Replaces the stale claim `found` at `path` by ours, under the takeover guard.
fn take_over(path: &Path, found: &Claim, ours: &[u8]) -> Result<TakeOver> {
    let mut guard_name = path.as_os_str().to_owned();
    guard_name.push(".takeover");
    let guard = PathBuf::from(guard_name);
    match fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&guard)
    {
        Ok(_) => {}
        Err(e) if e.kind() == ErrorKind::AlreadyExists => {
            let old = fs::metadata(&guard)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > TAKEOVER_TIMEOUT);
            if old {
                let _ = fs::remove_file(&guard);
                return Ok(TakeOver::Changed);
            }
            return Ok(TakeOver::Guarded);
        }
        Err(e) => return Err(CampaignError::io("create", &guard, e)),
    }
    let outcome = (|| -> Result<TakeOver> {
        if read(path)?.as_ref() != Some(found) {
            return Ok(TakeOver::Changed);
        }
        match fs::remove_file(path) {
            Err(e) if e.kind() != ErrorKind::NotFound => {
                return Err(CampaignError::io("remove", path, e));
            }
            _ => {}
        }
        Ok(if create_linked(path, ours)? {
            TakeOver::Done
        } else {
            TakeOver::Changed
        })
    })();
    let _ = fs::remove_file(&guard);
    outcome
}
