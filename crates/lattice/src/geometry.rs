//! Node, beam and DOF indexing of the L×L×L cube (SPEC "Indexing").

use crate::LatticeError;

/// Index of a node, `x + L*(y + L*z)`.
pub type NodeId = usize;
/// Index of a beam slot, `3*n + axis`.
pub type BeamId = usize;

/// Direction of a beam.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Axis {
    /// Along +X (axis 0).
    X = 0,
    /// Along +Y (axis 1).
    Y = 1,
    /// Along +Z (axis 2), the loading direction.
    Z = 2,
}

impl Axis {
    /// The three axes in index order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// The axis with index 0, 1 or 2.
    pub fn from_index(i: usize) -> Option<Axis> {
        Self::ALL.get(i).copied()
    }

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The geometry of an `L×L×L` cube of nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lattice {
    l: usize,
}

impl Lattice {
    /// DOFs per node: three translations and three rotations.
    pub const DOF_PER_NODE: usize = 6;

    /// A cube of `l³` nodes; `l ≥ 2`.
    pub fn new(l: usize) -> Result<Self, LatticeError> {
        if l < 2 {
            return Err(LatticeError::TooSmall(l));
        }
        if l > 1000 {
            return Err(LatticeError::TooLarge(l));
        }
        Ok(Self { l })
    }

    /// Edge length L in nodes.
    pub fn size(&self) -> usize {
        self.l
    }

    /// Number of nodes, L³.
    pub fn node_count(&self) -> usize {
        self.l * self.l * self.l
    }

    /// Number of beam slots, 3L³ (including those that hold no beam).
    pub fn slot_count(&self) -> usize {
        3 * self.node_count()
    }

    /// Number of beams, 3L²(L−1).
    pub fn beam_count(&self) -> usize {
        3 * self.l * self.l * (self.l - 1)
    }

    /// Number of DOFs, 6L³.
    pub fn dof_count(&self) -> usize {
        Self::DOF_PER_NODE * self.node_count()
    }

    /// Node at `(x, y, z)`. Coordinates must be below L.
    pub fn node(&self, x: usize, y: usize, z: usize) -> NodeId {
        debug_assert!(x < self.l && y < self.l && z < self.l);
        x + self.l * (y + self.l * z)
    }

    /// `(x, y, z)` of a node.
    pub fn coords(&self, n: NodeId) -> (usize, usize, usize) {
        (n % self.l, (n / self.l) % self.l, n / (self.l * self.l))
    }

    /// DOF index `6n + c`.
    pub fn dof(&self, n: NodeId, c: usize) -> usize {
        Self::DOF_PER_NODE * n + c
    }

    /// Beam slot from node `n` along `+axis`, if that beam exists.
    pub fn beam(&self, n: NodeId, axis: Axis) -> Option<BeamId> {
        let (x, y, z) = self.coords(n);
        let c = [x, y, z][axis.index()];
        (c + 1 < self.l).then_some(3 * n + axis.index())
    }

    /// Whether slot `b` holds a beam of this lattice.
    pub fn beam_exists(&self, b: BeamId) -> bool {
        b < self.slot_count() && self.beam(b / 3, Axis::ALL[b % 3]).is_some()
    }

    /// `(lower node, axis)` of slot `b` (whether or not it holds a beam).
    pub fn beam_origin(&self, b: BeamId) -> (NodeId, Axis) {
        (b / 3, Axis::ALL[b % 3])
    }

    /// `(x, y, z, axis)` of slot `b`: its lower end and direction.
    pub fn beam_coords(&self, b: BeamId) -> (usize, usize, usize, Axis) {
        let (n, a) = self.beam_origin(b);
        let (x, y, z) = self.coords(n);
        (x, y, z, a)
    }

    /// Node reached from `n` one step along `+axis`. The step must stay in the cube.
    pub fn step_up(&self, n: NodeId, axis: Axis) -> NodeId {
        n + [1, self.l, self.l * self.l][axis.index()]
    }

    /// Node reached from `n` one step along `−axis`. The step must stay in the cube.
    pub fn step_down(&self, n: NodeId, axis: Axis) -> NodeId {
        n - [1, self.l, self.l * self.l][axis.index()]
    }

    /// `(lower, upper)` end nodes of beam `b`, which must exist.
    pub fn beam_ends(&self, b: BeamId) -> (NodeId, NodeId) {
        let (n, a) = self.beam_origin(b);
        (n, self.step_up(n, a))
    }

    /// All existing beams in index order.
    pub fn beams(&self) -> impl Iterator<Item = BeamId> + '_ {
        (0..self.slot_count()).filter(move |&b| self.beam_exists(b))
    }

    /// The (up to six) beams incident on node `n`, with the node at their other end.
    pub fn incident_beams(&self, n: NodeId) -> impl Iterator<Item = (BeamId, NodeId)> + '_ {
        let (x, y, z) = self.coords(n);
        let c = [x, y, z];
        Axis::ALL.into_iter().flat_map(move |a| {
            let up = (c[a.index()] + 1 < self.l).then(|| (3 * n + a.index(), self.step_up(n, a)));
            let down = (c[a.index()] > 0).then(|| {
                let m = self.step_down(n, a);
                (3 * m + a.index(), m)
            });
            up.into_iter().chain(down)
        })
    }

    /// Nodes of the horizontal plane at height `z`, in index order.
    pub fn plane(&self, z: usize) -> impl Iterator<Item = NodeId> + '_ {
        let per = self.l * self.l;
        (z * per)..((z + 1) * per)
    }

    /// Whether node `n` lies in the bottom (`z = 0`) or top (`z = L−1`) plane.
    pub fn in_fixed_plane(&self, n: NodeId) -> bool {
        let z = n / (self.l * self.l);
        z == 0 || z + 1 == self.l
    }

    /// Whether beam `b` lies inside the bottom or top plane (both ends fixed, never loaded).
    pub fn in_fixed_plane_beam(&self, b: BeamId) -> bool {
        let (n, a) = self.beam_origin(b);
        a != Axis::Z && self.in_fixed_plane(n)
    }
}
