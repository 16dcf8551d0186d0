//! Boundary conditions: which DOFs are prescribed, to what, and where the force is read.
//!
//! [`BoundaryConditions::open_cube`] is the paper's loading (docs/model.md "Loading and boundary
//! conditions"): bottom plane clamped, top plane pulled by `uz = λ` with its other five DOFs
//! held, side faces free. The type is a plain per-DOF description, so other loadings (shear,
//! a free top rotation, …) are other constructors, and neither the operators nor the solver
//! change. Periodic side faces would change the lattice's topology, not this type.

use lattice::{Lattice, NodeId};

/// Prescribed DOFs with their values at load factor λ = 1, and the reaction DOFs whose
/// summed reaction is the force `F`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryConditions {
    prescribed: Vec<bool>,
    values: Vec<f64>,
    reaction_dofs: Vec<usize>,
    start: Vec<f64>,
    /// Nodes whose rows of `K u_p` can be non-zero: those with a non-zero prescribed value
    /// and their neighbours, ascending.
    load_nodes: Vec<NodeId>,
}

impl BoundaryConditions {
    /// The default loading: bottom plane `z = 0` fully fixed; top plane `z = L−1` with
    /// `uz = 1` and the other five DOFs fixed at 0; the force is the total vertical reaction
    /// on the top plane.
    pub fn open_cube(lattice: &Lattice) -> Self {
        let dofs = lattice.dof_count();
        let l = lattice.size();
        let mut prescribed = vec![false; dofs];
        let mut values = vec![0.0; dofs];
        let mut reaction_dofs = Vec::with_capacity(l * l);
        for n in lattice.plane(0).chain(lattice.plane(l - 1)) {
            for c in 0..Lattice::DOF_PER_NODE {
                prescribed[lattice.dof(n, c)] = true;
            }
        }
        for n in lattice.plane(l - 1) {
            values[lattice.dof(n, 2)] = 1.0;
            reaction_dofs.push(lattice.dof(n, 2));
        }
        // uniform tension, the exact solution of the intact cube
        let mut start = vec![0.0; dofs];
        for n in 0..lattice.node_count() {
            start[lattice.dof(n, 2)] = lattice.coords(n).2 as f64 / (l - 1) as f64;
        }
        let load_nodes = load_nodes(lattice, &values);
        Self {
            prescribed,
            values,
            reaction_dofs,
            start,
            load_nodes,
        }
    }

    /// Number of DOFs described.
    pub fn dof_count(&self) -> usize {
        self.prescribed.len()
    }

    /// Whether DOF `d` is prescribed.
    pub fn is_prescribed(&self, d: usize) -> bool {
        self.prescribed[d]
    }

    /// Prescribed values at λ = 1 (zero on free DOFs): the displacement `u_p`.
    pub fn prescribed_values(&self) -> &[f64] {
        &self.values
    }

    /// The exact displacement of the intact lattice under this loading (for the open cube,
    /// uniform tension `uz = z/(L−1)`): the first solve's starting point, so that beams that
    /// carry nothing in the intact lattice come out at round-off level, not at the solver's
    /// tolerance.
    pub fn intact_solution(&self) -> &[f64] {
        &self.start
    }

    /// Nodes where `K u_p` can be non-zero (prescribed non-zero values and their neighbours).
    pub fn load_nodes(&self) -> &[NodeId] {
        &self.load_nodes
    }

    /// DOFs whose reactions add up to the force `F`.
    pub fn reaction_dofs(&self) -> &[usize] {
        &self.reaction_dofs
    }

    /// The DOFs that take part in the solve: not prescribed and not on a floating node.
    pub fn free_dofs(&self, floating: &[bool]) -> Vec<bool> {
        let mut free = vec![false; self.prescribed.len()];
        self.update_free_dofs(floating, &mut free);
        free
    }

    /// [`free_dofs`](Self::free_dofs) into an existing buffer.
    pub fn update_free_dofs(&self, floating: &[bool], free: &mut [bool]) {
        for (d, f) in free.iter_mut().enumerate() {
            *f = !self.prescribed[d] && !floating[d / Lattice::DOF_PER_NODE];
        }
    }

    /// Marks the DOFs of newly floating `nodes` as not free.
    pub fn constrain_nodes(nodes: &[NodeId], free: &mut [bool]) {
        for &n in nodes {
            free[6 * n..6 * n + 6].fill(false);
        }
    }
}

/// Nodes with a non-zero prescribed value, and their neighbours, ascending.
fn load_nodes(lattice: &Lattice, values: &[f64]) -> Vec<NodeId> {
    let mut mark = vec![false; lattice.node_count()];
    for n in 0..lattice.node_count() {
        if values[6 * n..6 * n + 6].iter().any(|&v| v != 0.0) {
            mark[n] = true;
            for (_, m) in lattice.incident_beams(n) {
                mark[m] = true;
            }
        }
    }
    (0..lattice.node_count()).filter(|&n| mark[n]).collect()
}
