//! The campaign file (TOML), its resolved form, the compatibility hash, the per-sample seeds
//! and the deterministic sample list with its shards.
//!
//! # File format
//! ```toml
//! name = "d2"                 # label; default output dir runs/campaigns/NAME ([A-Za-z0-9_.-])
//! disorders = [2.0]           # D values
//! sizes = [6, 8, 10]          # L values (≥ 3)
//! samples = 40                # samples per (D, L) …
//! base_seed = 1               # root of every sample's seed (see `sample_seed`)
//!
//! [samples_per_size]          # … except these sizes (optional)
//! "10" = 20
//!
//! [solver]                    # fracture::SolverSettings, deserialised by fracture's serde;
//! kind = "cg"                 # missing keys of the default kind (cg) take the defaults
//!                             # (`SolverSettings::default()`, rel_tol 1e-8: good to L = 16;
//!                             # see `Campaign::loosely_solved_sizes`);
//! preconditioner = "block-jacobi"  # lambda_tol = "off" (or 0) switches the decision check
//!                             # off; a negative value is refused
//! rel_tol = 1e-8
//! lambda_tol = 1e-8
//! max_iter = 50000
//!
//! [params]                    # beam_fem::BeamParams (optional; paper values by default)
//! alpha = 1.0
//!
//! [fit]                       # ζ fit window: every size with min_l ≤ L ≤ max_l
//! min_l = 6
//! max_l = 10
//!
//! [fit_per_disorder]          # per-D override (optional); keys are D as written
//! "-4" = { min_l = 8, max_l = 10 }
//! ```
//!
//! Model variants (docs/model.md "Model variants"; optional top-level keys, before any table):
//! `criterion = "principal"` (a name of `beamfrac run --criterion`, default `"hhr"`) and
//! `notch = 2` (edge notch depth, default 0; less than every size) and `sides = "periodic"`
//! (default `"open"`; every size at least 3) and `geometry = "cylinder"` (default `"cube"`; the
//! twisted rod of docs/model.md "Torsion of a cylinder", open sides, no notch, every size at
//! least 3). An unknown criterion, sides or geometry name, a notch that does not fit a size,
//! periodic sides on a size below 3 or a cylinder with periodic sides or a notch is refused.
//!
//! # Compatibility
//! Only what changes a sample's physics makes results incompatible: `base_seed` (hence every
//! seed), the solver settings (tolerances, not the CG preconditioner), the beam constants,
//! the failure criterion, the notch, the sides, the geometry and the seed rule. At their
//! defaults the variants leave the hash as it was before they existed: the default criterion's
//! name is the one always hashed, and a notch of 0, open sides and the cube are left out of
//! the record.
//! Their canonical JSON is hashed (SHA-256) into the campaign hash stored in every result.
//! `name`, `disorders`, `sizes`, `samples`, `samples_per_size` and the fit window can change
//! freely: seeds depend on (D, L, index) only, so a campaign can grow.
//!
//! # Seeds
//! Sample `index` (0-based) of disorder `D` at size `L` gets
//! `s = m(m(m(m(base_seed) ^ bits(D)) ^ L) ^ index)`, with `m` the SplitMix64 step
//! (add `0x9e3779b97f4a7c15`, then its finaliser) and `bits(D)` the IEEE-754 bits of D
//! (−0 taken as +0). Different (D, L) thus never share a threshold stream.
//!
//! # Order and shards
//! The full sample list is ordered by disorder (file order), then size (file order), then
//! index. `--shard I/N` (0-based, `0 ≤ I < N`, as Slurm's `SLURM_ARRAY_TASK_ID` with
//! `--array=0-(N-1)`) owns the samples at positions `I, I + N, I + 2N, …` of that list.

use std::collections::BTreeMap;
use std::path::Path;

use beam_fem::BeamParams;
use fracture::{CriterionKind, PreconditionerKind, SolverSettings, splitmix64};
use serde::{Deserialize, Serialize, de::DeserializeOwned};
use sha2::{Digest, Sha256};

use crate::error::{CampaignError, Result, ensure};

/// Format tag of the compatibility record.
pub const COMPAT_FORMAT: &str = "beamfrac-campaign/1";
/// Name of the seed rule (part of the hash).
pub const SEED_RULE: &str =
    "splitmix64(splitmix64(splitmix64(splitmix64(base_seed) ^ bits(D)) ^ L) ^ index)";

/// The campaign file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: String,
    disorders: Vec<f64>,
    sizes: Vec<usize>,
    samples: usize,
    #[serde(default)]
    samples_per_size: BTreeMap<String, usize>,
    base_seed: u64,
    #[serde(default)]
    solver: Option<toml::Table>,
    #[serde(default)]
    params: Option<toml::Table>,
    #[serde(default)]
    fit: Option<SizeWindow>,
    #[serde(default)]
    fit_per_disorder: BTreeMap<String, SizeWindow>,
    #[serde(default)]
    criterion: Option<String>,
    #[serde(default)]
    notch: usize,
    #[serde(default)]
    sides: Option<String>,
    #[serde(default)]
    geometry: Option<String>,
}

