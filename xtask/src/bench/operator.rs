//! Section 2: one operator application `y = K x`, assembled CSR against matrix-free.

use std::hint::black_box;

use anyhow::Result;
use beam_fem::{BlockLayout, Stiffness, StiffnessCsr};
use nalgebra_sparse::na::{DMatrixView, DMatrixViewMut};
use nalgebra_sparse::ops::{Op, serial::spmm_csr_dense};
use solver::{LinearOperator, stride_f32, to_f32};

use super::Config;
use super::fixtures::{Damage, Problem};
use super::table::{Align, Table, heading, num, ratio};
use super::timing::{Timing, with_threads};

/// Floating-point operations of the matrix-free kernel per intact beam, which it computes
/// once (at its lower node, in a sweep), counted from `beam_fem::end_forces` /
/// `nodal_forces`: 4 subtractions (axial, two transverse and twist differences), 18
/// multiplications and 12 additions (N: 1 mul; Vy, Vz: 2 mul + 2 add each; T: 1 mul; My, Mz
/// at both ends: 3 mul + 2 add each). Sign flips are not counted.
pub const FLOPS_PER_BEAM: usize = 4 + 18 + 12;

/// Additions per beam end into its node's accumulator (ends at nodes with a free DOF).
pub const FLOPS_PER_BEAM_END: usize = 6;

/// Bytes per node the matrix-free operator streams besides `x` and `y`: one byte of intact
/// links, one byte of free DOFs.
const OPERATOR_BYTES_PER_NODE: usize = 2;

/// The operator products that are timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernel {
    /// `solver::LinearOperator::apply` on the assembled matrix (row-parallel).
    CsrParallel,
    /// nalgebra-sparse's serial product on the full-6×6-block layout (one thread): the
    /// reference of earlier benchmarks (`BlockLayout::Full`).
    CsrFullNalgebra,
    /// nalgebra-sparse's own serial product `spmm_csr_dense` (always one thread).
    CsrNalgebra,
    /// `LatticeOperator` as a `LinearOperator`: constrained to the free DOFs (what CG uses).
    Constrained,
    /// `Stiffness::apply_stiffness` of `LatticeOperator`: plain `K`.
    Unconstrained,
    /// The constrained product in `f32` on component-major vectors
    /// (`LinearOperator::operator_f32`): the multigrid V-cycle's fine level.
    ConstrainedF32,
}

impl Kernel {
    const ALL: [Kernel; 6] = [
        Kernel::CsrParallel,
        Kernel::CsrFullNalgebra,
        Kernel::CsrNalgebra,
        Kernel::Constrained,
        Kernel::Unconstrained,
        Kernel::ConstrainedF32,
    ];

    fn label(self) -> &'static str {
        match self {
            Kernel::CsrParallel => "CSR (solver spmv)",
            Kernel::CsrNalgebra => "CSR (nalgebra-sparse serial spmm_csr_dense)",
            Kernel::CsrFullNalgebra => "CSR, full 6×6 blocks (nalgebra-sparse serial)",
            Kernel::Constrained => "matrix-free, constrained",
            Kernel::Unconstrained => "matrix-free, unconstrained K",
            Kernel::ConstrainedF32 => "matrix-free, constrained, f32 (V-cycle fine level)",
        }
    }

    /// Whether it runs on a pool of `threads`.
    fn runs_on(self, threads: usize) -> bool {
        !matches!(self, Kernel::CsrNalgebra | Kernel::CsrFullNalgebra) || threads == 1
    }
}

/// Work of one product: bytes that must move and floating-point operations.
#[derive(Debug, Clone, Copy)]
struct Work {
    bytes: f64,
    flops: f64,
}

/// The assembled matrices the CSR kernels time.
struct Matrices {
    /// Element layout (the one the solvers use).
    csr: StiffnessCsr,
    /// Full 6×6 blocks.
    full: StiffnessCsr,
}

/// Bytes and flops of `kernel` on `p` with the matrices `m`.
fn work(kernel: Kernel, p: &Problem, m: &Matrices) -> Work {
    let n = p.dim();
    let vectors = 2 * n * size_of::<f64>();
    let nnz = if kernel == Kernel::CsrFullNalgebra {
        m.full.matrix().nnz()
    } else {
        m.csr.matrix().nnz()
    };
    match kernel {
        Kernel::CsrParallel | Kernel::CsrNalgebra | Kernel::CsrFullNalgebra => Work {
            bytes: (nnz * (size_of::<f64>() + size_of::<usize>()) + vectors) as f64,
            flops: (2 * nnz) as f64,
        },
        Kernel::Constrained | Kernel::Unconstrained | Kernel::ConstrainedF32 => Work {
            bytes: (if kernel == Kernel::ConstrainedF32 {
                2 * 6 * stride_f32(p.lattice.node_count()) * size_of::<f32>()
            } else {
                vectors
            } + OPERATOR_BYTES_PER_NODE * p.lattice.node_count()) as f64,
            flops: (FLOPS_PER_BEAM * p.intact.count()
                + FLOPS_PER_BEAM_END * beam_ends(p, kernel != Kernel::Unconstrained))
                as f64,
        },
    }
}

