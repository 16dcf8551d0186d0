//! Smoothed-aggregation algebraic multigrid (SA-AMG) preconditioning: [`Amg`] (whose
//! documentation describes the method, the cost of a V-cycle, the update and rebuild policy
//! and the reference), the helpers [`box_aggregates`] and [`rigid_body_modes_3d`], and
//! [`RebuildPolicy`].
//!
//! One file per job: `settings` (tuning), `aggregation` (first-level map, boxes, greedy
//! coarse aggregation, splitting at cracks), `tentative` (per-aggregate QR), `eigen`
//! (Lanczos `λ_max(D⁻¹A)`), `blocks` (block inverses), `prolongator` (smoothing),
//! `galerkin` (`Pᵀ A P` and its incremental update), `hierarchy` (setup and updates),
//! `fine_rows` (where an update reads the changed fine rows: [`MatrixRows`]), `smoother` (a
//! level's work vectors, Chebyshev coefficients and steps), `cycle` (the V-cycle),
//! `vcycle_f32` (its fine level in `f32`, on top of `cycle`), `fine_f32` (the fine level's
//! `f32` data), `workspace` (the V-cycle's work vectors), `grouped` (the transfers stored by
//! row groups), `share` (one copy of equal value blocks), `coarse` (dense Cholesky),
//! `low_rank` (its rank-one updates after a break), `par` (deterministic parallel kernels),
//! `policy` (rebuild rule) and `nullspace` (rigid-body modes).
//!
//! Imports run one way: `mod.rs` (the [`Amg`] type) uses the files, none of them uses
//! `mod.rs`; `hierarchy` and `mod.rs` share `fine_rows`, `cycle` and `vcycle_f32` share
//! `smoother`, and `vcycle_f32` builds on `cycle`, never the other way round.

mod aggregation;
mod blocks;
mod coarse;
mod cycle;
mod eigen;
mod fine_f32;
mod fine_rows;
mod galerkin;
mod grouped;
mod hierarchy;
mod low_rank;
mod nullspace;
mod par;
mod policy;
mod prolongator;
mod settings;
mod share;
mod smoother;
mod tentative;
mod vcycle_f32;
mod workspace;

use std::sync::Mutex;

use nalgebra_sparse::CsrMatrix;

pub use aggregation::{NOT_AGGREGATED, box_aggregates};
pub use fine_rows::MatrixRows;
pub use nullspace::rigid_body_modes_3d;
pub use policy::RebuildPolicy;
pub use settings::AmgSettings;

use crate::error::SolverError;
use crate::operator::LinearOperator;
use crate::preconditioner::Preconditioner;
use fine_rows::FineRows;
use hierarchy::{Hierarchy, UpdateScratch};
use workspace::Workspace;

/// Size and cost figures of one level of an [`Amg`] hierarchy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmgLevelInfo {
    /// DOFs of the level.
    pub dofs: usize,
    /// Blocks of the level (nodes on the fine level, aggregates below).
    pub blocks: usize,
    /// Stored entries of the level operator.
    pub nnz: usize,
    /// Stored entries of the prolongator to the next level (0 on the coarsest level).
    pub prolongator_nnz: usize,
    /// The estimate of `λ_max(D⁻¹A)` used by the smoother (`None` on the coarsest level).
    pub lambda_max: Option<f64>,
}

