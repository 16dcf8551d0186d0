//! Near-null-space vectors: the rigid-body modes of a 3D frame with 6 DOFs per node.

/// The six rigid-body modes of a 3D frame whose node `n` at `coordinates[n]` carries the
/// DOFs `6 n + [ux, uy, uz, rx, ry, rz]` (three translations, three small rotations): the
/// near-null space for [`Amg`](crate::Amg) on beam lattices.
///
/// Modes 0–2 are unit translations along x, y, z; modes 3–5 unit rotations about the x, y
/// and z axes through the centroid of the nodes (centring keeps the vectors well scaled),
/// e.g. about z: `ux = −(y − ȳ)`, `uy = x − x̄`, `rz = 1`. Each vector has length
/// `6 · coordinates.len()`. Constrained DOFs need not be zeroed: the hierarchy only reads
/// the free entries.
///
/// ```
/// let modes = solver::rigid_body_modes_3d(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]);
/// assert_eq!(modes.len(), 6);
/// // Rotation about z moves the second node along +y and turns both by 1.
/// assert_eq!(&modes[5][6..12], &[0.0, 0.5, 0.0, 0.0, 0.0, 1.0]);
/// ```
pub fn rigid_body_modes_3d(coordinates: &[[f64; 3]]) -> Vec<Vec<f64>> {
    let n = coordinates.len();
    let mut centre = [0.0f64; 3];
    for c in coordinates {
        for d in 0..3 {
            centre[d] += c[d];
        }
    }
    if n > 0 {
        for c in &mut centre {
            *c /= n as f64;
        }
    }
    let mut modes = vec![vec![0.0; 6 * n]; 6];
    for (node, c) in coordinates.iter().enumerate() {
        let [x, y, z] = [c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]];
        let base = 6 * node;
        for d in 0..3 {
            modes[d][base + d] = 1.0;
        }
        // Rotation ω about axis a: u = ω × r, θ = ω.
        // x: (0, −z, y); y: (z, 0, −x); z: (−y, x, 0).
        let rot = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]];
        for (a, u) in rot.iter().enumerate() {
            let m = &mut modes[3 + a];
            m[base..base + 3].copy_from_slice(u);
            m[base + 3 + a] = 1.0;
        }
    }
    modes
}