/// Beam ends whose forces the matrix-free kernel adds to a row: both ends of every intact
/// beam, or (constrained) only the ends at nodes with at least one free DOF.
fn beam_ends(p: &Problem, constrained: bool) -> usize {
    let lat = &p.lattice;
    p.intact
        .iter()
        .map(|b| {
            let (lo, hi) = lat.beam_ends(b);
            let counts = |n: usize| !constrained || p.free[6 * n..6 * n + 6].iter().any(|&f| f);
            usize::from(counts(lo)) + usize::from(counts(hi))
        })
        .sum()
}

/// One timed product of `kernel` into `y`.
fn apply(kernel: Kernel, p: &Problem, m: &Matrices, x: &[f64], y: &mut [f64]) {
    let nalgebra = |a: &StiffnessCsr, y: &mut [f64]| {
        let n = x.len();
        let xv = DMatrixView::from_slice(x, n, 1);
        let yv = DMatrixViewMut::from_slice(y, n, 1);
        spmm_csr_dense(0.0, yv, 1.0, Op::NoOp(a.matrix()), Op::NoOp(xv));
    };
    match kernel {
        Kernel::CsrParallel => LinearOperator::apply(m.csr.matrix(), x, y),
        Kernel::CsrNalgebra => nalgebra(&m.csr, y),
        Kernel::CsrFullNalgebra => nalgebra(&m.full, y),
        Kernel::Constrained => LinearOperator::apply(&p.op, x, y),
        Kernel::Unconstrained => p.op.apply_stiffness(x, y),
        Kernel::ConstrainedF32 => unreachable!("the f32 product is timed on f32 vectors"),
    }
}

/// Time per product of every kernel that runs on a pool of `threads`.
fn time_kernels(
    config: &Config,
    p: &Problem,
    m: &Matrices,
    threads: usize,
) -> Result<Vec<(Kernel, Timing)>> {
    let x = p.test_vector();
    let mut y = vec![0.0; p.dim()];
    let op_f32 = p.op.operator_f32();
    let xs = to_f32(&x);
    let mut ys = vec![0.0f32; xs.len()];
    with_threads(threads, || {
        Kernel::ALL
            .into_iter()
            .filter(|k| k.runs_on(threads))
            .filter_map(|k| {
                let t = if k == Kernel::ConstrainedF32 {
                    let op_f32 = op_f32?;
                    config.timer.measure(|| {
                        op_f32.apply_f32(black_box(&xs), &mut ys);
                        black_box(&mut ys);
                    })
                } else {
                    config.timer.measure(|| {
                        apply(k, p, m, black_box(&x), &mut y);
                        black_box(&mut y);
                    })
                };
                Some((k, t))
            })
            .collect()
    })
}

/// Largest `|K x|` difference between the matrix-free and the assembled product, relative
/// to the largest entry: a check that both time the same operator.
fn agreement(p: &Problem, csr: &StiffnessCsr) -> f64 {
    let x = p.test_vector();
    let (mut a, mut b) = (vec![0.0; p.dim()], vec![0.0; p.dim()]);
    p.op.apply_stiffness(&x, &mut a);
    LinearOperator::apply(csr.matrix(), &x, &mut b);
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()));
    diff / scale
}