/// Smoothed-aggregation algebraic multigrid (SA-AMG) preconditioner.
///
/// [`Amg`] is a [`Preconditioner`] whose application is one multigrid V-cycle for the
/// masked operator `P A P + (I − P)` (identity rows and columns on constrained DOFs, exactly
/// as [`Masked`](crate::Masked)), built from a [`CsrMatrix`] of the unconstrained stiffness,
/// a first-level aggregation of the blocks (nodes) and a near-null space (for beam
/// lattices: the six rigid-body modes, [`rigid_body_modes_3d`]).
///
/// The hierarchy keeps its own copy of the (masked) fine matrix, so the caller may keep
/// modifying its matrix in place and hand it back to [`update_rows`](Self::update_rows) —
/// or keep no matrix at all: [`new_owned`](Self::new_owned) takes the matrix over,
/// [`update_rows_with`](Self::update_rows_with) takes the changed rows from a function,
/// and [`clear`](Self::clear) then [`rebuild_owned`](Self::rebuild_owned) rebuild from a
/// freshly assembled one (the fracture loop does this).
/// Memory: the hierarchy holds its fine copy of the matrix, `P` (as CSR and, values in
/// `f32`, grouped for the V-cycle), `Pᵀ` grouped in `f32`, the coarse levels, the work
/// vectors and the near-null space, a few times the caller's matrix in all; a build needs
/// about half a matrix more while it runs, and a rebuild frees the old hierarchy before it
/// starts, so memory peaks at one hierarchy (`docs/benchmarks.md` §11 has the measured
/// ratios).
///
/// # When to use it
///
/// Block-Jacobi ([`BlockJacobi`](crate::BlockJacobi)) costs next to nothing per iteration
/// but only sees one node at a time: its CG iteration count grows like the lattice size `L`
/// and with damage. A V-cycle costs many fine-operator applications (see *Cost of a
/// V-cycle*), but its iteration count stays nearly flat in `L`, intact, randomly damaged or
/// cracked, so AMG wins by a factor that grows with `L`. Use block-Jacobi for very small
/// systems, as the reference and where setup time or memory matter more than solve time
/// (AMG takes several times its memory); use AMG from `L ≈ 8` on (`docs/benchmarks.md` §11).
///
/// # Construction
///
/// - **Tentative prolongator**: per aggregate, a thin QR factorization (modified
///   Gram–Schmidt, re-orthogonalized) of the near-null vectors restricted to the
///   aggregate's free DOFs; `Q` is the aggregate's block of `P_tent`, the `R` factors form
///   the coarse near-null space. Columns that are dependent (or an aggregate with fewer
///   free DOFs than vectors) are dropped, so coarse blocks have `0 ..= k` DOFs.
/// - **Smoothed prolongator** `P = (I − ω D⁻¹ A) P_tent`, `D` the block diagonal (exact
///   inverses of the diagonal blocks), `ω = 4 / (3 λ)`, `λ` a Lanczos estimate of
///   `λ_max(D⁻¹A)` (fixed pseudo-random start, [`AmgSettings::eigen_iterations`] steps).
/// - **Galerkin coarse operators** `A_c = Pᵀ A P` (sparse, structural pattern: values that
///   happen to vanish stay stored, so later local changes never leave the pattern).
/// - **Coarse levels** are aggregated automatically by the greedy algorithm of Vaněk,
///   Mandel & Brezina on the block graph of the coarse operator, until a level has at most
///   [`AmgSettings::max_coarse_dofs`] DOFs; it is solved by a dense Cholesky factorization.
///   The first level uses the caller's aggregates (e.g. `3 × 3 × 3` node boxes from
///   [`box_aggregates`]), each split into its connected components in the graph of
///   non-zero node couplings ([`AmgSettings::split_disconnected`]).
///
/// # Cost of a V-cycle
///
/// On every level but the coarsest: Chebyshev smoothing of degree `k` before and after the
/// coarse correction (`k` = [`AmgSettings::smoother_degree`] on the fine level,
/// [`AmgSettings::coarse_smoother_degree`] below it, both 2 by default), `k` operator
/// applications each (the first step from the zero guess is free, the last pre-smoothing
/// step delivers the residual to restrict), one application of `Pᵀ` and one of `P`, and
/// `2k` applications of `D⁻¹` (dense block products, 6 entries per row). On a beam lattice
/// stored with its element pattern, `3 × 3 × 3` aggregates give a `P` and a first coarse
/// operator with fewer entries than `A` (`docs/benchmarks.md`, "Figures moved from the type
/// docs", "`Amg` sizes"); [`Amg::vcycle_cost`] reports the cost of a V-cycle in
/// fine-operator applications for a given hierarchy. A CG iteration adds one operator
/// application.
///
/// The kernels are limited by moving data through the caches rather than by arithmetic,
/// which is why the transfers and coarse operators keep their values in `f32`, why the
/// fixed transfers keep one copy of each distinct block of values (on a lattice most row
/// groups repeat another's numbers; same bits) and why the fine level's residual updates
/// are done inside the next smoother step rather than in passes of their own. On the fine
/// level degree 1 (damped block-Jacobi) halves the smoothing cost but raises the iteration
/// count by more than it saves; on the coarse levels it saves nothing measurable. The
/// measured shares and gains are in `docs/benchmarks.md` §11.
///
/// # The fine level in `f32`
///
/// When the caller's fine operator also has an `f32` product
/// ([`LinearOperator::operator_f32`]; `beam_fem::LatticeOperator` has one on AVX2 builds for
/// `L ≥ 8`) and [`AmgSettings::fine_f32`] is set (the default), the V-cycle runs its
/// fine level in `f32`: the vectors (component-major, [`stride_f32`](crate::stride_f32)),
/// the `D⁻¹` blocks (the 21 entries of each symmetric block, eight nodes side by side) and
/// the arithmetic, twice the numbers per register and per byte of cache. The coarse levels,
/// CG and its own product stay `f64`, and CG checks its true residual before it reports
/// convergence, so the precision of the V-cycle can only change how fast CG converges,
/// never what it converges to. The map is then symmetric up to `f32` rounding only, which
/// CG does not notice: on whole fracture samples the iteration counts are those of the `f64`
/// fine level and the same beams break, in less time (`docs/benchmarks.md` 5f, §11).
/// Operators without an `f32` product (and [`Amg::apply`]) use the `f64` fine level.
///
/// # Updates after a break, and rebuilds
///
/// [`Amg::update_rows`] takes the new matrix (same pattern) and the blocks whose rows
/// changed (the two end nodes of a broken beam; newly constrained blocks are detected from
/// the mask). The prolongators stay fixed; the fine copy, the Galerkin operators
/// (`A_c += Pᵀ ΔA P`, level by level, as `Pᵀ (ΔA P)` with `ΔA P` dense on the changed
/// rows: equal to a fresh product with the same `P` up to rounding), the
/// affected block inverses and the coarsest factorization are refreshed. The coarsest
/// factor is not refactored (`n_c³/3` flops) when the fine change is small (a broken beam:
/// 12 DOFs): the change is factored as signed outer products `Σ ± w wᵀ` (rank ≤ 6 for a
/// beam), carried down as `Pᵀ w`, and applied as rank-one updates and downdates of the
/// dense factor (`2 (n_c − k₀)²` flops each, `k₀` the first coarse DOF touched); a change
/// that cannot be applied that way (too large, or a pivot that would fall below the
/// refactorization's threshold) is refactored as before. The factor then equals a fresh
/// one up to rounding (the V-cycle may be approximate; CG checks its true residual).
/// An update costs a small fraction of a setup (`docs/benchmarks.md` 5h, 5k).
/// Newly constrained DOFs are handled as a change that zeroes their rows and columns: the
/// preconditioner stays symmetric positive definite on the free DOFs in exact arithmetic.
/// In floating point a hierarchy updated over many breaks can, in rare damaged states,
/// lose positive definiteness; CG then reports a breakdown, and a rebuild restores it (the
/// fracture engine does this).
///
/// A frozen `P` slowly loses quality as damage accumulates: aggregates cut by a growing
/// crack keep tying both of its faces together. The intended policy ([`RebuildPolicy`]):
/// remember the CG iteration count of the first solve after a (re)build, update
/// incrementally after every break, and call [`Amg::rebuild`] (or
/// [`Amg::rebuild_from_stored`]) once the count exceeds twice that reference; a rebuild
/// costs about as much as one solve. Along a crack growing through a lattice this keeps the
/// warm-started solves bounded with a few rebuilds (`docs/benchmarks.md` §11); use a
/// factor of 1.5 for more margin. Rebuilds split first-level aggregates cut by cracks
/// ([`AmgSettings::split_disconnected`]). Also rebuild after an error from
/// [`Amg::update_rows`] (e.g. a coarse operator that became singular): the hierarchy must
/// not be used until a rebuild succeeds.
///
/// The Chebyshev bound `λ_max(D⁻¹A)` is estimated at (re)build time and kept by updates,
/// with the safety factor [`AmgSettings::eigen_safety`]. On the fine level of a beam
/// lattice it cannot grow: for any matrix assembled from two-node symmetric positive
/// semi-definite elements, `λ_max(D⁻¹A) ≤ 2` with `D` the node blocks.
///
/// # Determinism
///
/// Every kernel splits work only between independent rows or blocks, sums in a fixed order
/// and uses the deterministic reductions of [`vector`](crate::vector): the same inputs give
/// bit-identical hierarchies and V-cycles whatever the rayon thread count.
///
/// # Example
///
/// A 1D Poisson problem with one DOF per block, the constant vector as near-null space
/// and aggregates of three blocks, both ends constrained:
///
/// ```
/// use nalgebra_sparse::{CooMatrix, CsrMatrix};
/// use solver::{Amg, AmgSettings, CgSettings, CgWorkspace, ConjugateGradient, Masked, box_aggregates};
///
/// let n = 200;
/// let mut coo = CooMatrix::new(n, n);
/// for i in 0..n {
///     coo.push(i, i, if i == 0 || i == n - 1 { 1.0 } else { 2.0 });
///     if i + 1 < n {
///         coo.push(i, i + 1, -1.0);
///         coo.push(i + 1, i, -1.0);
///     }
/// }
/// let k = CsrMatrix::from(&coo); // singular: constant vector in its null space
/// let mut free = vec![true; n];
/// free[0] = false;
/// free[n - 1] = false;
/// let aggregates = box_aggregates([n, 1, 1], [3, 1, 1]);
/// let near_null = vec![vec![1.0; n]];
/// let settings = AmgSettings { max_coarse_dofs: 10, ..AmgSettings::default() };
/// let amg = Amg::new(&k, &free, 1, &aggregates, &near_null, settings)?;
/// assert!(amg.num_levels() >= 3);
///
/// let op = Masked::new(&k, &free)?;
/// let mut b = vec![1.0; n];
/// b[0] = 0.0;
/// b[n - 1] = 0.0;
/// let mut x = vec![0.0; n];
/// let mut ws = CgWorkspace::new(n);
/// let report = ConjugateGradient::new(CgSettings::default()).solve(&op, &amg, &b, &mut x, &mut ws)?;
/// assert!(report.iterations <= 20, "{} iterations", report.iterations);
/// # Ok::<(), solver::SolverError>(())
/// ```
///
/// # Reference
///
/// P. Vaněk, J. Mandel and M. Brezina, "Algebraic multigrid by smoothed aggregation for
/// second and fourth order elliptic problems", *Computing* 56 (1996) 179–196: aggregation,
/// tentative prolongator from the near-null space (here the rigid-body modes), prolongator
/// smoothing and Galerkin coarse operators. Chebyshev smoothing as in M. Adams, M. Brezina,
/// J. Hu and R. Tuminaro, "Parallel multigrid smoothing: polynomial versus Gauss–Seidel",
/// *J. Comput. Phys.* 188 (2003) 593–610.
pub struct Amg {
    settings: AmgSettings,
    block: usize,
    hierarchy: Hierarchy,
    workspace: Mutex<Workspace>,
    /// First-level aggregates and near-null space (row-major `n × k`) of the last build.
    aggregates: Vec<u32>,
    near_null: Vec<f64>,
    near_null_count: usize,
    scratch: UpdateScratch,
    name: String,
}

