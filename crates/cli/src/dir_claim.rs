//! One process at a time in a run's output directory.
//!
//! Two `beamfrac run` (or a run and a Python `save`) writing into one directory would write
//! the same temporary files: the events of one could end up beside the summary of the
//! other, or garbled. So a process claims the directory before it writes there: the file
//! [`CLAIM_FILE`], a campaign sample's claim ([`campaign::store::claim`]: host, process id,
//! start time and Slurm task, created atomically), removed when the process is done with the
//! directory. A second process finds it and is refused with who holds it; a claim left by a
//! killed process (this host, its process gone; or of any host, not refreshed for an hour:
//! [`DEFAULT_MAX_AGE`](campaign::store::claim::DEFAULT_MAX_AGE)) is taken over. A run
//! refreshes its claim at each save of its state ([`crate::saved_run::StateSaver`]).
//!
//! Once it holds the claim, a process removes what a killed writer left behind: the
//! temporary files of an interrupted claim or refresh (whose writers are gone,
//! [`campaign::store::remove_leftovers`]) and the `.{file}.partial` of the run's files and
//! state ([`crate::output::AtomicFile`]), which no other process can be writing now.
//!
//! # Reference
//! The rules of claims are those of campaign samples (`campaign::store::claim`, module docs).

use std::path::Path;

use anyhow::{Context, Result, bail};
use campaign::store::claim::{Attempt, ClaimGuard, Claimant};

use crate::output::{RUN_FILES, partial_path};
use crate::saved_run::RUN_STATE_FILE;

/// The claim file in an output directory (hidden: not a result).
pub const CLAIM_FILE: &str = ".beamfrac-run.claim";

/// Creates `dir` if needed and claims it for this process until the guard is dropped.
///
/// # Errors
/// `dir` is a file, not a directory; the directory is claimed by another live process (its host and process id named), or the
/// claim cannot be written (the file and the reason named).
pub fn claim(dir: &Path) -> Result<ClaimGuard> {
    if dir.exists() && !dir.is_dir() {
        bail!(
            "output path {} exists and is not a directory",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    match Claimant::this_process().claim_file(dir.join(CLAIM_FILE))? {
        Attempt::Claimed(guard) => {
            remove_leftovers(dir);
            Ok(guard)
        }
        Attempt::Busy(holder) => bail!(
            "{} is in use by another beamfrac process ({}): wait for it to end, or stop it \
             (a claim in {} whose process is gone is taken over)",
            dir.display(),
            holder.holder(),
            CLAIM_FILE
        ),
    }
}

/// Removes the leftovers of killed writers in `dir`, whose claim this process holds (module
/// docs); what cannot be removed stays (a hidden file, never read as a result).
fn remove_leftovers(dir: &Path) {
    campaign::store::remove_leftovers(dir, CLAIM_FILE);
    for file in RUN_FILES.iter().chain([&RUN_STATE_FILE]) {
        if let Ok(partial) = partial_path(&dir.join(file)) {
            let _ = std::fs::remove_file(partial);
        }
    }
}
