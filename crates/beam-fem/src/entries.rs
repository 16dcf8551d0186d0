//! Entries of the stiffness matrix computed on demand, without storing the matrix.
//!
//! [`StiffnessEntries`] knows the element blocks and which beams are intact, and returns any
//! entry of `K` exactly as [`StiffnessCsr`] stores it (bit for bit: the same element blocks,
//! diagonal blocks summed in the same order). Use it where a sparse-matrix consumer needs
//! only a few rows at a time, e.g. the incremental update of a multigrid hierarchy after a
//! break ([`solver::Amg::update_rows_with`]), and [`assemble`](StiffnessEntries::assemble)
//! a [`StiffnessCsr`] only when the whole matrix is needed (a rebuild): this keeps one copy
//! of `K` in memory instead of two.
//!
//! ```
//! use beam_fem::{BeamParams, StiffnessCsr, StiffnessEntries};
//! use lattice::{IntactBeams, Lattice};
//!
//! let lat = Lattice::new(3).unwrap();
//! let intact = IntactBeams::all(&lat);
//! let mut entries = StiffnessEntries::new(&lat, &BeamParams::default(), &intact).unwrap();
//! entries.remove_beam(4).unwrap();
//! let csr = entries.assemble();
//! let row = 6 * 1 + 2;
//! let (cols, vals) = (csr.matrix().row(row).col_indices().to_vec(), csr.matrix().row(row).values().to_vec());
//! let mut out = vec![0.0; cols.len()];
//! entries.row(row, &cols, &mut out);
//! assert_eq!(out, vals);
//! ```
//!
//! # Reference
//! Skjetne, Helle & Hansen (2014), Eqs. 1–20 (element stiffness, summed over the beams).

use lattice::{BeamId, IntactBeams, Lattice};

use crate::assembly::{ElementBlocks, element_blocks, node_diagonal_block};
use crate::{BeamParams, BlockLayout, FemError, StiffnessCsr};

/// The stiffness matrix of the intact beams, entry by entry (see the module documentation).
#[derive(Debug, Clone)]
pub struct StiffnessEntries {
    lattice: Lattice,
    params: BeamParams,
    blocks: ElementBlocks,
    intact: IntactBeams,
}

impl StiffnessEntries {
    /// The entries of `K` for the given intact beams.
    ///
    /// # Errors
    /// [`FemError`] for invalid beam parameters.
    pub fn new(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
    ) -> Result<Self, FemError> {
        params.validate()?;
        Ok(Self {
            lattice: *lattice,
            params: *params,
            blocks: element_blocks(params),
            intact: intact.clone(),
        })
    }

    /// Removes a broken beam.
    ///
    /// # Errors
    /// [`FemError`] if the beam does not exist or is already broken.
    pub fn remove_beam(&mut self, b: BeamId) -> Result<(), FemError> {
        self.intact.remove(b)?;
        Ok(())
    }

    /// The intact beams.
    pub fn intact(&self) -> &IntactBeams {
        &self.intact
    }

    /// `out[k] = K[row, cols[k]]` (0 for entries outside the beam structure).
    ///
    /// # Panics
    /// If `row` or a column is not a DOF of the lattice, or `out` is shorter than `cols`.
    pub fn row(&self, row: usize, cols: &[usize], out: &mut [f64]) {
        let lat = &self.lattice;
        let (n, r) = (row / 6, row % 6);
        assert!(n < lat.node_count(), "row {row} out of range");
        let mut diagonal: Option<[f64; 36]> = None;
        for (&j, o) in cols.iter().zip(out.iter_mut()) {
            let (m, c) = (j / 6, j % 6);
            *o = if m == n {
                let d = diagonal
                    .get_or_insert_with(|| node_diagonal_block(lat, &self.blocks, &self.intact, n));
                d[6 * r + c]
            } else {
                assert!(m < lat.node_count(), "column {j} out of range");
                match lat.incident_beams(n).find(|&(_, other)| other == m) {
                    Some((b, _)) if self.intact.is_intact(b) => {
                        let (lo, axis) = lat.beam_origin(b);
                        let (re, ce) = if lo == n { (0, 1) } else { (1, 0) };
                        self.blocks[axis.index()][re][ce][6 * r + c]
                    }
                    _ => 0.0,
                }
            };
        }
    }

    /// The assembled matrix of the current intact beams ([`BlockLayout::Element`]).
    pub fn assemble(&self) -> StiffnessCsr {
        StiffnessCsr::assemble_with_layout(
            &self.lattice,
            &self.params,
            &self.intact,
            BlockLayout::Element,
        )
        .expect("parameters were validated")
    }
}