impl std::fmt::Debug for Amg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Amg")
            .field("name", &self.name)
            .field("levels", &self.levels())
            .field("settings", &self.settings)
            .finish()
    }
}

impl Clone for Amg {
    fn clone(&self) -> Self {
        Self {
            settings: self.settings,
            block: self.block,
            hierarchy: self.hierarchy.clone(),
            workspace: Mutex::new(Workspace::new(&self.hierarchy)),
            aggregates: self.aggregates.clone(),
            near_null: self.near_null.clone(),
            near_null_count: self.near_null_count,
            scratch: UpdateScratch::default(),
            name: self.name.clone(),
        }
    }
}

impl Amg {
    /// Builds the hierarchy.
    ///
    /// - `a`: the symmetric fine matrix without boundary conditions (only the entries
    ///   between free DOFs are used);
    /// - `free`: one flag per DOF, `false` for constrained DOFs (identity rows and columns
    ///   in the preconditioned operator, as [`Masked`](crate::Masked));
    /// - `block`: DOFs per block (node), e.g. 6; the dimension must be a multiple of it;
    /// - `aggregates`: per block, its first-level aggregate id, below the number of blocks
    ///   (ids need not be contiguous), or [`NOT_AGGREGATED`] (e.g. fully constrained
    ///   nodes). Constrained DOFs are left out of their aggregate in any case;
    /// - `near_null`: the near-null-space vectors (length `dim` each; e.g. the rigid-body
    ///   modes of [`rigid_body_modes_3d`]); their constrained entries are ignored.
    ///
    /// # Errors
    /// - [`SolverError::InvalidSettings`] for out-of-range settings;
    /// - [`SolverError::DimensionMismatch`] if `a` is not square or `free`, `aggregates` or
    ///   a near-null vector has the wrong length;
    /// - [`SolverError::InvalidBlockSize`] if `block` is zero or does not divide the
    ///   dimension;
    /// - [`SolverError::AggregateOutOfRange`] for an aggregate id out of range;
    /// - [`SolverError::InvalidNearNullSpace`] if `near_null` is empty or not finite;
    /// - [`SolverError::NonFinite`] if `a` has a non-finite entry;
    /// - [`SolverError::BlockNotPositiveDefinite`] if a diagonal block (of any level) is not
    ///   SPD on its free DOFs; [`SolverError::NotPositiveDefinite`] if the operator of a
    ///   level is not (floating cluster, unconstrained rigid-body mode);
    /// - [`SolverError::CoarseningStalled`] if the coarsest level is too large for a dense
    ///   solve.
    pub fn new(
        a: &CsrMatrix<f64>,
        free: &[bool],
        block: usize,
        aggregates: &[u32],
        near_null: &[Vec<f64>],
        settings: AmgSettings,
    ) -> Result<Self, SolverError> {
        Self::new_owned(a.clone(), free, block, aggregates, near_null, settings)
    }

