//! The `summary.json` record of one sample (docs/model.md "Files").
//!
//! The model variants (docs/model.md "Model variants") are recorded too: the failure criterion by
//! its name (`criterion`, for the default the name it always had) and the notch depth
//! (`notch`), and the sides (`sides`, only when periodic; a periodic sample's `w_x`, `w_y`,
//! `w` come from traces with only their mean removed), and the geometry (`geometry`, only for a
//! cylinder, docs/model.md "Torsion of a cylinder", with its crack's `morphology`). A variant at its default is left out of the file (`notch` appears only when
//! it is not 0), so that the summaries of default runs stay byte for byte as they were and
//! old files read as default runs.

use beam_fem::BeamParams;
use lattice::{Geometry, Sides};
use serde::{Deserialize, Serialize};

use crate::morphology::records_morphology;
use crate::{
    CrackMorphology, CriterionKind, FractureStatistics, RunResult, SolverSettings, ThresholdSet,
};

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleSummary {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Disorder exponent.
    #[serde(rename = "D")]
    pub d: f64,
    /// Seed of the thresholds.
    pub seed: u64,
    /// Number of broken beams (including the final one).
    pub broken: usize,
    /// Largest force over the breaks.
    pub peak_force: f64,
    /// λ of the break with the largest force.
    pub lambda_at_peak: f64,
    /// Roughness along X traces.
    pub w_x: f64,
    /// Roughness along Y traces.
    pub w_y: f64,
    /// `√((W_x² + W_y²)/2)`.
    pub w: f64,
    /// Crack surface, `heights[x][y]`.
    pub heights: Vec<Vec<f64>>,
    /// Bursts, damage profiles and the break of peak force; `None` in files written before
    /// they were recorded (never read as zeros).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statistics: Option<FractureStatistics>,
    /// Beam constants.
    pub params: BeamParams,
    /// Solver used.
    pub solver: SolverSettings,
    /// Failure criterion used.
    pub criterion: String,
    /// Depth of the edge notch removed before loading (0, and left out of the file, for
    /// none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub notch: usize,
    /// Side faces of the lattice (open, and left out of the file, by default).
    #[serde(default, skip_serializing_if = "is_open")]
    pub sides: Sides,
    /// The body (docs/model.md "Torsion of a cylinder"): the cube, and left out of the file,
    /// by default; for a cylinder `peak_force` is the peak torque, `w_x`, `w_y`, `w` are over
    /// the chords and the heights outside it are 0 (its bottom nodes), not measurements.
    #[serde(default, skip_serializing_if = "is_cube")]
    pub geometry: Geometry,
    /// The crack's morphology (docs/model.md "Crack morphology"), recorded for a cylinder
    /// only (the cube's summary is left as it was; [`crate::crack_morphology`] gives it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub morphology: Option<CrackMorphology>,
    /// Program version.
    pub version: String,
}

impl SampleSummary {
    /// The summary of a run that split the body under `criterion`; `None` if it was
    /// interrupted.
    pub fn new(
        thresholds: &ThresholdSet,
        result: &RunResult,
        params: BeamParams,
        solver: SolverSettings,
        criterion: CriterionKind,
    ) -> Option<Self> {
        let (heights, r) = (result.heights.as_ref()?, result.roughness?);
        let peak = result.peak()?;
        let l = thresholds.lattice().size();
        let geometry = thresholds.lattice().geometry();
        let morphology = if records_morphology(geometry) {
            crate::crack_morphology(thresholds, criterion, &result.events, heights).ok()
        } else {
            None
        };
        Some(Self {
            l,
            d: thresholds.disorder(),
            seed: thresholds.seed(),
            broken: result.events.len(),
            peak_force: peak.force,
            lambda_at_peak: peak.lambda,
            w_x: r.w_x,
            w_y: r.w_y,
            w: r.w,
            heights: heights.to_nested(),
            statistics: FractureStatistics::with_mean_height(
                l,
                &result.events,
                crate::mean_crack_height(thresholds.lattice(), heights),
            ),
            params,
            solver,
            criterion: criterion.name().to_string(),
            notch: 0,
            sides: thresholds.lattice().sides(),
            geometry,
            morphology,
            version: env!("CARGO_PKG_VERSION").to_string(),
        })
    }

    /// The same summary for a sample with an edge notch of depth `notch`
    /// ([`RunSettings::notch`](crate::RunSettings::notch)).
    pub fn with_notch(self, notch: usize) -> Self {
        Self { notch, ..self }
    }
}

fn is_open(s: &Sides) -> bool {
    *s == Sides::Open
}

fn is_cube(g: &Geometry) -> bool {
    *g == Geometry::Cube
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}
