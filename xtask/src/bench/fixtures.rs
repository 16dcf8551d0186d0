//! Benchmark problems: intact or randomly damaged lattices under the open-cube loading, with
//! floating clusters found and constrained; the preconditioners, kept in one list.

use anyhow::{Context, Result};
use beam_fem::{
    BeamParams, BlockLayout, BoundaryConditions, LatticeOperator, StiffnessCsr, load_vector,
};
use fracture::{PreconditionerKind, SolverSettings};
use lattice::{IntactBeams, Lattice};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Fraction of beams removed in the "damaged" problems.
pub const DAMAGE_FRACTION: f64 = 0.3;
/// Seed of the random beam removal.
pub const DAMAGE_SEED: u64 = 2024;

/// Every variant of [`fracture::PreconditionerKind`], in declaration order, found at run
/// time from its serde description, so that variants added later are benchmarked (section 4)
/// without touching this file. Variants that carry parameters cannot be built from their
/// name alone and are left out. Falls back to Jacobi and block-Jacobi should the
/// description ever be unavailable.
pub fn preconditioner_kinds() -> Vec<PreconditionerKind> {
    let kinds: Vec<PreconditionerKind> = enum_variant_names::<PreconditionerKind>()
        .iter()
        .filter_map(|name| serde_json::from_value(serde_json::Value::String((*name).into())).ok())
        .collect();
    if kinds.is_empty() {
        vec![PreconditionerKind::Jacobi, PreconditionerKind::BlockJacobi]
    } else {
        kinds
    }
}

/// The report name of a preconditioner: its serde name (`jacobi`, `block-jacobi`, …).
pub fn preconditioner_label(kind: PreconditionerKind) -> String {
    match serde_json::to_value(kind) {
        Ok(serde_json::Value::String(s)) => s,
        _ => format!("{kind:?}"),
    }
}

/// The variant names serde uses for the enum `T` (empty if `T` is not an enum): `T` is
/// asked to deserialize itself from a probe that records the names it announces.
fn enum_variant_names<T: serde::de::DeserializeOwned>() -> &'static [&'static str] {
    use serde::de::{self, Visitor, value::Error};

    #[derive(Default)]
    struct Probe {
        variants: Option<&'static [&'static str]>,
    }

    impl<'de> de::Deserializer<'de> for &mut Probe {
        type Error = Error;

        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Error> {
            Err(de::Error::custom("not an enum"))
        }

        fn deserialize_enum<V: Visitor<'de>>(
            self,
            _name: &'static str,
            variants: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Error> {
            self.variants = Some(variants);
            Err(de::Error::custom("variant names recorded"))
        }

        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map struct identifier
            ignored_any
        }
    }

    let mut probe = Probe::default();
    let _ = T::deserialize(&mut probe);
    probe.variants.unwrap_or(&[])
}

/// The default solver settings of the breaking loop at size `l` with another preconditioner.
pub fn cg_settings_with(kind: PreconditionerKind, l: usize) -> SolverSettings {
    match SolverSettings::for_size(l) {
        SolverSettings::Cg {
            rel_tol,
            lambda_tol,
            max_iter,
            ..
        } => SolverSettings::Cg {
            preconditioner: kind,
            rel_tol,
            lambda_tol,
            max_iter,
        },
        SolverSettings::Direct => SolverSettings::Cg {
            preconditioner: kind,
            rel_tol: fracture::default_rel_tol(l),
            lambda_tol: Some(1e-8),
            max_iter: 50_000,
        },
    }
}

/// The preconditioner of the default solver settings (that of whole-sample runs).
pub fn default_preconditioner() -> Option<PreconditionerKind> {
    match SolverSettings::default() {
        SolverSettings::Cg { preconditioner, .. } => Some(preconditioner),
        SolverSettings::Direct => None,
    }
}

/// Which beams a problem keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damage {
    /// Every beam.
    Intact,
    /// This fraction of the beams removed at random ([`DAMAGE_SEED`]).
    Random(f64),
}

impl Damage {
    /// The two lattices every kernel benchmark runs on.
    pub const BOTH: [Damage; 2] = [Damage::Intact, Damage::Random(DAMAGE_FRACTION)];

    /// Report label.
    pub fn label(self) -> String {
        match self {
            Damage::Intact => "intact".into(),
            Damage::Random(f) => format!("{:.0}% removed", 100.0 * f),
        }
    }
}