/// Section 2.
pub fn section(config: &Config) -> Result<String> {
    let mut detail = Table::new(&[
        ("L", Align::Right),
        ("lattice", Align::Left),
        ("kernel", Align::Left),
        ("threads", Align::Right),
        ("µs/apply", Align::Right),
        ("fastest µs", Align::Right),
        ("CSR time / this", Align::Right),
        ("GB/s", Align::Right),
        ("GFLOP/s", Align::Right),
    ]);
    let mut summary = Table::new(&[
        ("L", Align::Right),
        ("lattice", Align::Left),
        ("DOFs", Align::Right),
        ("CSR nnz", Align::Right),
        ("threads", Align::Right),
        ("CSR µs", Align::Right),
        ("matrix-free constrained µs", Align::Right),
        ("speed-up fast/CSR", Align::Right),
        ("same, fastest samples", Align::Right),
        ("speed-up unconstrained/CSR", Align::Right),
        ("speed-up fast/full-block nalgebra", Align::Right),
        ("f32 constrained µs", Align::Right),
    ]);
    let mut notes = Vec::new();
    for &l in &config.kernel_sizes {
        for damage in Damage::BOTH {
            eprintln!("[bench]   operator L={l} {}", damage.label());
            let p = Problem::new(l, damage)?;
            let m = Matrices {
                csr: p.csr()?,
                full: p.csr_with_layout(BlockLayout::Full)?,
            };
            let csr = &m.csr;
            let nnz = csr.matrix().nnz();
            notes.push(format!(
                "L = {l}, {}: {} intact beams, {} floating nodes, max |K x (matrix-free) − K x \
                 (CSR)| / max |K x| = {:.1e}",
                damage.label(),
                p.intact.count(),
                p.floating_count(),
                agreement(&p, csr)
            ));
            for threads in config.thread_counts() {
                let times = time_kernels(config, &p, &m, threads)?;
                let of = |k: Kernel| {
                    times
                        .iter()
                        .find(|(kk, _)| *kk == k)
                        .map(|(_, t)| t.median.as_secs_f64())
                };
                let best = |k: Kernel| {
                    times
                        .iter()
                        .find(|(kk, _)| *kk == k)
                        .map_or(f64::NAN, |(_, t)| t.min.as_secs_f64())
                };
                let csr_time = of(Kernel::CsrParallel).unwrap_or(f64::NAN);
                for &(k, timing) in &times {
                    let t = timing.median.as_secs_f64();
                    let w = work(k, &p, &m);
                    detail.push(vec![
                        l.to_string(),
                        damage.label(),
                        k.label().into(),
                        threads.to_string(),
                        num(t * 1e6),
                        num(timing.min.as_secs_f64() * 1e6),
                        if k == Kernel::CsrParallel {
                            "1×".into()
                        } else {
                            ratio(csr_time / t)
                        },
                        num(w.bytes / t / 1e9),
                        num(w.flops / t / 1e9),
                    ]);
                }
                let fast = of(Kernel::Constrained).unwrap_or(f64::NAN);
                let plain = of(Kernel::Unconstrained).unwrap_or(f64::NAN);
                summary.push(vec![
                    l.to_string(),
                    damage.label(),
                    p.dim().to_string(),
                    nnz.to_string(),
                    threads.to_string(),
                    num(csr_time * 1e6),
                    num(fast * 1e6),
                    ratio(csr_time / fast),
                    ratio(best(Kernel::CsrParallel) / best(Kernel::Constrained)),
                    ratio(csr_time / plain),
                    of(Kernel::CsrFullNalgebra).map_or("—".into(), |t| ratio(t / fast)),
                    of(Kernel::ConstrainedF32).map_or("—".into(), |t| num(t * 1e6)),
                ]);
            }
        }
    }
    Ok(format!(
        "{}Time of one `y = K x`. CSR: the assembled `StiffnessCsr` matrix (unconstrained `K`; \
         its fixed pattern stores the entries the element matrices can make non-zero, 78 per \
         node, and keeps those of removed beams as zeros), through \
         `solver::LinearOperator::apply` (row-parallel for ≥ 4096 rows, so serial at L = 8) and \
         through nalgebra-sparse's serial `spmm_csr_dense`; and, as in the benchmarks before \
         2026-12-15, nalgebra's serial product on the same matrix stored as full 6×6 blocks \
         (252 entries per node; last column, one thread). Matrix-free: `LatticeOperator` as the \
         constrained `LinearOperator` of CG (open-cube boundary conditions, floating nodes \
         constrained) and its plain `Stiffness::apply_stiffness`; \"f32\": the same constrained \
         product in `f32` on component-major vectors \
         (`LinearOperator::operator_f32`, the multigrid V-cycle's fine level; AVX2 builds, \
         L ≥ 8). \"speed-up fast/CSR\" = CSR \
         (solver spmv) time / constrained matrix-free time at the same thread count. Times, \
         ratios, GB/s and GFLOP/s use medians; \"fastest µs\" is the fastest sample (less \
         affected by other processes on a shared machine).\n\n\
         Bytes counted: CSR {} B per stored entry (value + column index) + `x` + `y`; \
         matrix-free `x` once + `y` (`f32` for the f32 kernel) + {OPERATOR_BYTES_PER_NODE} B \
         per node. Flops: CSR 2 per \
         stored entry; matrix-free {FLOPS_PER_BEAM} per intact beam (from \
         `end_forces`/`nodal_forces`: each beam is computed once, at its lower node) and \
         {FLOPS_PER_BEAM_END} per beam end added to a row (the constrained operator adds none \
         to rows of fully constrained nodes). With several threads the sweeps that start \
         inside the lattice compute the −z beams of their first plane a second time; those \
         operations are not counted.\n\n{}\n### Details\n\n{}\n{}\n",
        heading("2. Operator apply"),
        size_of::<f64>() + size_of::<usize>(),
        summary.markdown(),
        detail.markdown(),
        notes.iter().map(|n| format!("- {n}\n")).collect::<String>(),
    ))
}
