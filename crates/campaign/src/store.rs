//! The results directory: layout, records, atomic writes, and what counts as finished.
//!
//! ```text
//! DIR/campaign.json                      manifest: campaign hash, compat record, lists, fit windows
//! DIR/D{D}/L{L}/sample{index:05}.json    one finished sample (D as Rust prints it: 2, -4, 0.5)
//! DIR/D{D}/L{L}/.sample{index:05}.json.{host}-{pid}.tmp   a write in progress (or a crash leftover)
//! ```
//!
//! Every file is written to a temporary name in its own directory, fsynced, renamed, and the
//! directory fsynced, so a killed process leaves either the complete old state or the complete
//! new file, never a partial result under the final name. A result file is *finished* when it
//! parses, has this format, the campaign's hash, and the (D, L, index, seed) it should have;
//! anything else (truncated, garbage, other hash) is redone. A write that fails (a full disk:
//! "No space left on device") is an error naming the file and the step, and leaves the
//! complete old file or none. Sample records carry no checksum (their format is fixed and
//! committed results keep their bytes): damage that breaks the JSON or the record's identity
//! is redone, a changed digit inside a number is not seen. The saved states, which a run
//! resumes from, carry one ([`state`]).
//!
//! This module and its submodules ([`state`]: saved states of samples in progress,
//! [`claim`]: who runs a sample, [`read_results`]: a directory read back) are the only part of the crate that touches files.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use fracture::SampleSummary;
use serde::{Deserialize, Serialize};

use crate::error::{CampaignError, Result};
use crate::spec::{Campaign, Compat, SEED_RULE, SampleId, SizeWindow, result_defining};

pub mod claim;
mod results;
pub mod state;

pub use results::{Results, Skipped, read_results};

/// Format tag of a sample record.
pub const SAMPLE_FORMAT: &str = "beamfrac-campaign-sample/1";
/// Format tag of `campaign.json`.
pub const MANIFEST_FORMAT: &str = "beamfrac-campaign-manifest/1";
/// Name of the manifest in a results directory.
pub const MANIFEST_FILE: &str = "campaign.json";

/// Where and how a sample was computed (not physics: excluded from result comparisons).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Version of the program that ran the sample.
    pub version: String,
    /// `git describe`-like commit of the workspace at run time (`-dirty` if modified), if known.
    pub git_commit: Option<String>,
    /// Wall time of the sample (one thread), seconds.
    pub wall_time_s: f64,
    /// CPU time of the sample's thread, seconds ([`crate::clock`]; absent in samples run
    /// before 2026-12-20 and where it cannot be read). Unlike the wall time it does not grow
    /// when a busy machine keeps the sample waiting.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_time_s: Option<f64>,
    /// Threads the sample ran on (always 1: samples run in parallel, not inside).
    pub threads: usize,
    /// Total CG iterations over all solves (0 for the direct solver).
    pub solver_iterations: u64,
    /// Solves recovered after a breakdown of conjugate gradients (`fracture::Recovery`;
    /// 0, and left out of the file, for none, as in every sample run before they were
    /// counted).
    #[serde(default, skip_serializing_if = "crate::is_zero")]
    pub solver_recoveries: u64,
    /// Host name, if known.
    pub host: Option<String>,
    /// Seconds since the Unix epoch when the sample finished.
    pub finished_unix_s: u64,
}

/// One finished sample: `DIR/D{D}/L{L}/sample{index:05}.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    /// [`SAMPLE_FORMAT`].
    pub format: String,
    /// Campaign name.
    pub campaign: String,
    /// Campaign hash (of the physics that matters, [`Compat::hash`]).
    pub campaign_hash: String,
    /// Disorder exponent.
    #[serde(rename = "D")]
    pub d: f64,
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Index within (D, L), from 0.
    pub index: usize,
    /// Threshold seed (derived from the campaign's base seed).
    pub seed: u64,
    /// How it was computed.
    pub provenance: Provenance,
    /// The physics: `fracture::SampleSummary` (`broken` = breaks, `heights`, W's, solver…).
    pub summary: SampleSummary,
}

impl SampleRecord {
    /// Which sample of its campaign this is.
    pub fn sample(&self) -> SampleId {
        SampleId {
            d: self.d,
            l: self.l,
            index: self.index,
            seed: self.seed,
        }
    }
}

