//! The plain data the analysis reads: per disorder, per size, per sample.
//!
//! Contract: nothing here knows where the numbers came from (a campaign's files, a
//! simulation in memory, a measured surface). A [`Sample`] holds its widths as the
//! [`roughness::Roughness`] of its crack surface (W, W_x, W_y), the surface itself for the
//! local measures and the pictures, its fracture statistics as numbers ([`SampleFracture`])
//! and what it cost; a [`SizeSamples`] holds the samples of one L in a fixed order (the
//! ensemble means and the bootstrap draws follow that order, so the same order gives the
//! same bits); a [`DisorderSamples`] holds the sizes of one disorder and the window of its
//! headline fit.

use roughness::{Boundary, HeightMap, Roughness};

use crate::windows::SizeWindow;

/// One simulated (or measured) sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its index among the samples of its size (the pictures show the lowest).
    pub index: usize,
    /// The seed it was simulated with (reported beside its picture).
    pub seed: u64,
    /// W, W_x and W_y of its crack surface, traces detrended as [`SizeSamples::boundary`]
    /// says.
    pub widths: Roughness,
    /// The crack surface `h(x, y)`.
    pub heights: HeightMap,
    /// Its fracture statistics.
    pub fracture: SampleFracture,
    /// Wall time of the run, seconds.
    pub wall_time_s: f64,
    /// CPU time of the run, seconds (its wall time where none was recorded).
    pub cpu_time_s: f64,
}

/// The fracture statistics of one sample, as numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleFracture {
    /// Largest force the sample carried.
    pub peak_force: f64,
    /// Beams broken up to the split.
    pub broken: usize,
    /// Bursts and damage, when the sample records them (`None`: missing, never zero).
    pub statistics: Option<BreakStatistics>,
}

/// Bursts and damage of one run (`fracture::FractureStatistics` as plain numbers).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BreakStatistics {
    /// Step (from 1) of the break of peak force.
    pub peak_step: usize,
    /// Burst sizes under displacement control, over the whole run.
    pub bursts_displacement: Vec<usize>,
    /// Burst sizes under force control, over the breaks before the peak.
    pub bursts_force: Vec<usize>,
    /// The crack plane `c`: the mean crack height rounded to the nearest integer.
    pub crack_plane: usize,
    /// Breaks before the break of peak force, per plane `z` of the beam's lower node.
    pub damage_before_peak: Vec<usize>,
    /// All breaks of the run, per plane `z` of the beam's lower node.
    pub damage_whole_run: Vec<usize>,
}

/// The samples of one lattice size.
#[derive(Debug, Clone, PartialEq)]
pub struct SizeSamples {
    /// Lattice size L.
    pub l: usize,
    /// Samples planned (0 when there is no plan; the tables then show the count alone).
    pub planned: usize,
    /// How the traces of these surfaces are detrended (periodic for periodic sides).
    pub boundary: Boundary,
    /// The samples, in the order their means are summed.
    pub samples: Vec<Sample>,
}

/// The samples of one disorder.
#[derive(Debug, Clone, PartialEq)]
pub struct DisorderSamples {
    /// Disorder exponent D.
    pub disorder: f64,
    /// The window of the headline fit (a rule fixed before the data, not tuned on them).
    pub window: SizeWindow,
    /// Its sizes, distinct (any order: the analysis sorts them by L).
    pub sizes: Vec<SizeSamples>,
}
