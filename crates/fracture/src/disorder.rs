//! Quenched disorder: two breaking thresholds per beam, `t = r^D`.
//!
//! `r` is uniform on (0, 1]; `D > 0` gives thresholds in (0, 1] with a tail toward weak beams,
//! `D < 0` thresholds ≥ 1 with a tail toward strong ones, `D = 0` all thresholds 1 (paper
//! Eqs. 21–22).
//!
//! # The random stream
//! Counter-based, so a beam's thresholds depend only on `(seed, beam slot)`, never on the
//! order in which beams are visited or on threads. For slot `b` a xoshiro256++ generator is
//! seeded (little-endian bytes) with the four 64-bit words
//! `w0 = mix(seed ^ mix(b))`, `w1 = mix(w0 ^ b)`, `w2 = mix(w1 ^ seed)`,
//! `w3 = mix(w2 ^ 0x62656d66)`, where `mix` is the SplitMix64 step (add `0x9e3779b97f4a7c15`,
//! then its finaliser), so every word depends on both the seed and the slot. The generator's
//! first output gives `t_A`, its second `t_M`, each as `r = ((x >> 11) + 1) · 2⁻⁵³` (uniform
//! on (0, 1]), then `t = r^D` (`powf`).
//! Slots without a beam get no thresholds.

use lattice::{BeamId, Lattice};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::FractureError;

/// The two thresholds of one beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    /// Axial threshold `t_A` (pure tension or compression).
    pub axial: f64,
    /// Bending threshold `t_M` (pure bending).
    pub bending: f64,
}

/// Thresholds of every beam of a lattice, with the disorder and seed they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdSet {
    lattice: Lattice,
    disorder: f64,
    seed: u64,
    /// Per slot; `None` where the slot holds no beam.
    values: Vec<Option<Threshold>>,
}

/// `thresholds.json` (SPEC "Files").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdsFile {
    /// Lattice size.
    #[serde(rename = "L")]
    pub l: usize,
    /// Disorder exponent.
    #[serde(rename = "D")]
    pub d: f64,
    /// Seed of the stream.
    pub seed: u64,
    /// Axial thresholds per beam slot (`null` where no beam).
    #[serde(rename = "t_A")]
    pub t_a: Vec<Option<f64>>,
    /// Bending thresholds per beam slot (`null` where no beam).
    #[serde(rename = "t_M")]
    pub t_m: Vec<Option<f64>>,
}

/// The SplitMix64 finaliser (a bijection on u64).
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The generator of beam slot `b` under `seed`.
fn beam_stream(seed: u64, b: BeamId) -> Xoshiro256PlusPlus {
    let b = b as u64;
    let w0 = splitmix64(seed ^ splitmix64(b));
    let w1 = splitmix64(w0 ^ b);
    let w2 = splitmix64(w1 ^ seed);
    let w3 = splitmix64(w2 ^ 0x6265_6d66);
    let words = [w0, w1, w2, w3];
    let mut bytes = [0u8; 32];
    for (chunk, w) in bytes.chunks_exact_mut(8).zip(words) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    Xoshiro256PlusPlus::from_seed(bytes)
}

/// Uniform on (0, 1] with 53 random bits.
fn unit_open_closed(x: u64) -> f64 {
    ((x >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `r^D`, exactly 1 for `D = 0`.
pub fn threshold_from_uniform(r: f64, d: f64) -> f64 {
    if d == 0.0 { 1.0 } else { r.powf(d) }
}

impl ThresholdSet {
    /// Draws the thresholds of every beam for disorder `D` and `seed`.
    pub fn generate(lattice: &Lattice, disorder: f64, seed: u64) -> Result<Self, FractureError> {
        check_disorder(disorder)?;
        let values = (0..lattice.slot_count())
            .map(|b| {
                lattice.beam_exists(b).then(|| {
                    let mut rng = beam_stream(seed, b);
                    let ra = unit_open_closed(rng.next_u64());
                    let rm = unit_open_closed(rng.next_u64());
                    Threshold {
                        axial: threshold_from_uniform(ra, disorder),
                        bending: threshold_from_uniform(rm, disorder),
                    }
                })
            })
            .collect();
        Ok(Self {
            lattice: *lattice,
            disorder,
            seed,
            values,
        })
    }

    /// The thresholds of beam `b` (`None` for a slot without a beam).
    #[inline]
    pub fn get(&self, b: BeamId) -> Option<Threshold> {
        self.values.get(b).copied().flatten()
    }

    /// The lattice.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// Disorder exponent `D`.
    pub fn disorder(&self) -> f64 {
        self.disorder
    }

    /// Seed of the stream (as recorded in a file for imported sets).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The `thresholds.json` form.
    pub fn to_file(&self) -> ThresholdsFile {
        ThresholdsFile {
            l: self.lattice.size(),
            d: self.disorder,
            seed: self.seed,
            t_a: self.values.iter().map(|t| t.map(|t| t.axial)).collect(),
            t_m: self.values.iter().map(|t| t.map(|t| t.bending)).collect(),
        }
    }

    /// Validates and imports a `thresholds.json` (e.g. to replay a sample). Every beam must
    /// have finite positive thresholds and every slot without a beam `null`.
    pub fn from_file(file: &ThresholdsFile) -> Result<Self, FractureError> {
        let lattice = Lattice::new(file.l)?;
        check_disorder(file.d)?;
        let slots = lattice.slot_count();
        for (name, v) in [("t_A", &file.t_a), ("t_M", &file.t_m)] {
            if v.len() != slots {
                return Err(FractureError::BadThresholds(format!(
                    "{name} has {} entries, a lattice of L = {} needs {slots} (3L³)",
                    v.len(),
                    file.l
                )));
            }
        }
        let mut values = Vec::with_capacity(slots);
        for b in 0..slots {
            let (ta, tm) = (file.t_a[b], file.t_m[b]);
            if lattice.beam_exists(b) {
                let (Some(axial), Some(bending)) = (ta, tm) else {
                    return Err(FractureError::BadThresholds(format!(
                        "beam {b} has a null threshold"
                    )));
                };
                for (name, t) in [("t_A", axial), ("t_M", bending)] {
                    if !(t.is_finite() && t > 0.0) {
                        return Err(FractureError::BadThresholds(format!(
                            "{name} of beam {b} is {t}: thresholds must be finite and positive"
                        )));
                    }
                }
                values.push(Some(Threshold { axial, bending }));
            } else {
                if ta.is_some() || tm.is_some() {
                    return Err(FractureError::BadThresholds(format!(
                        "slot {b} holds no beam but has a threshold"
                    )));
                }
                values.push(None);
            }
        }
        Ok(Self {
            lattice,
            disorder: file.d,
            seed: file.seed,
            values,
        })
    }

    /// Parses and validates `thresholds.json` text.
    pub fn from_json(text: &str) -> Result<Self, FractureError> {
        let file: ThresholdsFile = serde_json::from_str(text)
            .map_err(|e| FractureError::BadThresholds(format!("not a thresholds file: {e}")))?;
        Self::from_file(&file)
    }

    /// `thresholds.json` text (full f64 precision).
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.to_file()).expect("thresholds serialise")
    }
}

fn check_disorder(d: f64) -> Result<(), FractureError> {
    if d.is_finite() {
        Ok(())
    } else {
        Err(FractureError::BadDisorder(d))
    }
}