/// Fit window of one disorder in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisorderFit {
    /// Disorder exponent.
    pub disorder: f64,
    /// Fit window (sizes `min_l ≤ L ≤ max_l`).
    #[serde(flatten)]
    pub window: SizeWindow,
}

/// Planned samples at one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizePlan {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Samples per disorder.
    pub samples: usize,
}

/// `DIR/campaign.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// Campaign name.
    pub name: String,
    /// Campaign hash.
    pub hash: String,
    /// What the hash covers.
    pub compat: Compat,
    /// Seed rule in words.
    pub seed_rule: String,
    /// Disorders.
    pub disorders: Vec<f64>,
    /// Sizes and samples per size.
    pub sizes: Vec<SizePlan>,
    /// Fit window per disorder.
    pub fit: Vec<DisorderFit>,
    /// Campaign file as given on the command line.
    pub campaign_file: String,
    /// SHA-256 of the campaign file's bytes.
    pub campaign_file_sha256: String,
}

impl Manifest {
    /// The manifest of a campaign.
    pub fn of(campaign: &Campaign, file: &Path) -> Self {
        Self {
            format: MANIFEST_FORMAT.into(),
            name: campaign.name.clone(),
            hash: campaign.hash(),
            compat: campaign.compat.clone(),
            seed_rule: SEED_RULE.into(),
            disorders: campaign.disorders.clone(),
            sizes: campaign
                .sizes
                .iter()
                .map(|&l| SizePlan {
                    l,
                    samples: campaign.samples[&l],
                })
                .collect(),
            fit: campaign
                .fits
                .iter()
                .map(|&(disorder, window)| DisorderFit { disorder, window })
                .collect(),
            campaign_file: file.display().to_string(),
            campaign_file_sha256: campaign.file_sha256.clone(),
        }
    }

    /// Reads `DIR/campaign.json` (`None` if absent).
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = dir.join(MANIFEST_FILE);
        let text = match fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(CampaignError::io("read", path, e)),
        };
        let m: Manifest = serde_json::from_str(&text).map_err(|source| CampaignError::Parse {
            path: path.clone(),
            what: "a campaign manifest",
            source,
        })?;
        if m.format != MANIFEST_FORMAT {
            return Err(CampaignError::Invalid(format!(
                "{} has format {}, expected {MANIFEST_FORMAT}",
                path.display(),
                m.format
            )));
        }
        Ok(Some(m))
    }

    /// The manifest `dir/campaign.json` should hold for `campaign` (read from `file`), when
    /// it differs from the stored one (none yet, or a grown campaign); refuses a directory
    /// that holds an incompatible campaign ([`CampaignError::Incompatible`]). Writes nothing.
    pub fn update(campaign: &Campaign, file: &Path, dir: &Path) -> Result<Option<Manifest>> {
        let new = Manifest::of(campaign, file);
        if let Some(old) = Manifest::read(dir)? {
            if old.hash != new.hash {
                let diffs = old.compat.differences(&new.compat).join("; ");
                return Err(CampaignError::Incompatible(format!(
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
                )));
            }
            if old == new {
                return Ok(None);
            }
        }
        Ok(Some(new))
    }

    /// Writes this manifest to `dir/campaign.json` atomically (removing what interrupted
    /// writes of it left, [`remove_leftovers`]).
    pub fn write(&self, dir: &Path) -> Result<()> {
        remove_leftovers(dir, MANIFEST_FILE);
        let text = serde_json::to_string_pretty(self)?;
        write_atomic(&dir.join(MANIFEST_FILE), text.as_bytes())
    }

    /// Planned samples per (D, L) at size `l` (0 if not planned).
    pub fn planned(&self, l: usize) -> usize {
        self.sizes
            .iter()
            .find(|s| s.l == l)
            .map_or(0, |s| s.samples)
    }

    /// The fit window of disorder `d`, if this campaign has `d`.
    pub fn fit_of(&self, d: f64) -> Option<SizeWindow> {
        self.fit.iter().find(|f| f.disorder == d).map(|f| f.window)
    }
}

/// Directory of the results at (D, L).
pub fn size_dir(dir: &Path, d: f64, l: usize) -> PathBuf {
    dir.join(format!("D{d}")).join(format!("L{l}"))
}

/// File name of sample `index`.
pub fn sample_file_name(index: usize) -> String {
    format!("sample{index:05}.json")
}

/// Path of a sample's result file.
pub fn sample_path(dir: &Path, s: &SampleId) -> PathBuf {
    size_dir(dir, s.d, s.l).join(sample_file_name(s.index))
}