/// The ζ fit window of a disorder (the `[fit]` table of the campaign file) is the analysis'
/// window of sizes, [`scaling::SizeWindow`].
pub use scaling::SizeWindow;

/// Everything that makes two samples' results comparable; hashed into the campaign hash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compat {
    /// [`COMPAT_FORMAT`].
    pub format: String,
    /// [`SEED_RULE`].
    pub seed_rule: String,
    /// Root of the seeds.
    pub base_seed: u64,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Beam constants.
    pub params: BeamParams,
    /// Failure criterion name ([`CriterionKind::name`]).
    pub criterion: String,
    /// Edge notch depth (0, and left out of the record and so of the hash, for none).
    #[serde(default, skip_serializing_if = "crate::is_zero")]
    pub notch: usize,
    /// Side faces (open, and left out of the record and so of the hash, by default).
    #[serde(default, skip_serializing_if = "is_open")]
    pub sides: lattice::Sides,
    /// The body (the cube, and left out of the record and so of the hash, by default;
    /// docs/model.md "Torsion of a cylinder").
    #[serde(default, skip_serializing_if = "is_cube")]
    pub geometry: lattice::Geometry,
}

fn is_open(s: &lattice::Sides) -> bool {
    *s == lattice::Sides::Open
}

fn is_cube(g: &lattice::Geometry) -> bool {
    *g == lattice::Geometry::Cube
}

impl Compat {
    /// SHA-256 (hex) of the canonical JSON of this record.
    ///
    /// The CG preconditioner is not part of it: it changes how fast the solve gets there,
    /// not the result (the decision check makes every preconditioner reproduce the direct
    /// solver's break sequence; `cargo xtask compare`). It is hashed as block-Jacobi, the
    /// preconditioner of the first campaigns, so their hashes stay valid.
    pub fn hash(&self) -> String {
        let hashed = Compat {
            solver: result_defining(self.solver),
            ..self.clone()
        };
        let canonical = serde_json::to_string(&hashed).expect("compat record serialises");
        hex(&Sha256::digest(canonical.as_bytes()))
    }

    /// Human-readable differences from another record (for refusal messages).
    pub fn differences(&self, other: &Compat) -> Vec<String> {
        let mut out = Vec::new();
        if self.format != other.format {
            out.push(format!("format {} vs {}", self.format, other.format));
        }
        if self.seed_rule != other.seed_rule {
            out.push(format!(
                "seed rule {} vs {}",
                self.seed_rule, other.seed_rule
            ));
        }
        if self.base_seed != other.base_seed {
            out.push(format!(
                "base_seed {} vs {}",
                self.base_seed, other.base_seed
            ));
        }
        if result_defining(self.solver) != result_defining(other.solver) {
            out.push(format!(
                "solver {} vs {}",
                show(&self.solver),
                show(&other.solver)
            ));
        }
        if self.params != other.params {
            out.push(format!(
                "params {} vs {}",
                show(&self.params),
                show(&other.params)
            ));
        }
        if self.criterion != other.criterion {
            out.push(format!(
                "criterion {} vs {}",
                self.criterion, other.criterion
            ));
        }
        if self.notch != other.notch {
            out.push(format!("notch {} vs {}", self.notch, other.notch));
        }
        if self.sides != other.sides {
            out.push(format!("sides {} vs {}", self.sides, other.sides));
        }
        if self.geometry != other.geometry {
            out.push(format!("geometry {} vs {}", self.geometry, other.geometry));
        }
        out
    }

    /// The criterion this record names.
    pub fn criterion_kind(&self) -> Result<CriterionKind> {
        CriterionKind::ALL
            .into_iter()
            .find(|k| k.name() == self.criterion)
            .ok_or_else(|| {
                CampaignError::Invalid(format!("unknown failure criterion `{}`", self.criterion))
            })
    }
}

/// The solver settings that define a sample's result: the CG preconditioner taken as
/// block-Jacobi (see [`Compat::hash`]).
pub fn result_defining(solver: SolverSettings) -> SolverSettings {
    match solver {
        SolverSettings::Cg {
            rel_tol,
            lambda_tol,
            max_iter,
            ..
        } => SolverSettings::Cg {
            preconditioner: PreconditionerKind::BlockJacobi,
            rel_tol,
            lambda_tol,
            max_iter,
        },
        SolverSettings::Direct => SolverSettings::Direct,
    }
}

/// JSON rendering of a value, for messages.
fn show<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "?".into())
}