    /// As [`new`](Self::new), taking the matrix: it is masked in place and kept as the
    /// hierarchy's fine copy (no second copy while building).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn new_owned(
        a: CsrMatrix<f64>,
        free: &[bool],
        block: usize,
        aggregates: &[u32],
        near_null: &[Vec<f64>],
        settings: AmgSettings,
    ) -> Result<Self, SolverError> {
        settings.validate()?;
        let (nn, k) = check_inputs(&a, free, block, near_null)?;
        aggregation::compact(aggregates, a.nrows() / block)?;
        let hierarchy = Hierarchy::build(a, free, block, aggregates, &nn, k, &settings)?;
        Ok(Self {
            settings,
            block,
            workspace: Mutex::new(Workspace::new(&hierarchy)),
            name: name(&hierarchy),
            hierarchy,
            aggregates: aggregates.to_vec(),
            near_null: nn,
            near_null_count: k,
            scratch: UpdateScratch::default(),
        })
    }

    /// Frees the hierarchy (keeping the aggregates and near-null space of the last build):
    /// the preconditioner is the identity, and refuses updates, until a rebuild. Call it
    /// before assembling the matrix for [`rebuild_owned`](Self::rebuild_owned), so that
    /// the old hierarchy and the new matrix are never in memory together.
    pub fn clear(&mut self) {
        if self.hierarchy.is_placeholder() {
            return;
        }
        let n = self.dim_internal();
        self.install(Hierarchy::placeholder(n, self.block));
    }

    /// As [`rebuild_from_stored`](Self::rebuild_from_stored), taking the matrix: it is
    /// masked in place and kept as the fine copy.
    ///
    /// # Errors
    /// As [`rebuild_from_stored`](Self::rebuild_from_stored).
    pub fn rebuild_owned(&mut self, a: CsrMatrix<f64>, free: &[bool]) -> Result<(), SolverError> {
        self.check_rebuild(&a, free)?;
        self.clear();
        self.build_from_stored(a, free)
    }

    /// Builds a fresh hierarchy (new aggregates, near-null space and prolongators) for the
    /// current matrix, in place. The inputs are checked first (an error there changes
    /// nothing); then the current hierarchy is freed before the new one is built, so that
    /// memory peaks at one hierarchy, not two. If the build itself fails, the [`Amg`] is
    /// left without levels and applies the identity until a rebuild succeeds.
    ///
    /// # Errors
    /// As [`new`](Self::new) (the block size is that of construction).
    pub fn rebuild(
        &mut self,
        a: &CsrMatrix<f64>,
        free: &[bool],
        aggregates: &[u32],
        near_null: &[Vec<f64>],
    ) -> Result<(), SolverError> {
        let (nn, k) = check_inputs(a, free, self.block, near_null)?;
        aggregation::compact(aggregates, a.nrows() / self.block)?;
        self.aggregates = aggregates.to_vec();
        self.near_null = nn;
        self.near_null_count = k;
        self.clear();
        self.build_from_stored(a.clone(), free)
    }

    /// As [`rebuild`](Self::rebuild) with the aggregates and near-null space of the last
    /// build (the mask given here decides which DOFs enter the aggregates).
    ///
    /// # Errors
    /// As [`rebuild`](Self::rebuild); also [`SolverError::DimensionMismatch`] if `a` does not
    /// have the dimension of the last build.
    pub fn rebuild_from_stored(
        &mut self,
        a: &CsrMatrix<f64>,
        free: &[bool],
    ) -> Result<(), SolverError> {
        self.check_rebuild(a, free)?;
        self.clear();
        self.build_from_stored(a.clone(), free)
    }

    /// The checks of a rebuild from the stored aggregates, before anything is freed.
    fn check_rebuild(&self, a: &CsrMatrix<f64>, free: &[bool]) -> Result<(), SolverError> {
        let n = self.dim_internal();
        if a.nrows() != n {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: a.nrows(),
            });
        }
        check_matrix(a, free, self.block)
    }

    /// Builds and installs a hierarchy from the stored aggregates and near-null space
    /// (inputs checked, old hierarchy already freed).
    fn build_from_stored(&mut self, a: CsrMatrix<f64>, free: &[bool]) -> Result<(), SolverError> {
        let hierarchy = Hierarchy::build(
            a,
            free,
            self.block,
            &self.aggregates,
            &self.near_null,
            self.near_null_count,
            &self.settings,
        )?;
        self.install(hierarchy);
        Ok(())
    }

    /// Incremental update after a local change of the fine matrix: the rows (and, the
    /// matrix being symmetric, the columns) of the blocks in `changed_blocks` may have new
    /// values; blocks whose `free` flags changed since the last call are added
    /// automatically. `a` must have the pattern of the matrix the hierarchy was built with.
    ///
    /// The prolongators are kept; the Galerkin operators are updated exactly (up to
    /// rounding) by `Pᵀ ΔA P`, the affected block inverses are recomputed and the coarsest
    /// level is refactored. Cost: independent of the problem size apart from an `O(dim)`
    /// scan of the mask and the coarsest refactorization.
    ///
    /// # Errors
    /// - [`SolverError::DimensionMismatch`] for wrong lengths or a block index out of range
    ///   (nothing is changed);
    /// - [`SolverError::InvalidPattern`] if the pattern of a changed row differs;
    /// - [`SolverError::NonFinite`] for non-finite new values;
    /// - [`SolverError::BlockNotPositiveDefinite`], [`SolverError::NotPositiveDefinite`] if
    ///   the updated operators lost definiteness.
    ///
    /// After an error the hierarchy must be rebuilt before further use.
    pub fn update_rows(
        &mut self,
        a: &CsrMatrix<f64>,
        free: &[bool],
        changed_blocks: &[usize],
    ) -> Result<(), SolverError> {
        let n = self.dim_internal();
        if a.nrows() != n || a.ncols() != n {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: if a.nrows() != n { a.nrows() } else { a.ncols() },
            });
        }
        self.check_update(free, changed_blocks)?;
        self.hierarchy
            .update(FineRows::Csr(a), free, changed_blocks, &mut self.scratch)
    }

    /// As [`update_rows`](Self::update_rows), with the new values of the changed rows
    /// computed by the caller instead of read from its matrix: `rows(i, cols, out)` sets
    /// `out[k]` to the new (unmasked) entry `A[i, cols[k]]` for the columns `cols` of row
    /// `i`'s stored pattern. The entries of unchanged rows in changed columns are taken
    /// from symmetry, so the matrix must be exactly symmetric; the result is then
    /// bit-identical to [`update_rows`](Self::update_rows) with the whole new matrix. With
    /// it (and [`rebuild_owned`](Self::rebuild_owned)) the caller need not keep a copy of
    /// the matrix: the hierarchy's is the only one.
    ///
    /// # Errors
    /// As [`update_rows`](Self::update_rows).
    pub fn update_rows_with(
        &mut self,
        free: &[bool],
        changed_blocks: &[usize],
        rows: &MatrixRows<'_>,
    ) -> Result<(), SolverError> {
        self.check_update(free, changed_blocks)?;
        self.hierarchy.update(
            FineRows::Computed(rows),
            free,
            changed_blocks,
            &mut self.scratch,
        )
    }

    /// The checks shared by the incremental updates.
    fn check_update(&self, free: &[bool], changed_blocks: &[usize]) -> Result<(), SolverError> {
        let n = self.dim_internal();
        if free.len() != n {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: free.len(),
            });
        }
        if self.hierarchy.is_placeholder() {
            return Err(SolverError::NoHierarchy);
        }
        let nblocks = n / self.block;
        if let Some(&k) = changed_blocks.iter().find(|&&k| k >= nblocks) {
            return Err(SolverError::DimensionMismatch {
                expected: nblocks,
                found: k + 1,
            });
        }
        Ok(())
    }

    /// Recomputes every level operator from `a` (any pattern) and `free` with the
    /// prolongators kept: the reference an incremental [`update_rows`](Self::update_rows)
    /// reproduces, and a way to discard accumulated rounding.
    ///
    /// # Errors
    /// As [`update_rows`](Self::update_rows).
    pub fn recompute_operators(
        &mut self,
        a: &CsrMatrix<f64>,
        free: &[bool],
    ) -> Result<(), SolverError> {
        let n = self.dim_internal();
        if a.nrows() != n {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: a.nrows(),
            });
        }
        check_matrix(a, free, self.block)?;
        if self.hierarchy.is_placeholder() {
            return Err(SolverError::NoHierarchy);
        }
        self.hierarchy.recompute(a, free)
    }

    /// The settings.
    pub fn settings(&self) -> &AmgSettings {
        &self.settings
    }

    /// DOFs per fine block.
    pub fn block_size(&self) -> usize {
        self.block
    }

    /// Number of levels, fine and coarsest included.
    pub fn num_levels(&self) -> usize {
        self.hierarchy.depth()
    }

    /// Size figures of every level, fine first.
    pub fn levels(&self) -> Vec<AmgLevelInfo> {
        let h = &self.hierarchy;
        (0..h.depth())
            .map(|l| {
                let a = h.operator(l);
                let (blocks, prolongator_nnz, lambda_max) = match h.levels.get(l) {
                    Some(lev) => (lev.blocks.len(), lev.p.nnz(), Some(lev.lambda)),
                    None => (h.coarsest.blocks.len(), 0, None),
                };
                AmgLevelInfo {
                    dofs: a.nrows(),
                    blocks,
                    nnz: a.nnz(),
                    prolongator_nnz,
                    lambda_max,
                }
            })
            .collect()
    }

    /// The operator of level `level` (0 = the masked copy of the fine matrix), or `None`
    /// past the coarsest level.
    pub fn level_operator(&self, level: usize) -> Option<&CsrMatrix<f64>> {
        (level < self.hierarchy.depth()).then(|| self.hierarchy.operator(level))
    }

    /// The prolongator from level `level + 1` to level `level`, or `None` on and past the
    /// coarsest level.
    pub fn prolongator(&self, level: usize) -> Option<&CsrMatrix<f64>> {
        self.hierarchy.levels.get(level).map(|l| &l.p)
    }

    /// Operator complexity: stored entries of all level operators over those of the fine
    /// one.
    pub fn operator_complexity(&self) -> f64 {
        let infos = self.levels();
        let total: usize = infos.iter().map(|i| i.nnz).sum();
        total as f64 / infos[0].nnz.max(1) as f64
    }

    /// Cost of one V-cycle in fine-operator applications (multiply–adds over the stored
    /// entries of the fine operator): smoothing (`2 · degree` operator applications per
    /// level), `P` and `Pᵀ`, block inverses, and the dense coarse solve.
    pub fn vcycle_cost(&self) -> f64 {
        let h = &self.hierarchy;
        let mut flops = 0.0;
        for (l, lev) in h.levels.iter().enumerate() {
            let degree = if l == 0 {
                self.settings.smoother_degree
            } else {
                self.settings.coarse_smoother_degree
            } as f64;
            let block_sq: usize = (0..lev.blocks.len())
                .map(|k| lev.blocks.range(k).len().pow(2))
                .sum();
            flops += 2.0 * degree * (lev.a.nnz() + block_sq) as f64 + 2.0 * lev.p.nnz() as f64;
        }
        let nc = h.coarsest.a.nrows() as f64;
        flops += nc * nc;
        flops / h.operator(0).nnz().max(1) as f64
    }

    fn dim_internal(&self) -> usize {
        self.hierarchy.free.len()
    }

    fn install(&mut self, hierarchy: Hierarchy) {
        self.name = name(&hierarchy);
        *self
            .workspace
            .get_mut()
            .unwrap_or_else(|poisoned| poisoned.into_inner()) = Workspace::new(&hierarchy);
        self.hierarchy = hierarchy;
    }
}

