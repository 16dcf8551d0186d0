//! The compatibility record of a campaign and its hash: what makes two samples' results
//! comparable.
//!
//! Only what changes a sample's physics makes results incompatible: `base_seed` (hence every
//! seed), the solver settings (tolerances, not the CG preconditioner), the beam constants,
//! the failure criterion, the notch, the sides, the geometry and the seed rule. At their
//! defaults the variants leave the hash as it was before they existed: the default criterion's
//! name is the one always hashed, and a notch of 0, open sides and the cube are left out of
//! the record.
//! Their canonical JSON is hashed (SHA-256) into the campaign hash stored in every result.
//! `name`, `disorders`, `sizes`, `samples`, `samples_per_size` and the fit window can change
//! freely: seeds depend on (D, L, index) only, so a campaign can grow.

use beam_fem::BeamParams;
use fracture::{CriterionKind, PreconditionerKind, SolverSettings};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{CampaignError, Result};

/// Format tag of the compatibility record.
pub const COMPAT_FORMAT: &str = "beamfrac-campaign/1";

/// Everything that makes two samples' results comparable; hashed into the campaign hash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compat {
    /// [`COMPAT_FORMAT`].
    pub format: String,
    /// [`SEED_RULE`](super::SEED_RULE).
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::spec::Campaign;
    use crate::spec::tests::BASIC;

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
}