/// Lower-case hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// One sample of the campaign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleId {
    /// Disorder exponent.
    pub d: f64,
    /// Lattice size.
    pub l: usize,
    /// Index within (D, L), from 0.
    pub index: usize,
    /// Seed of the thresholds.
    pub seed: u64,
}

/// `D = 4 L = 32 sample 2`: how every message names a sample (the seed is left out).
impl std::fmt::Display for SampleId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "D = {} L = {} sample {}", self.d, self.l, self.index)
    }
}

/// A parsed and checked campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Label.
    pub name: String,
    /// Disorders, file order.
    pub disorders: Vec<f64>,
    /// Sizes, file order.
    pub sizes: Vec<usize>,
    /// Samples per size (every size present).
    pub samples: BTreeMap<usize, usize>,
    /// Fit window per disorder (in `disorders` order).
    pub fits: Vec<(f64, SizeWindow)>,
    /// The physics that results depend on.
    pub compat: Compat,
    /// SHA-256 of the file's bytes (informational).
    pub file_sha256: String,
}

/// Seed of sample `index` of disorder `d` at size `l` (module docs, "Seeds"; `m` is
/// [`fracture::splitmix64`], the step of the threshold streams).
pub fn sample_seed(base_seed: u64, d: f64, l: usize, index: usize) -> u64 {
    let d = if d == 0.0 { 0.0 } else { d };
    let h = splitmix64(base_seed);
    let h = splitmix64(h ^ d.to_bits());
    let h = splitmix64(h ^ l as u64);
    splitmix64(h ^ index as u64)
}

/// Fills the keys missing from `user` with those of `default` (when both have the same
/// `kind`, or neither has one) and deserialises the result with `T`'s own serde impl.
/// Keys the result does not hold (typos) are refused.
fn with_defaults<T: Serialize + DeserializeOwned>(
    what: &str,
    user: Option<toml::Table>,
    default: T,
    off_keys: &[&str],
) -> Result<T> {
    let Some(mut table) = user else {
        return Ok(default);
    };
    let mut defaults = match toml::Value::try_from(&default)? {
        toml::Value::Table(t) => t,
        _ => {
            return Err(CampaignError::Invalid(format!(
                "default {what} is not a table"
            )));
        }
    };
    // `key = 0` or `key = "off"` means "off" (None) for optional keys such as lambda_tol;
    // a negative number is refused here, by name, rather than taken for a tolerance.
    for key in off_keys {
        let Some(v) = table.get(*key) else { continue };
        let number = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        if number.is_some_and(|x| x < 0.0) {
            return Err(CampaignError::Invalid(format!(
                "[{what}] {key} = {v} is negative: give a positive tolerance, or `{key} = \"off\"` \
                 (or 0) to switch the check off"
            )));
        }
        if number == Some(0.0) || v.as_str() == Some("off") {
            table.remove(*key);
            defaults.remove(*key);
        }
    }
    if table.get("kind").is_none() || table.get("kind") == defaults.get("kind") {
        for (k, v) in defaults {
            table.entry(k).or_insert(v);
        }
    }
    let given: Vec<String> = table.keys().cloned().collect();
    let value: T = toml::Value::Table(table)
        .try_into()
        .map_err(|e| CampaignError::Invalid(format!("invalid [{what}] table: {e}")))?;
    let back = match toml::Value::try_from(&value)? {
        toml::Value::Table(t) => t,
        _ => return Err(CampaignError::Invalid(format!("{what} is not a table"))),
    };
    for key in given {
        ensure!(back.contains_key(&key), "unknown key `{key}` in [{what}]");
    }
    Ok(value)
}

/// Parses a disorder key such as `"-4"` or `"0.5"`.
fn parse_disorder_key(key: &str) -> Result<f64> {
    key.trim()
        .parse::<f64>()
        .map_err(|_| CampaignError::Invalid(format!("`{key}` is not a disorder value")))
}

/// A `lambda_tol` at or below this is taken to keep λ_c within 1e-6 whatever `rel_tol`: the
/// check then continues until λ_c is stable to 1e-8. Measured at L = 24, D = 4 only: largest
/// error 2.4e-7 over a whole sample (19 013 breaks) with `rel_tol` 1e-8, for 25 % more
/// iterations (against 7 % for [`fracture::default_rel_tol`], largest error 6.6e-7).
const STRICT_LAMBDA_TOL: f64 = 1e-8;