/// Writes `bytes` to `path` atomically: temporary file in the same directory, fsync, rename,
/// fsync of the directory.
///
/// # Errors
/// [`CampaignError::Io`] naming `path` and the step that failed (`create` the directory or
/// the temporary file, `write`, `sync`, `rename`), with the system's error as its source (a
/// full disk: "No space left on device"; a file size limit: "File too large"). On any
/// error the temporary file is removed and `path` is left as it was: the complete old file,
/// or none.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary_path(path).map_err(|e| CampaignError::io("write", path, e))?;
    let dir = tmp.parent().expect("a temporary path has a parent");
    fs::create_dir_all(dir).map_err(|e| CampaignError::io("create", dir, e))?;
    let write = || -> std::result::Result<(), (&'static str, std::io::Error)> {
        let mut f = fs::File::create(&tmp).map_err(|e| ("create", e))?;
        f.write_all(bytes).map_err(|e| ("write", e))?;
        f.sync_all().map_err(|e| ("sync", e))?;
        drop(f);
        fs::rename(&tmp, path).map_err(|e| ("rename into place", e))?;
        // Make the rename itself durable; not every filesystem supports syncing directories.
        if let Ok(d) = fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    };
    write().map_err(|(action, e)| {
        let _ = fs::remove_file(&tmp);
        CampaignError::io(action, path, e)
    })
}

/// The temporary name of a write of `path`: `.{name}.{host}-{pid}.tmp` in the same directory
/// (host and pid make it unique even for shards on several nodes of a shared filesystem
/// writing the same manifest).
pub(crate) fn temporary_path(path: &Path) -> std::io::Result<PathBuf> {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "a result path has a parent directory and a file name",
        ));
    };
    let name = name.to_string_lossy();
    Ok(dir.join(format!(
        ".{name}.{}-{}.tmp",
        temporary_host(),
        std::process::id()
    )))
}

/// This host's name as temporary file names carry it: ASCII letters, digits and `-` only.
fn temporary_host() -> String {
    host_name()
        .unwrap_or_default()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect()
}

/// State of one sample's result file.
#[derive(Debug, Clone, PartialEq)]
pub enum FileState {
    /// Finished and valid.
    Done(Box<SampleRecord>),
    /// No file.
    Missing,
    /// A file that is not a valid result for this sample (to be redone).
    Invalid(String),
}

/// Checks the result file of sample `s` against the campaign.
pub fn check_sample(path: &Path, s: &SampleId, hash: &str, compat: &Compat) -> FileState {
    let text = match fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return FileState::Missing,
        Err(e) => return FileState::Invalid(format!("unreadable: {e}")),
    };
    let r: SampleRecord = match serde_json::from_slice(&text) {
        Ok(r) => r,
        Err(e) => return FileState::Invalid(format!("does not parse: {e}")),
    };
    let problem = if r.format != SAMPLE_FORMAT {
        Some(format!("format {}", r.format))
    } else if r.campaign_hash != hash {
        Some(format!(
            "campaign hash {} (expected {hash})",
            r.campaign_hash
        ))
    } else if r.d.to_bits() != s.d.to_bits() || r.l != s.l || r.index != s.index || r.seed != s.seed
    {
        Some(format!(
            "holds D = {}, L = {}, index {}, seed {}",
            r.d, r.l, r.index, r.seed
        ))
    } else if r.summary.l != s.l
        || r.summary.d.to_bits() != s.d.to_bits()
        || r.summary.seed != s.seed
        || result_defining(r.summary.solver) != result_defining(compat.solver)
        || r.summary.params != compat.params
        || r.summary.heights.len() != s.l
        || r.summary.heights.iter().any(|row| row.len() != s.l)
    {
        Some("summary does not match the sample".to_string())
    } else {
        None
    };
    match problem {
        Some(p) => FileState::Invalid(p),
        None => FileState::Done(Box::new(r)),
    }
}

/// How old a leftover temporary file must be before it is removed when its writer cannot be
/// asked whether it still runs (another host, or a name that does not say): a write takes
/// well under a second, so a temporary file an hour old is a crash's.
pub const LEFTOVER_AGE: Duration = Duration::from_secs(3600);

