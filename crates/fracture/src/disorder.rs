//! Quenched disorder: breaking thresholds per beam, `t = r^D`: `t_A` (axial) and `t_M`
//! (bending) of the paper, and `t_V` (shear) and `t_T` (torsion) for the criteria that use
//! them (docs/model.md "Model variants").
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
//!
//! `t_V` and `t_T` come from streams of their own, so that `t_A` and `t_M` of every
//! (seed, slot) are those drawn before they existed: the same construction with the last
//! constant `0x62656d66` replaced by `0x62656d76` for `t_V` and by `0x62656d74` for `t_T`
//! (`w3 = mix(w2 ^ tag)`, `w0`–`w2` as above); the first output of each generator gives the
//! threshold, by the same `r` and `t = r^D`.
//! Slots without a beam get no thresholds.
//!
//! # Files
//! `thresholds.json` holds the four arrays `t_A`, `t_M`, `t_V`, `t_T`. A file without
//! `t_V`/`t_T` (written before they existed) still loads, for the criteria that do not use
//! them: its set [`has_shear_torsion`](ThresholdSet::has_shear_torsion) is false, its
//! `shear` and `torsion` are NaN (so a misuse shows as a NaN, never as a number), and it is
//! written back with two arrays.
//!
//! A periodic lattice's wrap beams (docs/model.md "Model variants") draw their thresholds from their
//! slot like every other beam, so the beams an open lattice has get the same thresholds on
//! both. The file records `"sides": "periodic"` (left out for open sides, so that files of
//! open samples stay as they were and old files read as open); its `null` slots follow the
//! sides. A cylinder (docs/model.md "Torsion of a cylinder") is recorded the same way,
//! `"geometry": "cylinder"`: its beams draw from their slots too (so they have the thresholds
//! the cube's beams of those slots have), the slots of the beams it lacks are `null`.
//!
//! ```
//! use fracture::ThresholdSet;
//! use lattice::Lattice;
//!
//! let set = ThresholdSet::generate(&Lattice::new(3).unwrap(), 2.0, 42).unwrap();
//! let t = set.get(2).unwrap(); // the Z beam of node 0
//! assert!(t.shear > 0.0 && t.shear <= 1.0 && t.torsion > 0.0 && t.torsion <= 1.0);
//! assert!(set.has_shear_torsion());
//! ```

use lattice::{BeamId, Geometry, Lattice, Sides};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::FractureError;

/// The thresholds of one beam.
#[derive(Debug, Clone, Copy)]
pub struct Threshold {
    /// Axial threshold `t_A` (pure tension or compression).
    pub axial: f64,
    /// Bending threshold `t_M` (pure bending).
    pub bending: f64,
    /// Shear threshold `t_V` (NaN for a set read from a file without it).
    pub shear: f64,
    /// Torsion threshold `t_T` (NaN for a set read from a file without it).
    pub torsion: f64,
}

/// Equal values, NaN (a threshold a file did not have) equal to NaN.
impl PartialEq for Threshold {
    fn eq(&self, other: &Self) -> bool {
        let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        same(self.axial, other.axial)
            && same(self.bending, other.bending)
            && same(self.shear, other.shear)
            && same(self.torsion, other.torsion)
    }
}

/// Thresholds of every beam of a lattice, with the disorder and seed they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdSet {
    lattice: Lattice,
    disorder: f64,
    seed: u64,
    /// Per slot; `None` where the slot holds no beam.
    values: Vec<Option<Threshold>>,
    /// Whether `t_V` and `t_T` are known (false for a file without them).
    shear_torsion: bool,
}

/// `thresholds.json` (docs/model.md "Files").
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
    /// Shear thresholds per beam slot (`null` where no beam); absent in old files.
    #[serde(rename = "t_V", default, skip_serializing_if = "Option::is_none")]
    pub t_v: Option<Vec<Option<f64>>>,
    /// Torsion thresholds per beam slot (`null` where no beam); absent in old files.
    #[serde(rename = "t_T", default, skip_serializing_if = "Option::is_none")]
    pub t_t: Option<Vec<Option<f64>>>,
    /// Side faces of the lattice; left out (and read as open) for open sides.
    #[serde(default, skip_serializing_if = "is_open")]
    pub sides: Sides,
    /// The body cut from the cube (docs/model.md "Torsion of a cylinder"); left out (and read
    /// as the cube) for the cube.
    #[serde(default, skip_serializing_if = "is_cube")]
    pub geometry: Geometry,
}

fn is_open(s: &Sides) -> bool {
    *s == Sides::Open
}

fn is_cube(g: &Geometry) -> bool {
    *g == Geometry::Cube
}

/// The SplitMix64 step (add the golden gamma `0x9e3779b97f4a7c15`, then the finaliser; a
/// bijection on u64): the mixer of the threshold streams, and of the campaign seeds.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Last constant of the stream of `t_A` and `t_M`.
const AXIAL_BENDING_TAG: u64 = 0x6265_6d66;
/// Last constant of the stream of `t_V`.
const SHEAR_TAG: u64 = 0x6265_6d76;
/// Last constant of the stream of `t_T`.
const TORSION_TAG: u64 = 0x6265_6d74;