impl Campaign {
    /// Sizes whose λ_c the solver settings may leave off by more than about 1e-6: a CG
    /// `rel_tol` above [`fracture::default_rel_tol`]`(L)` without a strict decision check
    /// (`lambda_tol` ≤ 1e-8). A campaign has one tolerance for all its sizes, and the
    /// default `rel_tol` (1e-8) suits L ≤ 16.
    pub fn loosely_solved_sizes(&self) -> Vec<usize> {
        let SolverSettings::Cg {
            rel_tol,
            lambda_tol,
            ..
        } = self.compat.solver
        else {
            return Vec::new();
        };
        if lambda_tol.is_some_and(|t| t <= STRICT_LAMBDA_TOL) {
            return Vec::new();
        }
        let mut sizes: Vec<usize> = self
            .sizes
            .iter()
            .copied()
            .filter(|&l| rel_tol > fracture::default_rel_tol(l) * (1.0 + 1e-9))
            .collect();
        sizes.sort_unstable();
        sizes
    }

    /// Reads and checks a campaign file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| CampaignError::io("read", path, e))?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| CampaignError::Invalid(format!("{} is not UTF-8", path.display())))?;
        Self::parse(text, hex(&Sha256::digest(&bytes))).map_err(|e| e.in_file(path))
    }

    /// Parses and checks campaign TOML text.
    pub fn parse(text: &str, file_sha256: String) -> Result<Self> {
        let file: CampaignFile = toml::from_str(text)?;
        ensure!(
            !file.name.is_empty()
                && file
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_.-".contains(c))
                && !file.name.starts_with('.'),
            "name `{}` must be non-empty and use only letters, digits, `_`, `-`, `.`",
            file.name
        );
        ensure!(!file.disorders.is_empty(), "`disorders` is empty");
        ensure!(
            file.samples >= 1,
            "samples must be at least 1 (the campaign has samples = 0: no sample would run)"
        );
        ensure!(!file.sizes.is_empty(), "`sizes` is empty");
        for (i, d) in file.disorders.iter().enumerate() {
            ensure!(d.is_finite(), "disorder {d} is not finite");
            ensure!(
                !file.disorders[..i].contains(d),
                "disorder {d} is listed twice"
            );
        }
        for (i, l) in file.sizes.iter().enumerate() {
            ensure!(*l >= 3, "size {l} is too small: need L ≥ 3");
            ensure!(!file.sizes[..i].contains(l), "size {l} is listed twice");
        }
        let mut samples: BTreeMap<usize, usize> =
            file.sizes.iter().map(|&l| (l, file.samples)).collect();
        for (key, n) in &file.samples_per_size {
            let l: usize = key.trim().parse().map_err(|_| {
                CampaignError::Invalid(format!("`{key}` in [samples_per_size] is not a size"))
            })?;
            let slot = samples.get_mut(&l).ok_or_else(|| {
                CampaignError::Invalid(format!(
                    "[samples_per_size] names L = {l}, which is not in `sizes`"
                ))
            })?;
            ensure!(
                *n >= 1,
                "samples must be at least 1 at every size: [samples_per_size] gives L = {l} 0 samples"
            );
            *slot = *n;
        }
        let mut fits = Vec::new();
        let mut per_disorder = BTreeMap::new();
        for (key, w) in &file.fit_per_disorder {
            let d = parse_disorder_key(key)?;
            ensure!(
                file.disorders.contains(&d),
                "[fit_per_disorder] names D = {d}, which is not in `disorders`"
            );
            per_disorder.insert(d.to_bits(), *w);
        }
        for &d in &file.disorders {
            let w = per_disorder.get(&d.to_bits()).copied().or(file.fit).ok_or_else(|| {
                CampaignError::Invalid(format!("no fit window for D = {d}: give `fit = {{ min_l = …, max_l = … }}` or a [fit_per_disorder] entry"))
            })?;
            ensure!(
                w.min_l <= w.max_l,
                "fit window for D = {d} has min_l {} > max_l {}",
                w.min_l,
                w.max_l
            );
            fits.push((d, w));
        }
        let solver = with_defaults(
            "solver",
            file.solver,
            SolverSettings::default(),
            &["lambda_tol"],
        )?;
        solver.validate()?;
        let params = with_defaults("params", file.params, BeamParams::default(), &[])?;
        params.validate()?;
        let criterion = match &file.criterion {
            None => CriterionKind::default(),
            Some(name) => name.parse::<CriterionKind>()?,
        };
        if file.notch > 0 {
            let smallest = file.sizes.iter().copied().min().unwrap_or(0);
            ensure!(
                file.notch < smallest,
                "notch {} does not fit size {smallest}: a notch must be less than every size",
                file.notch
            );
        }
        let sides = match &file.sides {
            None => lattice::Sides::Open,
            Some(name) => name.parse::<lattice::Sides>()?,
        };
        if sides.is_periodic() {
            let smallest = file.sizes.iter().copied().min().unwrap_or(0);
            ensure!(
                smallest >= 3,
                "periodic sides need every size ≥ 3, the campaign has size {smallest}"
            );
        }
        let geometry = match &file.geometry {
            None => lattice::Geometry::Cube,
            Some(name) => name.parse::<lattice::Geometry>()?,
        };
        if geometry != lattice::Geometry::Cube {
            let smallest = file.sizes.iter().copied().min().unwrap_or(0);
            ensure!(
                smallest >= 3,
                "a {geometry} needs every size ≥ 3, the campaign has size {smallest}"
            );
            ensure!(
                !sides.is_periodic() && file.notch == 0,
                "a {geometry} has open sides and no notch"
            );
            let odd = file.sizes.iter().find(|l| *l % 2 == 1);
            ensure!(
                odd.is_none() || criterion.uses_shear_torsion(),
                "a {geometry} of odd size {} has a column on its axis, which criterion `{}` \
                 cannot break (it does not see torsion): use even sizes or principal, mises",
                odd.copied().unwrap_or(0),
                criterion.flag()
            );
        }
        let compat = Compat {
            format: COMPAT_FORMAT.into(),
            seed_rule: SEED_RULE.into(),
            base_seed: file.base_seed,
            solver,
            params,
            criterion: criterion.name().into(),
            notch: file.notch,
            sides,
            geometry,
        };
        Ok(Self {
            name: file.name,
            disorders: file.disorders,
            sizes: file.sizes,
            samples,
            fits,
            compat,
            file_sha256,
        })
    }

    /// The campaign hash (see [`Compat::hash`]).
    pub fn hash(&self) -> String {
        self.compat.hash()
    }

    /// The full sample list in its fixed order (module docs, "Order and shards").
    pub fn samples(&self) -> Vec<SampleId> {
        let mut out = Vec::new();
        for &d in &self.disorders {
            for &l in &self.sizes {
                for index in 0..self.samples[&l] {
                    out.push(SampleId {
                        d,
                        l,
                        index,
                        seed: sample_seed(self.compat.base_seed, d, l, index),
                    });
                }
            }
        }
        out
    }
}

