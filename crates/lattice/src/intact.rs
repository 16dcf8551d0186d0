//! Which beams are still intact.

use crate::{BeamId, Lattice, LatticeError};

/// The set of intact beams, one flag per beam slot. Removal is O(1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IntactBeams {
    lattice: Lattice,
    flags: Vec<bool>,
    count: usize,
}

impl IntactBeams {
    /// Every beam of the lattice intact.
    pub fn all(lattice: &Lattice) -> Self {
        let flags: Vec<bool> = (0..lattice.slot_count())
            .map(|b| lattice.beam_exists(b))
            .collect();
        Self {
            lattice: *lattice,
            count: lattice.beam_count(),
            flags,
        }
    }

    /// Whether slot `b` holds an intact beam (false for slots without a beam).
    #[inline]
    pub fn is_intact(&self, b: BeamId) -> bool {
        self.flags.get(b).copied().unwrap_or(false)
    }

    /// The lattice these beams belong to.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// Number of intact beams.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The per-slot flags (index = beam slot).
    pub fn as_slice(&self) -> &[bool] {
        &self.flags
    }

    /// Intact beams in index order.
    pub fn iter(&self) -> impl Iterator<Item = BeamId> + '_ {
        self.flags
            .iter()
            .enumerate()
            .filter_map(|(b, &f)| f.then_some(b))
    }

    /// Removes beam `b`.
    pub fn remove(&mut self, b: BeamId) -> Result<(), LatticeError> {
        if !self.lattice.beam_exists(b) {
            return Err(LatticeError::NoSuchBeam(b));
        }
        if !self.flags[b] {
            return Err(LatticeError::AlreadyBroken(b));
        }
        self.flags[b] = false;
        self.count -= 1;
        Ok(())
    }
}