impl Amg {
    /// One V-cycle, `z = M r`, with the fine level applied by the caller's operator `fine`
    /// instead of the hierarchy's CSR copy of the fine matrix: the same preconditioner
    /// (up to rounding) at a fraction of the cost when `fine` is a fast (e.g. matrix-free)
    /// operator. The coarse levels are unchanged.
    ///
    /// `fine` must represent the matrix the hierarchy was built from (or last updated
    /// with), masked by the same `free` flags: `P A P + (I − P)` as [`Masked`](crate::Masked)
    /// (its rows and columns of constrained DOFs may be identity or zero: the V-cycle keeps
    /// the constrained entries of its vectors at zero). A different matrix still gives a
    /// symmetric preconditioner but a worse, possibly indefinite one.
    ///
    /// # Panics
    /// If `r`, `z` or `fine` do not have the preconditioner's dimension.
    pub fn apply_with<A: LinearOperator + ?Sized>(&self, fine: &A, r: &[f64], z: &mut [f64]) {
        assert_eq!(
            fine.dim(),
            self.dim_internal(),
            "Amg: fine operator dimension"
        );
        self.vcycle_into(Some(fine), r, z);
    }

    /// The preconditioner [`apply_with`](Self::apply_with)`(fine, ·)`: pass it to
    /// [`ConjugateGradient::solve`](crate::ConjugateGradient::solve) with the same
    /// operator, e.g. `cg.solve(&op, &amg.with_fine(&op), b, x, ws)`.
    ///
    /// # Panics
    /// If `fine` does not have the preconditioner's dimension.
    pub fn with_fine<'a, A: LinearOperator + ?Sized>(&'a self, fine: &'a A) -> AmgWithFine<'a, A> {
        assert_eq!(
            fine.dim(),
            self.dim_internal(),
            "Amg: fine operator dimension"
        );
        AmgWithFine { amg: self, fine }
    }