/// `--shard I/N`: 0-based shard `I` of `N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("`{i}` is not a shard number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("`{n}` is not a shard count"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: need 0 ≤ I < N (shards are 0-based)"
            ));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The samples of this shard: positions `index, index + count, …`.
    pub fn select(&self, all: &[SampleId]) -> Vec<SampleId> {
        all.iter()
            .skip(self.index)
            .step_by(self.count)
            .copied()
            .collect()
    }
}

/// The samples a process runs: a [`Shard`] of the campaign's list, then the sizes between
/// `min_size` and `max_size` (both optional) of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Selection {
    /// The shard.
    pub shard: Shard,
    /// Only sizes `L ≥ min_size`.
    pub min_size: Option<usize>,
    /// Only sizes `L ≤ max_size`.
    pub max_size: Option<usize>,
}

impl Default for Selection {
    fn default() -> Self {
        Self {
            shard: Shard::ALL,
            min_size: None,
            max_size: None,
        }
    }
}

impl Selection {
    /// The selected samples of `campaign`, in the campaign's order; refused when `min_size`
    /// is above `max_size` (nothing would be selected).
    pub fn select(&self, campaign: &Campaign) -> Result<Vec<SampleId>> {
        if let (Some(min), Some(max)) = (self.min_size, self.max_size) {
            ensure!(
                min <= max,
                "--min-size {min} is above --max-size {max}: no size would run"
            );
        }
        let mut mine = self.shard.select(&campaign.samples());
        mine.retain(|s| self.min_size.is_none_or(|min| s.l >= min));
        mine.retain(|s| self.max_size.is_none_or(|max| s.l <= max));
        Ok(mine)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASIC: &str = "name = \"t\"\ndisorders = [2.0, -4]\nsizes = [4, 5]\nsamples = 3\nbase_seed = 7\nfit = { min_l = 4, max_l = 5 }\n";

    #[test]
    fn parses_with_defaults() {
        let c = Campaign::parse(BASIC, String::new()).unwrap();
        // written out, not taken from `SolverSettings::default()`: the solver enters the
        // campaign hash, so a changed library default must not slip into old campaigns
        assert_eq!(
            c.compat.solver,
            SolverSettings::Cg {
                preconditioner: PreconditionerKind::Amg,
                rel_tol: 1e-8,
                lambda_tol: Some(1e-6),
                max_iter: 50_000,
            }
        );
        assert_eq!(c.samples().len(), 12);
        assert_eq!(c.fits[1], (-4.0, SizeWindow { min_l: 4, max_l: 5 }));
    }

    /// Issue #38: `lambda_tol = 0` (old files) and `"off"` both switch the decision check
    /// off, with the same hash; a negative value is refused by name, not taken for "off".
    #[test]
    fn lambda_tol_off_is_spelled_off_or_zero_and_negative_is_refused() {
        let with = |v: &str| format!("{BASIC}[solver]\nrel_tol = 1e-6\nlambda_tol = {v}\n");
        let zero = Campaign::parse(&with("0"), String::new()).unwrap();
        let off = Campaign::parse(&with("\"off\""), String::new()).unwrap();
        let float_zero = Campaign::parse(&with("0.0"), String::new()).unwrap();
        assert!(matches!(
            zero.compat.solver,
            SolverSettings::Cg {
                lambda_tol: None,
                ..
            }
        ));
        assert_eq!(off.compat.solver, zero.compat.solver);
        assert_eq!((off.hash(), float_zero.hash()), (zero.hash(), zero.hash()));
        let checked = Campaign::parse(&with("1e-6"), String::new()).unwrap();
        assert_ne!(checked.hash(), zero.hash());
        for bad in ["-1", "-1e-6", "-0.5"] {
            let e = Campaign::parse(&with(bad), String::new())
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("lambda_tol") && e.contains("negative") && e.contains("\"off\""),
                "{bad}: {e}"
            );
        }
        let e = Campaign::parse(&with("\"none\""), String::new()).unwrap_err();
        assert!(e.to_string().contains("[solver]"), "{e}");
    }

