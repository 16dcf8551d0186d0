//! A finished run directory read back (`beamfrac export`, `beamfrac render`).
//!
//! A run is finished when `summary.json` is there: `beamfrac run` writes it last, after
//! `thresholds.json` and `events.jsonl` (docs/model.md "Files"). The three files must agree (same L,
//! D and seed; as many events as `broken`); [`crate::vtk::RunPicture`] checks the rest (every
//! break names a beam of the lattice once, and the crack surface they leave is `heights`).

use std::path::Path;

use anyhow::{Context, Result, bail};
use fracture::{BreakEvent, ThresholdSet};
use roughness::HeightMap;
use serde::Deserialize;

use crate::args::ExportArgs;
use crate::vtk::{LATTICE_FILE, RunPicture, SURFACE_FILE};

/// The fields of `summary.json` read here (others are ignored, so that summaries with more
/// fields load too).
#[derive(Debug, Deserialize)]
pub struct SummaryHead {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Disorder exponent.
    #[serde(rename = "D")]
    pub d: f64,
    /// Seed of the thresholds.
    pub seed: u64,
    /// Number of broken beams.
    pub broken: usize,
    /// Crack surface, `heights[x][y]`.
    pub heights: Vec<Vec<f64>>,
    /// Depth of the edge notch (absent, 0, for runs without one).
    #[serde(default)]
    pub notch: usize,
}

/// The three files of a finished run.
pub struct FinishedRun {
    /// `thresholds.json`.
    pub thresholds: ThresholdSet,
    /// `events.jsonl`, in order.
    pub events: Vec<BreakEvent>,
    /// What is used of `summary.json`.
    pub summary: SummaryHead,
    /// `summary.json`'s `heights`.
    pub heights: HeightMap,
}

impl FinishedRun {
    /// Reads `dir`, with one-line errors naming the file at fault.
    pub fn load(dir: &Path) -> Result<Self> {
        if !dir.is_dir() {
            bail!("{} is not a directory", dir.display());
        }
        let summary_path = dir.join("summary.json");
        if !summary_path.exists() {
            if crate::saved_run::state_path(dir).exists() {
                bail!(
                    "{} holds an unfinished run (no summary.json): it was stopped before the \
                     cube split with its state saved, and `beamfrac run --out {} --resume` \
                     continues it",
                    dir.display(),
                    dir.display()
                );
            }
            if dir.join("thresholds.json").exists() {
                bail!(
                    "{} holds an unfinished run (no summary.json): the run was stopped before \
                     the cube split",
                    dir.display()
                );
            }
            bail!("{} holds no run (no summary.json)", dir.display());
        }
        let summary: SummaryHead = serde_json::from_str(&read(&summary_path)?)
            .with_context(|| format!("{} is not a beamfrac summary", summary_path.display()))?;
        let heights = HeightMap::from_nested(&summary.heights)
            .with_context(|| format!("in {}", summary_path.display()))?;

        let thresholds_path = dir.join("thresholds.json");
        let thresholds = ThresholdSet::from_json(&read(&thresholds_path)?)
            .with_context(|| format!("in {}", thresholds_path.display()))?;
        let l = thresholds.lattice().size();
        if (summary.l, summary.seed) != (l, thresholds.seed())
            || summary.d.to_bits() != thresholds.disorder().to_bits()
        {
            bail!(
                "{} (L = {}, D = {}, seed {}) and {} (L = {l}, D = {}, seed {}) are not the same \
                 sample",
                summary_path.display(),
                summary.l,
                summary.d,
                summary.seed,
                thresholds_path.display(),
                thresholds.disorder(),
                thresholds.seed()
            );
        }
        if (heights.lx(), heights.ly()) != (l, l) {
            bail!(
                "{}: heights are {} × {}, not L × L = {l} × {l}",
                summary_path.display(),
                heights.lx(),
                heights.ly()
            );
        }

        let events_path = dir.join("events.jsonl");
        let events = read(&events_path)?
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty())
            .map(|(i, line)| {
                serde_json::from_str::<BreakEvent>(line)
                    .with_context(|| format!("{} line {}", events_path.display(), i + 1))
            })
            .collect::<Result<Vec<_>>>()?;
        if events.len() != summary.broken {
            bail!(
                "{} has {} breaks but {} says {}",
                events_path.display(),
                events.len(),
                summary_path.display(),
                summary.broken
            );
        }
        Ok(Self {
            thresholds,
            events,
            summary,
            heights,
        })
    }

    /// The VTK view of the run; errors name `dir` when the files disagree.
    pub fn picture(&self, dir: &Path) -> Result<RunPicture<'_>> {
        RunPicture::new(
            &self.thresholds,
            &self.events,
            &self.heights,
            self.summary.notch,
        )
        .with_context(|| format!("{}: events.jsonl and summary.json disagree", dir.display()))
    }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// `beamfrac export DIR`.
pub fn export(args: ExportArgs) -> Result<()> {
    let run = FinishedRun::load(&args.dir)?;
    let out = args.out.as_deref().unwrap_or(args.dir.as_path());
    // the directory written into is claimed as a run's is (a run's own directory, by default)
    let _claim = crate::dir_claim::claim(out)?;
    run.picture(&args.dir)?.write(out)?;
    if !args.quiet {
        println!(
            "Wrote {} and {} to {}.",
            LATTICE_FILE,
            SURFACE_FILE,
            out.display()
        );
    }
    Ok(())
}