    fn vcycle_into<A: LinearOperator + ?Sized>(&self, fine: Option<&A>, r: &[f64], z: &mut [f64]) {
        let n = self.dim_internal();
        assert!(r.len() == n && z.len() == n, "Amg: length mismatch");
        if self.hierarchy.is_placeholder() {
            z.copy_from_slice(r);
            return;
        }
        let free = &self.hierarchy.free;
        let mut ws = self
            .workspace
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        debug_assert!(ws.fits(&self.hierarchy));
        let f32_op = fine.and_then(LinearOperator::operator_f32).filter(|op| {
            self.hierarchy
                .fine_f32
                .as_ref()
                .is_some_and(|s| s.fits(op.blocks()))
        });
        if let Some(op) = f32_op {
            let Workspace { levels, fine_f32 } = &mut *ws;
            let work = fine_f32
                .as_mut()
                .expect("a hierarchy with an f32 copy has its work vectors");
            vcycle_f32::vcycle(&self.hierarchy, &self.settings, work, levels, op, r, z);
            return;
        }
        for ((b, &ri), &f) in ws.fine_rhs().iter_mut().zip(r).zip(free) {
            *b = if f { ri } else { 0.0 };
        }
        cycle::vcycle(&self.hierarchy, &self.settings, &mut ws.levels, fine);
        for (((zi, &xi), &ri), &f) in z.iter_mut().zip(ws.fine_solution()).zip(r).zip(free) {
            *zi = if f { xi } else { ri };
        }
    }
}