    #[test]
    fn solver_overrides_and_typos() {
        let text = format!("{BASIC}[solver]\nrel_tol = 1e-6\nlambda_tol = 0\n");
        let c = Campaign::parse(&text, String::new()).unwrap();
        match c.compat.solver {
            SolverSettings::Cg {
                rel_tol,
                lambda_tol,
                max_iter,
                ..
            } => {
                assert_eq!((rel_tol, lambda_tol, max_iter), (1e-6, None, 50_000));
            }
            other => panic!("{other:?}"),
        }
        let direct = format!("{BASIC}[solver]\nkind = \"direct\"\n");
        assert_eq!(
            Campaign::parse(&direct, String::new())
                .unwrap()
                .compat
                .solver,
            SolverSettings::Direct
        );
        // Preconditioner kinds come from fracture's serde: new ones work without changes here.
        let amg = format!("{BASIC}[solver]\npreconditioner = \"amg\"\n");
        let solver = Campaign::parse(&amg, String::new()).unwrap().compat.solver;
        assert_eq!(
            serde_json::to_value(solver).unwrap()["preconditioner"],
            "amg"
        );
        let typo = format!("{BASIC}[solver]\nrel_tl = 1e-6\n");
        assert!(Campaign::parse(&typo, String::new()).is_err());
    }

    #[test]
    fn loose_tolerances_at_large_sizes_are_found() {
        let big = BASIC.replace("sizes = [4, 5]", "sizes = [32, 16, 24, 8]");
        let default = Campaign::parse(&big, String::new()).unwrap();
        assert_eq!(default.loosely_solved_sizes(), vec![24, 32]);
        assert!(
            Campaign::parse(BASIC, String::new())
                .unwrap()
                .loosely_solved_sizes()
                .is_empty()
        );
        let tight = format!("{big}[solver]\nrel_tol = 1.7e-9\n");
        let tight = Campaign::parse(&tight, String::new()).unwrap();
        assert!(tight.loosely_solved_sizes().is_empty());
        let strict = format!("{big}[solver]\nlambda_tol = 1e-8\n");
        let strict = Campaign::parse(&strict, String::new()).unwrap();
        assert!(strict.loosely_solved_sizes().is_empty());
        let unchecked = format!("{big}[solver]\nrel_tol = 3e-9\nlambda_tol = 0\n");
        let unchecked = Campaign::parse(&unchecked, String::new()).unwrap();
        assert_eq!(unchecked.loosely_solved_sizes(), vec![32]);
        let direct = format!("{big}[solver]\nkind = \"direct\"\n");
        let direct = Campaign::parse(&direct, String::new()).unwrap();
        assert!(direct.loosely_solved_sizes().is_empty());
    }

    #[test]
    fn shards_partition() {
        let c = Campaign::parse(BASIC, String::new()).unwrap();
        let all = c.samples();
        let mut joined: Vec<_> = (0..3)
            .flat_map(|i| Shard { index: i, count: 3 }.select(&all))
            .collect();
        joined.sort_by_key(|s| s.seed);
        let mut sorted = all.clone();
        sorted.sort_by_key(|s| s.seed);
        assert_eq!(joined, sorted);
        assert!("2/2".parse::<Shard>().is_err());
    }

