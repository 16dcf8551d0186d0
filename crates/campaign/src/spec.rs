//! The campaign file (TOML) and its resolved, checked form ([`Campaign`]), with what derives
//! from it: the compatibility record and its hash ([`Compat`], `spec/compat.rs`), the seed
//! of every sample ([`sample_seed`], `spec/seed.rs`) and the samples a process runs
//! ([`Selection`], `spec/selection.rs`: the fixed order, shards, sizes), each documented
//! in its file.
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

use std::collections::BTreeMap;
use std::path::Path;

use beam_fem::BeamParams;
use fracture::{CriterionKind, SolverSettings};
use serde::{Deserialize, Serialize, de::DeserializeOwned};
use sha2::{Digest, Sha256};

use crate::error::{CampaignError, Result, ensure};

mod compat;
mod seed;
mod selection;

pub use compat::{COMPAT_FORMAT, Compat, hex, result_defining};
pub use seed::{SEED_RULE, sample_seed};
pub use selection::{Selection, Shard};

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

    /// The full sample list in its fixed order (the order of [`Selection`]).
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

#[cfg(test)]
mod tests {
    use super::*;
    use fracture::PreconditionerKind;

    /// A small campaign file, for the tests of this module and its children.
    pub(super) const BASIC: &str = "name = \"t\"\ndisorders = [2.0, -4]\nsizes = [4, 5]\nsamples = 3\nbase_seed = 7\nfit = { min_l = 4, max_l = 5 }\n";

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
}