/// Removes the leftovers of interrupted writes of file `name` in `dir`: the temporary files
/// `.{name}.{host}-{pid}.tmp` of [`write_atomic`] and `.{name}.{host}-{pid}.{n}.tmp` of a
/// claim ([`claim`]); returns how many were removed.
///
/// A write in progress is left alone, so that a process starting beside another one in the
/// same directory never pulls a file from under it: a temporary file of this host is removed
/// when its process no longer exists, any other (another host's, or one whose name does not
/// say) once it is older than [`LEFTOVER_AGE`].
pub fn remove_leftovers(dir: &Path, name: &str) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    let prefix = format!(".{name}.");
    let here = temporary_host();
    let writer_is_gone = |file_name: &str| -> bool {
        let Some(writer) = file_name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|rest| rest.split('.').next())
        else {
            return false;
        };
        match writer.rsplit_once('-') {
            Some((host, pid)) if host == here => pid
                .parse::<u32>()
                .is_ok_and(|pid| pid != std::process::id() && !claim::process_exists(pid)),
            _ => false,
        }
    };
    let is_old = |e: &fs::DirEntry| {
        e.metadata()
            .and_then(|m| m.modified())
            .is_ok_and(|t| t.elapsed().is_ok_and(|age| age > LEFTOVER_AGE))
    };
    entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name();
            let n = n.to_string_lossy();
            n.starts_with(&prefix) && n.ends_with(".tmp") && (writer_is_gone(&n) || is_old(e))
        })
        .filter(|e| fs::remove_file(e.path()).is_ok())
        .count()
}

/// Every sample record file under a results directory: `D*/L*/sample*.json`.
pub fn result_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let subdirs = |p: &Path, prefix: &str| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = fs::read_dir(p)
            .map_err(|e| CampaignError::io("list", p, e))?
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
            .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
            .map(|e| e.path())
            .collect();
        v.sort();
        Ok(v)
    };
    for d in subdirs(dir, "D")? {
        for l in subdirs(&d, "L")? {
            let mut files: Vec<PathBuf> = fs::read_dir(&l)
                .map_err(|e| CampaignError::io("list", &l, e))?
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| {
                    p.file_name().is_some_and(|n| {
                        let n = n.to_string_lossy();
                        n.starts_with("sample") && n.ends_with(".json")
                    })
                })
                .collect();
            files.sort();
            out.extend(files);
        }
    }
    Ok(out)
}

/// Host name from the kernel, if readable.
pub fn host_name() -> Option<String> {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

/// What the results directory holds of one selected sample ([`survey`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Found {
    /// Finished and valid.
    Done(Box<SampleRecord>),
    /// Not finished: what its saved state says, and the live claim of another process that
    /// runs it, if one holds it.
    Missing {
        /// Its state file ([`state`]), if there is one.
        state: StateFound,
        /// A live claim of another process ([`claim`]).
        claimed: Option<claim::Claim>,
    },
    /// A file that a run would redo (the reason).
    Invalid(String),
}

/// What a survey found of the saved state of a sample that is not finished.
#[derive(Debug, Clone, PartialEq)]
pub enum StateFound {
    /// No state file: a run starts the sample from its first break.
    Absent,
    /// A state of this sample and campaign, checksum verified: a run resumes from it.
    Resumable(state::Checkpoint),
    /// A state file that a run would not resume from (damaged, cut short, of another
    /// campaign or sample: [`state::load`]'s message); the sample runs from the start.
    Unusable(String),
}

/// What `dir` holds of each of the `selected` samples of the campaign with this `hash` and
/// `compat` record, claims judged by `claimant`; reads only. Each saved state is read and
/// verified whole ([`state::load`]; about 0.1 s at L = 32), so that the survey says where a
/// sample stands only when a run would resume from there.
pub fn survey(
    dir: &Path,
    selected: &[SampleId],
    hash: &str,
    compat: &Compat,
    claimant: &claim::Claimant,
) -> Vec<(SampleId, Found)> {
    selected
        .iter()
        .map(|s| {
            let found = match check_sample(&sample_path(dir, s), s, hash, compat) {
                FileState::Done(r) => Found::Done(r),
                FileState::Missing => Found::Missing {
                    state: match state::load(&state::state_path(dir, s), s, hash) {
                        Ok(None) => StateFound::Absent,
                        Ok(Some(saved)) => StateFound::Resumable(saved.checkpoint()),
                        Err(e) => StateFound::Unusable(e.chain()),
                    },
                    claimed: claimant.live_claim(dir, s),
                },
                FileState::Invalid(why) => Found::Invalid(why),
            };
            (*s, found)
        })
        .collect()
}