/// One lattice under the open-cube loading, ready to apply and solve.
pub struct Problem {
    /// The lattice.
    pub lattice: Lattice,
    /// Its intact beams.
    pub intact: IntactBeams,
    /// Per node: joined to neither loaded plane by intact beams.
    pub floating: Vec<bool>,
    /// Per DOF: neither prescribed nor on a floating node.
    pub free: Vec<bool>,
    /// The loading.
    pub bc: BoundaryConditions,
    /// The matrix-free operator, constrained to `free`.
    pub op: LatticeOperator,
}

impl Problem {
    /// The open-cube problem of an `l³` lattice with `damage`.
    pub fn new(l: usize, damage: Damage) -> Result<Self> {
        let lattice = Lattice::new(l)?;
        let intact = match damage {
            Damage::Intact => IntactBeams::all(&lattice),
            Damage::Random(f) => randomly_damaged(&lattice, f, DAMAGE_SEED)?,
        };
        let floating = floating_nodes(&lattice, &intact);
        let bc = BoundaryConditions::open_cube(&lattice);
        let free = bc.free_dofs(&floating);
        let mut op = LatticeOperator::new(&lattice, &BeamParams::default(), &intact)?;
        op.set_free_dofs(&free)?;
        Ok(Self {
            lattice,
            intact,
            floating,
            free,
            bc,
            op,
        })
    }

    /// The assembled (unconstrained) stiffness matrix of the same beams.
    pub fn csr(&self) -> Result<StiffnessCsr> {
        self.csr_with_layout(BlockLayout::Element)
    }

    /// As [`csr`](Self::csr) with the given block layout.
    pub fn csr_with_layout(&self, layout: BlockLayout) -> Result<StiffnessCsr> {
        StiffnessCsr::assemble_with_layout(
            &self.lattice,
            &BeamParams::default(),
            &self.intact,
            layout,
        )
        .context("assembling the CSR matrix")
    }

    /// The unit-load right-hand side `b = −K u_p` on free DOFs.
    pub fn rhs(&self) -> Vec<f64> {
        let n = self.lattice.dof_count();
        let (mut b, mut scratch) = (vec![0.0; n], vec![0.0; n]);
        load_vector(&self.op, &self.bc, &self.free, &mut b, &mut scratch);
        b
    }

    /// Number of floating nodes.
    pub fn floating_count(&self) -> usize {
        self.floating.iter().filter(|&&f| f).count()
    }

    /// Number of DOFs (vector length).
    pub fn dim(&self) -> usize {
        self.lattice.dof_count()
    }

    /// A deterministic test vector with entries in [−1, 1).
    pub fn test_vector(&self) -> Vec<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        (0..self.dim())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect()
    }
}

/// All beams but a random `fraction` of them (a seeded Fisher–Yates shuffle picks which).
pub fn randomly_damaged(lattice: &Lattice, fraction: f64, seed: u64) -> Result<IntactBeams> {
    let mut beams: Vec<usize> = lattice.beams().collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for i in (1..beams.len()).rev() {
        beams.swap(i, rng.random_range(0..=i));
    }
    let remove = (fraction * beams.len() as f64).round() as usize;
    let mut intact = IntactBeams::all(lattice);
    for &b in &beams[..remove.min(beams.len())] {
        intact.remove(b)?;
    }
    Ok(intact)
}

/// Nodes joined by intact beams to neither the bottom (`z = 0`) nor the top (`z = L−1`)
/// plane: a breadth-first search from both planes at once.
pub fn floating_nodes(lattice: &Lattice, intact: &IntactBeams) -> Vec<bool> {
    lattice::floating_nodes(lattice, intact)
}

#[cfg(test)]
mod tests {
    use fracture::PreconditionerKind;

    /// Discovery finds every variant in declaration order, the multigrid one too (the
    /// fallback of a failed discovery lists only the two Jacobi kinds), with its serde name.
    #[test]
    fn every_preconditioner_is_found() {
        use PreconditionerKind::*;
        let kinds = super::preconditioner_kinds();
        assert_eq!(kinds, [Jacobi, BlockJacobi, Amg]);
        let labels: Vec<String> = kinds.into_iter().map(super::preconditioner_label).collect();
        assert_eq!(labels, ["jacobi", "block-jacobi", "amg"]);
    }

    #[test]
    fn floating_cluster_is_found() {
        let lat = lattice::Lattice::new(4).unwrap();
        let mut intact = lattice::IntactBeams::all(&lat);
        let n = lat.node(1, 1, 1);
        for (b, _) in lat.incident_beams(n).collect::<Vec<_>>() {
            intact.remove(b).unwrap();
        }
        let floating = super::floating_nodes(&lat, &intact);
        assert_eq!(floating.iter().filter(|&&f| f).count(), 1);
        assert!(floating[n]);
    }
}
