//! Global assembly into a nalgebra-sparse [`CsrMatrix`] with a fixed sparsity pattern.
//!
//! Use it for the direct solver, the multigrid setup, as a reference for the matrix-free
//! operator, and wherever a real sparse matrix is wanted. The pattern covers every node and
//! every pair of nodes joined by a beam slot, whether the beam is intact or not, so breaking
//! a beam only rewrites stored values: the beam's two off-diagonal blocks become zero and
//! the two diagonal blocks are summed again from the remaining beams (O(1), and
//! bit-identical to a fresh assembly without that beam).
//!
//! Two layouts ([`BlockLayout`]): by default only the entries the element matrices can make
//! non-zero are stored (10 of 36 in a beam's off-diagonal block, 18 in a node's diagonal
//! block: 78 entries per node row block instead of 252, so 3.2× less memory and work);
//! [`BlockLayout::Full`] stores full 6×6 blocks, the layout of a generic block-sparse code
//! (kept as the benchmark's reference). Both hold the same values, and their products are
//! bit-identical (the left-out entries are exact zeros).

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

/// Which entries of the 6×6 node blocks a [`StiffnessCsr`] stores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BlockLayout {
    /// Only the entries an element matrix can make non-zero (per block position: the union
    /// over the axes and intact-beam combinations that can occur there).
    #[default]
    Element,
    /// Full 6×6 blocks.
    Full,
}

/// Per block kind, which of the 36 entries are stored: `[axis][row end][column end]` for a
/// beam's off-diagonal blocks (`row end != column end`) and `diagonal` for node blocks.
struct StoredEntries {
    beam: [[[[bool; 36]; 2]; 2]; 3],
    diagonal: [bool; 36],
}

impl StoredEntries {
    fn new(blocks: &ElementBlocks, layout: BlockLayout) -> Self {
        let full = layout == BlockLayout::Full;
        let mut beam = [[[[full; 36]; 2]; 2]; 3];
        let mut diagonal = [full; 36];
        for (a, ends) in blocks.iter().enumerate() {
            for (re, row_end) in ends.iter().enumerate() {
                for (ce, block) in row_end.iter().enumerate() {
                    for (e, &v) in block.iter().enumerate() {
                        if v != 0.0 {
                            if re == ce {
                                diagonal[e] = true;
                            } else {
                                beam[a][re][ce][e] = true;
                            }
                        }
                    }
                }
            }
        }
        Self { beam, diagonal }
    }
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
    /// Assembles `K` for the given intact beams, storing the entries the elements can make
    /// non-zero ([`BlockLayout::Element`]).
    pub fn assemble(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
    ) -> Result<Self, FemError> {
        Self::assemble_with_layout(lattice, params, intact, BlockLayout::Element)
    }

    /// Assembles `K` with the given block layout.
    pub fn assemble_with_layout(
        lattice: &Lattice,
        params: &BeamParams,
        intact: &IntactBeams,
        layout: BlockLayout,
    ) -> Result<Self, FemError> {
        params.validate()?;
        let blocks = element_blocks(params);
        let stored = StoredEntries::new(&blocks, layout);
        let nodes = lattice.node_count();
        // exact sizes up front: no reallocation (and no freed copies) on large lattices
        let count = |keep: &[bool; 36]| keep.iter().filter(|&&k| k).count();
        let nnz = nodes * count(&stored.diagonal)
            + lattice
                .beams()
                .map(|b| {
                    let ends = &stored.beam[lattice.beam_origin(b).1.index()];
                    count(&ends[0][1]) + count(&ends[1][0])
                })
                .sum::<usize>();
        let mut row_offsets = Vec::with_capacity(6 * nodes + 1);
        let mut col_indices = Vec::with_capacity(nnz);
        let mut values = Vec::with_capacity(nnz);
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
                    let (block, keep) = match beam {
                        None => (diag, &stored.diagonal),
                        Some(b) => {
                            let (lo, axis) = lattice.beam_origin(b);
                            let (re, ce) = if lo == n { (0, 1) } else { (1, 0) };
                            let keep = &stored.beam[axis.index()][re][ce];
                            if intact.is_intact(b) {
                                (blocks[axis.index()][re][ce], keep)
                            } else {
                                ([0.0; 36], keep)
                            }
                        }
                    };
                    for c in (0..6).filter(|&c| keep[6 * r + c]) {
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

    /// The assembled matrix, taken out.
    pub fn into_matrix(self) -> CsrMatrix<f64> {
        self.matrix
    }

    /// The intact beams this matrix holds.
    pub fn intact(&self) -> &IntactBeams {
        &self.intact
    }

    /// Overwrites the stored entries of the 6×6 block `(n, m)` (the others are zero in
    /// every block written there).
    fn write_block(&mut self, n: NodeId, m: NodeId, block: &[f64; 36]) {
        let (offsets, cols, vals) = self.matrix.csr_data_mut();
        for r in 0..6 {
            let row = 6 * n + r;
            let (start, end) = (offsets[row], offsets[row + 1]);
            let first = start + cols[start..end].partition_point(|&j| j < 6 * m);
            let mut written = [false; 6];
            for p in first..end {
                let Some(c) = cols[p].checked_sub(6 * m).filter(|&c| c < 6) else {
                    break;
                };
                vals[p] = block[6 * r + c];
                written[c] = true;
            }
            debug_assert!(
                (0..6).all(|c| written[c] || block[6 * r + c] == 0.0),
                "a non-zero entry outside the fixed pattern"
            );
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