    #[test]
    fn every_shipped_campaign_file_parses() {
        let mut hashes = BTreeMap::new();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/campaigns");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            if e.path().extension().is_some_and(|x| x == "toml") {
                let c = Campaign::load(&e.path())
                    .unwrap_or_else(|err| panic!("{}: {err:?}", e.path().display()));
                // The shipped campaigns keep the tolerances of their first samples.
                assert_eq!(
                    result_defining(c.compat.solver),
                    SolverSettings::Cg {
                        preconditioner: PreconditionerKind::BlockJacobi,
                        rel_tol: 1e-8,
                        lambda_tol: Some(1e-8),
                        max_iter: 50_000,
                    },
                    "{}",
                    e.path().display()
                );
                hashes.insert(c.name.clone(), c.hash());
                n += 1;
            }
        }
        assert!(n >= 9);
        // A session or cluster variant resumes into (or merges with) its base campaign.
        for (name, hash) in &hashes {
            if let Some(base) = name
                .strip_suffix("-session")
                .or_else(|| name.strip_suffix("-cluster"))
            {
                assert_eq!(Some(hash), hashes.get(base), "{name} vs {base}");
            }
        }
    }

    #[test]
    fn the_preconditioner_does_not_change_the_hash_but_tolerances_do() {
        let parse = |solver: &str| {
            Campaign::parse(&format!("{BASIC}[solver]\n{solver}"), String::new()).unwrap()
        };
        let bj = parse("preconditioner = \"block-jacobi\"\n");
        let amg = parse("preconditioner = \"amg\"\n");
        let jacobi = parse("preconditioner = \"jacobi\"\n");
        assert_eq!(bj.hash(), amg.hash());
        assert_eq!(bj.hash(), jacobi.hash());
        assert!(bj.compat.differences(&amg.compat).is_empty());
        let tighter = parse("preconditioner = \"amg\"\nlambda_tol = 1e-9\n");
        assert_ne!(amg.hash(), tighter.hash());
        assert_eq!(amg.compat.differences(&tighter.compat).len(), 1);
        let direct = parse("kind = \"direct\"\n");
        assert_ne!(bj.hash(), direct.hash());
    }

    /// The hashes of campaigns run before the model variants existed stay as they were.
    #[test]
    fn shipped_hashes_are_pinned() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/campaigns");
        let d4 = Campaign::load(&dir.join("d4.toml")).unwrap();
        assert_eq!(
            d4.hash(),
            "20ac1960a350bbbd3a6b66310776ed1454ec8a2f7b2459b189091da3c08aca59"
        );
        // the record hashed has no `notch` key at the default
        let json = serde_json::to_string(&d4.compat).unwrap();
        assert!(!json.contains("notch"), "{json}");
    }

    #[test]
    fn criterion_and_notch_keys() {
        let plain = Campaign::parse(BASIC, String::new()).unwrap();
        let named = |extra: &str| Campaign::parse(&format!("{extra}\n{BASIC}"), String::new());
        // the defaults written out are the defaults: same hash
        let hhr = named("criterion = \"hhr\"\nnotch = 0").unwrap();
        assert_eq!(hhr.hash(), plain.hash());
        assert_eq!(hhr.compat.criterion_kind().unwrap(), CriterionKind::Hhr);
        // every other criterion, and a notch, change it
        let mut hashes = std::collections::BTreeSet::from([plain.hash()]);
        for k in &CriterionKind::ALL[1..] {
            let c = named(&format!("criterion = \"{}\"", k.flag())).unwrap();
            assert_eq!(c.compat.criterion_kind().unwrap(), *k);
            assert_eq!(c.compat.differences(&plain.compat).len(), 1);
            assert!(hashes.insert(c.hash()), "{k}");
        }
        let notched = named("notch = 2").unwrap();
        assert_eq!(notched.compat.notch, 2);
        assert_eq!(
            notched.compat.differences(&plain.compat),
            vec!["notch 2 vs 0".to_string()]
        );
        assert!(hashes.insert(notched.hash()));
        // refusals, one line each
        let err = format!("{}", named("criterion = \"tresca\"").unwrap_err());
        assert!(
            err.contains("valid names are hhr, hhr-vector, linear-tension, principal, mises"),
            "{err}"
        );
        let err = format!("{}", named("notch = 4").unwrap_err());
        assert!(err.contains("notch 4 does not fit size 4"), "{err}");
        assert!(!err.contains('\n'));
    }

    /// `sides`: open written out keeps the hash (and d4.toml's pinned one, above); periodic
    /// changes it and is named as the difference; an unknown name is refused in one line.
    #[test]
    fn sides_key() {
        let plain = Campaign::parse(BASIC, String::new()).unwrap();
        let named = |extra: &str| Campaign::parse(&format!("{extra}\n{BASIC}"), String::new());
        let open = named("sides = \"open\"").unwrap();
        assert_eq!(open.hash(), plain.hash());
        assert!(
            !serde_json::to_string(&open.compat)
                .unwrap()
                .contains("sides")
        );
        let periodic = named("sides = \"periodic\"").unwrap();
        assert_eq!(periodic.compat.sides, lattice::Sides::Periodic);
        assert_ne!(periodic.hash(), plain.hash());
        assert_eq!(
            periodic.compat.differences(&plain.compat),
            vec!["sides periodic vs open".to_string()]
        );
        let both = named("sides = \"periodic\"\nnotch = 2\ncriterion = \"mises\"").unwrap();
        assert_eq!(both.compat.differences(&plain.compat).len(), 3);
        let err = format!("{}", named("sides = \"twisted\"").unwrap_err());
        assert!(err.contains("valid names are open, periodic"), "{err}");
        assert!(!err.contains('\n'));
    }

    /// `geometry` (issue #36): the cube written out keeps the hash and stays out of the
    /// record; a cylinder changes it, names the difference, and refuses what it cannot run.
    #[test]
    fn geometry_key() {
        let even = BASIC
            .replace("sizes = [4, 5]", "sizes = [4, 6]")
            .replace("max_l = 5", "max_l = 6");
        let plain = Campaign::parse(&even, String::new()).unwrap();
        let named = |extra: &str| Campaign::parse(&format!("{extra}\n{even}"), String::new());
        let cube = named("geometry = \"cube\"").unwrap();
        assert_eq!(cube.hash(), plain.hash());
        assert!(
            !serde_json::to_string(&cube.compat)
                .unwrap()
                .contains("geometry")
        );
        let rod = named("geometry = \"cylinder\"").unwrap();
        assert_eq!(rod.compat.geometry, lattice::Geometry::Cylinder);
        assert_ne!(rod.hash(), plain.hash());
        assert_eq!(
            rod.compat.differences(&plain.compat),
            vec!["geometry cylinder vs cube".to_string()]
        );
        let err = |extra: &str| format!("{}", named(extra).unwrap_err());
        let e = err("geometry = \"sphere\"");
        assert!(e.contains("cube, cylinder"), "{e}");
        let e = err("geometry = \"cylinder\"\nsides = \"periodic\"");
        assert!(e.contains("a cylinder has open sides and no notch"), "{e}");
        let e = err("geometry = \"cylinder\"\nnotch = 1");
        assert!(e.contains("a cylinder has open sides and no notch"), "{e}");
        // an odd size puts a column on the axis: refused for the criteria blind to torsion
        let odd = |extra: &str| {
            Campaign::parse(
                &format!("geometry = \"cylinder\"\n{extra}\n{BASIC}"),
                String::new(),
            )
        };
        let e = odd("").unwrap_err().to_string();
        assert!(
            e.contains("odd size 5") && e.contains("`hhr` cannot break"),
            "{e}"
        );
        assert!(odd("criterion = \"mises\"").is_ok());
    }

    /// Issue #38: a campaign that plans no sample at some size is refused, in one line.
    #[test]
    fn zero_samples_are_refused() {
        let err = Campaign::parse(&BASIC.replace("samples = 3", "samples = 0"), String::new())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("samples must be at least 1"), "{err}");
        let per_size = format!("{BASIC}[samples_per_size]\n\"5\" = 0\n");
        let err = Campaign::parse(&per_size, String::new())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("samples must be at least 1"), "{err}");
        assert!(err.contains("L = 5"), "{err}");
        let one = format!("{BASIC}[samples_per_size]\n\"5\" = 1\n");
        let c = Campaign::parse(&one, String::new()).unwrap();
        assert_eq!(c.samples[&5], 1);
        assert_eq!(c.samples().len(), 2 * (3 + 1));
    }

    #[test]
    fn selection_by_shard_and_size() {
        let c = Campaign::parse(BASIC, String::new()).unwrap();
        let all = c.samples();
        assert_eq!(Selection::default().select(&c).unwrap(), all);
        let big = Selection {
            min_size: Some(5),
            ..Selection::default()
        };
        let got = big.select(&c).unwrap();
        assert_eq!(got.len(), 6);
        assert!(got.iter().all(|s| s.l == 5));
        let sharded = Selection {
            shard: Shard { index: 1, count: 2 },
            max_size: Some(4),
            ..Selection::default()
        };
        let got = sharded.select(&c).unwrap();
        let expected: Vec<_> = all
            .iter()
            .skip(1)
            .step_by(2)
            .filter(|s| s.l == 4)
            .copied()
            .collect();
        assert_eq!(got, expected);
        assert!(!got.is_empty());
        let none = Selection {
            min_size: Some(6),
            max_size: Some(5),
            ..Selection::default()
        };
        assert!(
            none.select(&c)
                .unwrap_err()
                .to_string()
                .contains("no size would run")
        );
    }

    #[test]
    fn seeds_differ_across_disorders_and_sizes() {
        let a = sample_seed(1, 2.0, 8, 0);
        assert_ne!(a, sample_seed(1, 4.0, 8, 0));
        assert_ne!(a, sample_seed(1, 2.0, 9, 0));
        assert_ne!(a, sample_seed(1, 2.0, 8, 1));
        assert_eq!(sample_seed(1, 0.0, 8, 0), sample_seed(1, -0.0, 8, 0));
    }
}