/// An [`Amg`] V-cycle whose fine level is applied by a caller's operator
/// ([`Amg::with_fine`], [`Amg::apply_with`]).
pub struct AmgWithFine<'a, A: ?Sized> {
    amg: &'a Amg,
    fine: &'a A,
}

impl<A: LinearOperator + ?Sized> Preconditioner for AmgWithFine<'_, A> {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.amg.vcycle_into(Some(self.fine), r, z);
    }

    fn dim(&self) -> Option<usize> {
        Some(self.amg.dim_internal())
    }

    fn name(&self) -> &str {
        &self.amg.name
    }
}

impl Preconditioner for Amg {
    /// One V-cycle: `z_f = M_ff r_f` on the free DOFs, `z_c = r_c` on the constrained ones.
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.vcycle_into(None::<&dyn LinearOperator>, r, z);
    }

    fn dim(&self) -> Option<usize> {
        Some(self.dim_internal())
    }

    fn name(&self) -> &str {
        &self.name
    }

    /// AMG needs the sparse matrix: this always fails with
    /// [`SolverError::InvalidSettings`]; use [`Amg::update_rows`],
    /// [`Amg::recompute_operators`] or [`Amg::rebuild`].
    fn refresh(&mut self, op: &dyn LinearOperator) -> Result<(), SolverError> {
        let _ = op;
        Err(SolverError::InvalidSettings {
            reason: "Amg cannot be refreshed from a LinearOperator: use update_rows, \
                     recompute_operators or rebuild with the CSR matrix",
        })
    }
}

