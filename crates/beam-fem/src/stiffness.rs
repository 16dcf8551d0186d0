//! What both stiffness operators offer besides the solver's [`solver::LinearOperator`].

use lattice::{BeamId, Lattice, NodeId};

use crate::FemError;

/// The unconstrained stiffness `K` of the intact beams, and beam removal.
///
/// Implemented by [`StiffnessCsr`](crate::StiffnessCsr) (an assembled nalgebra-sparse matrix)
/// and [`LatticeOperator`](crate::LatticeOperator) (matrix-free, the fast one).
pub trait Stiffness: Sync {
    /// The lattice.
    fn lattice(&self) -> &Lattice;

    /// `y = K x` over all DOFs, with no boundary conditions.
    fn apply_stiffness(&self, x: &[f64], y: &mut [f64]);

    /// Removes beam `b`; O(1).
    fn remove_beam(&mut self, b: BeamId) -> Result<(), FemError>;

    /// Writes the rows of `K x` belonging to `nodes` (6 entries each) into `y`, leaving the
    /// other entries of `y` untouched. The default applies all of `K`.
    fn stiffness_rows(&self, x: &[f64], nodes: &[NodeId], y: &mut [f64]) {
        let mut full = vec![0.0; x.len()];
        self.apply_stiffness(x, &mut full);
        for &n in nodes {
            y[6 * n..6 * n + 6].copy_from_slice(&full[6 * n..6 * n + 6]);
        }
    }

    /// `Σ_{d ∈ dofs} (K u)_d`: the summed reaction on those DOFs. The default applies all of
    /// `K`; implementations may compute only the rows needed.
    fn reaction(&self, u: &[f64], dofs: &[usize]) -> f64 {
        let mut y = vec![0.0; u.len()];
        self.apply_stiffness(u, &mut y);
        dofs.iter().map(|&d| y[d]).sum()
    }
}
