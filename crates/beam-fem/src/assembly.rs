//! Global assembly into a nalgebra-sparse [`CsrMatrix`] with a fixed sparsity pattern.
//!
//! Use it for the direct solver, as a reference for the matrix-free operator, and wherever a
//! real sparse matrix is wanted. The pattern has a full 6×6 block for every node and for every
//! pair of nodes joined by a beam slot, whether the beam is intact or not, so breaking a beam
//! only rewrites stored values: the beam's two off-diagonal blocks become zero and the two
//! diagonal blocks are summed again from the remaining beams (O(1), and bit-identical to a
//! fresh assembly without that beam).

use lattice::{Axis, BeamId, IntactBeams, Lattice, NodeId};
use nalgebra_sparse::CsrMatrix;

use crate::{BeamParams, FemError, Stiffness, element::global_matrix};

/// The 6×6 blocks of the three global element matrices: `[axis][lower/upper row][lower/upper
/// column]`, row-major.
pub(crate) type ElementBlocks = [[[[f64; 36]; 2]; 2]; 3];

pub(crate) fn element_blocks(params: &BeamParams) -> ElementBlocks {
    let mut out = [[[[0.0; 36]; 2]; 2]; 3];
    for axis in Axis::ALL {
        let g = global_matrix(params, axis);
        for (ri, row_end) in out[axis.index()].iter_mut().enumerate() {
            for (ci, block) in row_end.iter_mut().enumerate() {
                for r in 0..6 {
                    for c in 0..6 {
                        block[6 * r + c] = g[(6 * ri + r, 6 * ci + c)];
                    }
                }
            }
        }
    }
    out
}

/// Sum of the diagonal-block contributions of node `n`'s intact beams, in the fixed order of
/// [`Lattice::incident_beams`].
pub(crate) fn node_diagonal_block(
    lattice: &Lattice,
    blocks: &ElementBlocks,
    intact: &IntactBeams,
    n: NodeId,
) -> [f64; 36] {
    let mut d = [0.0; 36];
    for (b, _) in lattice.incident_beams(n) {
        if intact.is_intact(b) {
            let (lo, axis) = lattice.beam_origin(b);
            let end = usize::from(lo != n);
            for (acc, v) in d.iter_mut().zip(&blocks[axis.index()][end][end]) {
                *acc += v;
            }
        }
    }
    d
}

/// The assembled stiffness matrix of the intact beams (no boundary conditions).
#[derive(Debug, Clone)]
pub struct StiffnessCsr {
    lattice: Lattice,
    blocks: ElementBlocks,
    intact: IntactBeams,
    matrix: CsrMatrix<f64>,
}

impl StiffnessCsr {
    /// Assembles `K` for the given intact beams.
    pub fn assemble(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
    ) -> Result<Self, FemError> {
        params.validate()?;
        let blocks = element_blocks(params);
        let nodes = lattice.node_count();
        let mut row_offsets = Vec::with_capacity(6 * nodes + 1);
        let mut col_indices = Vec::new();
        let mut values = Vec::new();
        row_offsets.push(0);
        for n in 0..nodes {
            let mut partners: Vec<(NodeId, Option<BeamId>)> = lattice
                .incident_beams(n)
                .map(|(b, m)| (m, Some(b)))
                .collect();
            partners.push((n, None));
            partners.sort_unstable_by_key(|p| p.0);
            let diag = node_diagonal_block(lattice, &blocks, intact, n);
            for r in 0..6 {
                for &(m, beam) in &partners {
                    let block = match beam {
                        None => diag,
                        Some(b) if intact.is_intact(b) => {
                            let (lo, axis) = lattice.beam_origin(b);
                            let (re, ce) = if lo == n { (0, 1) } else { (1, 0) };
                            blocks[axis.index()][re][ce]
                        }
                        Some(_) => [0.0; 36],
                    };
                    for c in 0..6 {
                        col_indices.push(6 * m + c);
                        values.push(block[6 * r + c]);
                    }
                }
                row_offsets.push(col_indices.len());
            }
        }
        let dofs = lattice.dof_count();
        let matrix = CsrMatrix::try_from_csr_data(dofs, dofs, row_offsets, col_indices, values)
            .expect("assembled pattern is a valid CSR structure");
        Ok(Self {
            lattice: *lattice,
            blocks,
            intact: intact.clone(),
            matrix,
        })
    }

    /// The assembled matrix.
    pub fn matrix(&self) -> &CsrMatrix<f64> {
        &self.matrix
    }

    /// The intact beams this matrix holds.
    pub fn intact(&self) -> &IntactBeams {
        &self.intact
    }

    /// Overwrites the stored 6×6 block `(n, m)`.
    fn write_block(&mut self, n: NodeId, m: NodeId, block: &[f64; 36]) {
        let (offsets, cols, vals) = self.matrix.csr_data_mut();
        for r in 0..6 {
            let row = 6 * n + r;
            let (start, end) = (offsets[row], offsets[row + 1]);
            let pos = start
                + cols[start..end]
                    .binary_search(&(6 * m))
                    .expect("block is in the fixed pattern");
            vals[pos..pos + 6].copy_from_slice(&block[6 * r..6 * r + 6]);
        }
    }
}

impl Stiffness for StiffnessCsr {
    fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    fn apply_stiffness(&self, x: &[f64], y: &mut [f64]) {
        solver::LinearOperator::apply(&self.matrix, x, y);
    }

    fn remove_beam(&mut self, b: BeamId) -> Result<(), FemError> {
        self.intact.remove(b)?;
        let (lo, hi) = self.lattice.beam_ends(b);
        self.write_block(lo, hi, &[0.0; 36]);
        self.write_block(hi, lo, &[0.0; 36]);
        for n in [lo, hi] {
            let d = node_diagonal_block(&self.lattice, &self.blocks, &self.intact, n);
            self.write_block(n, n, &d);
        }
        Ok(())
    }
}