fn name(h: &Hierarchy) -> String {
    format!("amg({} levels)", h.depth())
}

/// Checks the matrix, mask and block size.
fn check_matrix(a: &CsrMatrix<f64>, free: &[bool], block: usize) -> Result<(), SolverError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(SolverError::DimensionMismatch {
            expected: n,
            found: a.ncols(),
        });
    }
    if block == 0 || !n.is_multiple_of(block) {
        return Err(SolverError::InvalidBlockSize { dim: n, block });
    }
    if free.len() != n {
        return Err(SolverError::DimensionMismatch {
            expected: n,
            found: free.len(),
        });
    }
    if a.values().iter().any(|v| !v.is_finite()) {
        return Err(SolverError::NonFinite { iterations: 0 });
    }
    Ok(())
}

/// Checks all inputs of a build; returns the near-null space row-major and its size.
fn check_inputs(
    a: &CsrMatrix<f64>,
    free: &[bool],
    block: usize,
    near_null: &[Vec<f64>],
) -> Result<(Vec<f64>, usize), SolverError> {
    check_matrix(a, free, block)?;
    let n = a.nrows();
    let k = near_null.len();
    if k == 0 {
        return Err(SolverError::InvalidNearNullSpace {
            reason: "no near-null vectors given",
        });
    }
    for v in near_null {
        if v.len() != n {
            return Err(SolverError::DimensionMismatch {
                expected: n,
                found: v.len(),
            });
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(SolverError::InvalidNearNullSpace {
                reason: "a near-null vector has a non-finite entry",
            });
        }
    }
    let mut nn = vec![0.0; n * k];
    for (c, v) in near_null.iter().enumerate() {
        for (i, &x) in v.iter().enumerate() {
            nn[i * k + c] = x;
        }
    }
    Ok((nn, k))
}
