//! `--criterion NAME`: the criteria by name (a sample run with the one named is
//! [`AnySimulation`](crate::AnySimulation), which builds on this module and the loop).

use std::fmt;
use std::str::FromStr;

use super::{AxialBending, AxialBendingVector, FailureCriterion, LinearTension, Mises, Principal};
use crate::FractureError;

/// The failure criteria by their names in `--criterion` and campaign files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CriterionKind {
    /// `hhr`: the paper's Eqs. 23–24 ([`AxialBending`]), the default.
    #[default]
    Hhr,
    /// `hhr-vector` ([`AxialBendingVector`]).
    HhrVector,
    /// `linear-tension` ([`LinearTension`]).
    LinearTension,
    /// `principal` ([`Principal`]).
    Principal,
    /// `mises` ([`Mises`]).
    Mises,
}

impl CriterionKind {
    /// Every criterion, the default first.
    pub const ALL: [CriterionKind; 5] = [
        CriterionKind::Hhr,
        CriterionKind::HhrVector,
        CriterionKind::LinearTension,
        CriterionKind::Principal,
        CriterionKind::Mises,
    ];

    /// The name in `--criterion` and campaign files.
    pub fn flag(self) -> &'static str {
        match self {
            CriterionKind::Hhr => "hhr",
            CriterionKind::HhrVector => "hhr-vector",
            CriterionKind::LinearTension => "linear-tension",
            CriterionKind::Principal => "principal",
            CriterionKind::Mises => "mises",
        }
    }

    /// The name recorded in `summary.json` and hashed into campaign hashes: the criterion's
    /// [`FailureCriterion::name`] (for `hhr` the one it always had).
    pub fn name(self) -> &'static str {
        match self {
            CriterionKind::Hhr => AxialBending.name(),
            CriterionKind::HhrVector => AxialBendingVector.name(),
            CriterionKind::LinearTension => LinearTension.name(),
            CriterionKind::Principal => Principal.name(),
            CriterionKind::Mises => Mises.name(),
        }
    }

    /// Whether it reads the shear and torsion thresholds.
    pub fn uses_shear_torsion(self) -> bool {
        match self {
            CriterionKind::Hhr => AxialBending.uses_shear_torsion(),
            CriterionKind::HhrVector => AxialBendingVector.uses_shear_torsion(),
            CriterionKind::LinearTension => LinearTension.uses_shear_torsion(),
            CriterionKind::Principal => Principal.uses_shear_torsion(),
            CriterionKind::Mises => Mises.uses_shear_torsion(),
        }
    }
}

/// The valid names, for messages: `hhr, hhr-vector, …`.
pub(crate) fn valid_names() -> String {
    CriterionKind::ALL.map(CriterionKind::flag).join(", ")
}

impl FromStr for CriterionKind {
    type Err = FractureError;

    fn from_str(s: &str) -> Result<Self, FractureError> {
        CriterionKind::ALL
            .into_iter()
            .find(|k| k.flag() == s)
            .ok_or_else(|| FractureError::UnknownCriterion {
                name: s.to_string(),
                valid: valid_names(),
            })
    }
}

impl fmt::Display for CriterionKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.flag())
    }
}