/// The generator of beam slot `b` under `seed` for the thresholds of `tag`.
fn beam_stream(seed: u64, b: BeamId, tag: u64) -> Xoshiro256PlusPlus {
    let b = b as u64;
    let w0 = splitmix64(seed ^ splitmix64(b));
    let w1 = splitmix64(w0 ^ b);
    let w2 = splitmix64(w1 ^ seed);
    let w3 = splitmix64(w2 ^ tag);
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
    /// Draws the four thresholds of every beam for disorder `D` and `seed`.
    ///
    /// Refuses a `D` whose `r^D` is zero or infinite in double precision for some beam
    /// ([`FractureError::DisorderTooStrong`]): such a threshold would make the beam's load
    /// NaN, or never break it, and a file of it would not load back ([`Self::from_file`]).
    /// The smallest draw is `2⁻⁵³`, so every `|D| ≤ 19` is safe; beyond, it depends on the
    /// draws.
    pub fn generate(lattice: &Lattice, disorder: f64, seed: u64) -> Result<Self, FractureError> {
        check_disorder(disorder)?;
        let mut values = Vec::with_capacity(lattice.slot_count());
        for b in 0..lattice.slot_count() {
            if !lattice.beam_exists(b) {
                values.push(None);
                continue;
            }
            let mut rng = beam_stream(seed, b, AXIAL_BENDING_TAG);
            let ra = unit_open_closed(rng.next_u64());
            let rm = unit_open_closed(rng.next_u64());
            let rv = unit_open_closed(beam_stream(seed, b, SHEAR_TAG).next_u64());
            let rt = unit_open_closed(beam_stream(seed, b, TORSION_TAG).next_u64());
            let [axial, bending, shear, torsion] =
                [("t_A", ra), ("t_M", rm), ("t_V", rv), ("t_T", rt)].map(|(name, r)| {
                    let value = threshold_from_uniform(r, disorder);
                    if value.is_finite() && value > 0.0 {
                        Ok(value)
                    } else {
                        Err(FractureError::DisorderTooStrong {
                            disorder,
                            beam: b,
                            name,
                            r,
                            value,
                        })
                    }
                });
            values.push(Some(Threshold {
                axial: axial?,
                bending: bending?,
                shear: shear?,
                torsion: torsion?,
            }));
        }
        Ok(Self {
            lattice: *lattice,
            disorder,
            seed,
            values,
            shear_torsion: true,
        })
    }

    /// Whether the set has the shear and torsion thresholds `t_V`, `t_T` (false when read
    /// from a file without them).
    pub fn has_shear_torsion(&self) -> bool {
        self.shear_torsion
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
            t_v: self
                .shear_torsion
                .then(|| self.values.iter().map(|t| t.map(|t| t.shear)).collect()),
            t_t: self
                .shear_torsion
                .then(|| self.values.iter().map(|t| t.map(|t| t.torsion)).collect()),
            sides: self.lattice.sides(),
            geometry: self.lattice.geometry(),
        }
    }

    /// Validates and imports a `thresholds.json` (e.g. to replay a sample). Every beam must
    /// have finite positive thresholds and every slot without a beam `null`; `t_V` and `t_T`
    /// come both or neither (module docs, "Files").
    pub fn from_file(file: &ThresholdsFile) -> Result<Self, FractureError> {
        let lattice = Lattice::with_geometry(file.l, file.sides, file.geometry)?;
        check_disorder(file.d)?;
        let slots = lattice.slot_count();
        let (t_v, t_t) = match (&file.t_v, &file.t_t) {
            (Some(v), Some(t)) => (Some(v), Some(t)),
            (None, None) => (None, None),
            _ => {
                return Err(FractureError::BadThresholds(
                    "t_V and t_T come together: the file has only one of them".into(),
                ));
            }
        };
        let mut arrays = vec![("t_A", &file.t_a), ("t_M", &file.t_m)];
        arrays.extend(t_v.map(|v| ("t_V", v)));
        arrays.extend(t_t.map(|v| ("t_T", v)));
        for &(name, v) in &arrays {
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
            if lattice.beam_exists(b) {
                let mut t = [f64::NAN; 4];
                for (slot, &(name, v)) in t.iter_mut().zip(&arrays) {
                    let Some(value) = v[b] else {
                        return Err(FractureError::BadThresholds(format!(
                            "beam {b} has a null threshold ({name})"
                        )));
                    };
                    if !(value.is_finite() && value > 0.0) {
                        return Err(FractureError::BadThresholds(format!(
                            "{name} of beam {b} is {value}: thresholds must be finite and positive"
                        )));
                    }
                    *slot = value;
                }
                let [axial, bending, shear, torsion] = t;
                values.push(Some(Threshold {
                    axial,
                    bending,
                    shear,
                    torsion,
                }));
            } else {
                if arrays.iter().any(|(_, v)| v[b].is_some()) {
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
            shear_torsion: t_v.is_some(),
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
