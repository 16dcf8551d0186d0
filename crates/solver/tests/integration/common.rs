//! Random SPD test matrices with the structure of a beam-lattice stiffness matrix.

use nalgebra_sparse::{CooMatrix, CsrMatrix};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// DOFs per node, as in a 3D Timoshenko beam lattice.
pub const B: usize = 6;

pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// A random SPD `b × b` block `M Mᵀ + 0.5 I`, scaled by a random factor in `[0.1, 10]`.
pub fn spd_block(rng: &mut Xoshiro256PlusPlus, b: usize) -> Vec<f64> {
    let m: Vec<f64> = (0..b * b).map(|_| rng.random_range(-1.0..1.0)).collect();
    let scale = 10f64.powf(rng.random_range(-1.0..1.0));
    let mut s = vec![0.0; b * b];
    for i in 0..b {
        for j in 0..b {
            let mut v = 0.0;
            for k in 0..b {
                v += m[i * b + k] * m[j * b + k];
            }
            if i == j {
                v += 0.5;
            }
            s[i * b + j] = scale * v;
        }
    }
    s
}

/// Edges of an `nx × ny` grid of nodes (right and up neighbours).
pub fn grid_edges(nx: usize, ny: usize) -> Vec<(usize, usize)> {
    let mut edges = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            let i = y * nx + x;
            if x + 1 < nx {
                edges.push((i, i + 1));
            }
            if y + 1 < ny {
                edges.push((i, i + nx));
            }
        }
    }
    edges
}

/// Block graph Laplacian: every edge `(i, j)` adds a random SPD block `S` as
/// `[[S, −S], [−S, S]]` to nodes `i, j`; then `shift · I` is added on every node in
/// `shifted_nodes` (think: elastic supports).
pub fn block_laplacian(
    nodes: usize,
    edges: &[(usize, usize)],
    shifted_nodes: impl IntoIterator<Item = usize>,
    shift: f64,
    seed: u64,
) -> CsrMatrix<f64> {
    let mut rng = rng(seed);
    let n = nodes * B;
    let mut coo = CooMatrix::new(n, n);
    for &(i, j) in edges {
        let s = spd_block(&mut rng, B);
        for r in 0..B {
            for c in 0..B {
                let v = s[r * B + c];
                coo.push(i * B + r, i * B + c, v);
                coo.push(j * B + r, j * B + c, v);
                coo.push(i * B + r, j * B + c, -v);
                coo.push(j * B + r, i * B + c, -v);
            }
        }
    }
    for node in shifted_nodes {
        for r in 0..B {
            coo.push(node * B + r, node * B + r, shift);
        }
    }
    CsrMatrix::from(&coo)
}

/// A 2D grid block Laplacian plus `shift · I` on all nodes: SPD, moderately conditioned.
pub fn grid_matrix(nx: usize, ny: usize, shift: f64, seed: u64) -> CsrMatrix<f64> {
    block_laplacian(nx * ny, &grid_edges(nx, ny), 0..nx * ny, shift, seed)
}

pub fn random_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = rng(seed);
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

pub fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// `‖a − b‖₂ / ‖b‖₂`.
pub fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    norm(&d) / norm(b)
}

/// Plain sequential `A x`, independent of the crate's kernels.
pub fn matvec(a: &CsrMatrix<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    for (i, j, v) in a.triplet_iter() {
        y[i] += v * x[j];
    }
    y
}

/// `‖b − A x‖₂ / ‖b‖₂` with the independent product.
pub fn relative_residual(a: &CsrMatrix<f64>, x: &[f64], b: &[f64]) -> f64 {
    let ax = matvec(a, x);
    let r: Vec<f64> = b.iter().zip(&ax).map(|(bi, yi)| bi - yi).collect();
    norm(&r) / norm(b)
}

pub fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Edges of an `n × n × n` cubic lattice of nodes.
pub fn cube_edges(n: usize) -> Vec<(usize, usize)> {
    let index = |x: usize, y: usize, z: usize| (z * n + y) * n + x;
    let mut edges = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let i = index(x, y, z);
                if x + 1 < n {
                    edges.push((i, index(x + 1, y, z)));
                }
                if y + 1 < n {
                    edges.push((i, index(x, y + 1, z)));
                }
                if z + 1 < n {
                    edges.push((i, index(x, y, z + 1)));
                }
            }
        }
    }
    edges
}
