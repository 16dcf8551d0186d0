//! Writing results so that an interrupted run never leaves a file that looks complete.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use fracture::{BreakEvent, SampleSummary, ThresholdSet};

/// The run's summary (written last: its presence marks a finished run).
pub const SUMMARY_FILE: &str = "summary.json";
/// One JSON line per break, in order.
pub const EVENTS_FILE: &str = "events.jsonl";
/// The beams' thresholds (written first).
pub const THRESHOLDS_FILE: &str = "thresholds.json";
/// The files of a finished run.
pub const RUN_FILES: [&str; 3] = [SUMMARY_FILE, EVENTS_FILE, THRESHOLDS_FILE];

/// One line of `events.jsonl` (with its newline).
pub fn event_line(event: &BreakEvent) -> String {
    let mut line = serde_json::to_string(event).expect("events serialise");
    line.push('\n');
    line
}

/// The bytes of `summary.json`.
pub fn summary_bytes(summary: &SampleSummary) -> Result<Vec<u8>> {
    Ok(serde_json::to_string_pretty(summary)?.into_bytes())
}

/// Writes the three files of a finished run into `dir` as `beamfrac run` does (the same
/// bytes, in the same order: thresholds, events, `summary` — the bytes of `summary.json`,
/// [`summary_bytes`] — last), refusing a directory that holds another run unless `force`,
/// or that another process is writing ([`crate::dir_claim`]).
pub fn write_run(
    dir: &Path,
    thresholds: &ThresholdSet,
    events: &[BreakEvent],
    summary: &[u8],
    force: bool,
) -> Result<()> {
    let _claim = crate::dir_claim::claim(dir)?;
    prepare_dir(dir, force)?;
    crate::vtk::remove_stale(dir)?;
    write_atomic(&dir.join(THRESHOLDS_FILE), thresholds.to_json().as_bytes())?;
    let mut file = AtomicFile::create(&dir.join(EVENTS_FILE))?;
    for event in events {
        file.writer()
            .write_all(event_line(event).as_bytes())
            .with_context(|| format!("cannot write {}", dir.join(EVENTS_FILE).display()))?;
    }
    file.commit()?;
    write_atomic(&dir.join(SUMMARY_FILE), summary)
}

/// Creates `dir`, refusing one that holds another run, or the saved state of a stopped one,
/// unless `force` (which removes them).
pub fn prepare_dir(dir: &Path, force: bool) -> Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            bail!(
                "output path {} exists and is not a directory",
                dir.display()
            );
        }
        let state = dir.join(crate::saved_run::RUN_STATE_FILE);
        if state.exists() && !force {
            bail!(
                "output directory {} holds the saved state of a stopped run ({}): pass --resume \
                 (and no other inputs) to continue it, or --force to start over",
                dir.display(),
                crate::saved_run::RUN_STATE_FILE
            );
        }
        let existing: Vec<_> = RUN_FILES.iter().filter(|f| dir.join(f).exists()).collect();
        if !existing.is_empty() && !force {
            bail!(
                "output directory {} already holds a run ({}); choose another or pass --force",
                dir.display(),
                existing
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        for f in RUN_FILES.iter().chain([&crate::saved_run::RUN_STATE_FILE]) {
            let p = dir.join(f);
            if p.exists() {
                fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
            }
        }
    } else {
        fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    Ok(())
}

/// Writes `contents` to `path` atomically: a temporary file in the same directory, flushed and
/// synced, then renamed.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let mut w = AtomicFile::create(path)?;
    w.writer()
        .write_all(contents)
        .with_context(|| format!("cannot write {}", path.display()))?;
    w.commit()
}

/// The temporary name under which [`AtomicFile`] writes `target`: `<dir>/.<name>.partial`.
pub fn partial_path(target: &Path) -> Result<PathBuf> {
    let name = target
        .file_name()
        .context("output file has no name")?
        .to_string_lossy();
    Ok(target.with_file_name(format!(".{name}.partial")))
}

/// A file written under a temporary name and renamed into place by [`commit`](Self::commit).
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Opens [`partial_path`]`(target)` for writing.
    pub fn create(target: &Path) -> Result<Self> {
        let temp = partial_path(target)?;
        let file =
            File::create(&temp).with_context(|| format!("cannot create {}", temp.display()))?;
        Ok(Self {
            target: target.to_path_buf(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer is open until commit")
    }

    /// Flushes, syncs and renames into place. On an error (a full disk: "No space left on
    /// device") the message names the file and the step, and the temporary file is removed:
    /// the target is left as it was.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("commit once");
        let target = self.target.display().to_string();
        let done = w
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write {target}"))
            .and_then(|file| {
                file.sync_all()
                    .with_context(|| format!("cannot sync {target}"))
            })
            .and_then(|()| {
                fs::rename(&self.temp, &self.target)
                    .with_context(|| format!("cannot move {target} into place"))
            });
        if done.is_err() {
            let _ = fs::remove_file(&self.temp);
        }
        done
    }
}

impl Drop for AtomicFile {
    /// A file never committed (the run failed or was stopped) leaves nothing behind.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.temp);
        }
    }
}
