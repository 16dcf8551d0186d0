//! Command-line arguments.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// Brittle fracture of a disordered 3D beam lattice (Skjetne, Helle & Hansen 2014) and the
/// roughness of its crack surface.
#[derive(Debug, Parser)]
#[command(name = "beamfrac", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Break one sample until it splits; write summary.json, events.jsonl, thresholds.json.
    Run(RunArgs),
    /// Compute W_x, W_y and W of a height map (CSV grid, JSON grid, or a summary.json).
    Roughness(RoughnessArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverChoice {
    /// Preconditioned conjugate gradients on the matrix-free operator.
    Cg,
    /// Sparse Cholesky at every break (exact; small lattices).
    Direct,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PreconditionerChoice {
    /// Inverse diagonal.
    Jacobi,
    /// Inverse 6×6 node blocks.
    BlockJacobi,
    /// Smoothed-aggregation algebraic multigrid (default; fastest from L ≈ 8 on).
    Amg,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Lattice size L (nodes per edge). Taken from the file with --thresholds.
    #[arg(long, short = 'L')]
    pub size: Option<usize>,
    /// Disorder exponent D (thresholds t = r^D). Taken from the file with --thresholds.
    #[arg(long, short = 'D', allow_negative_numbers = true)]
    pub disorder: Option<f64>,
    /// Seed of the threshold stream. Taken from the file with --thresholds.
    #[arg(long, short = 's')]
    pub seed: Option<u64>,
    /// Output directory.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Replay the thresholds of this thresholds.json instead of drawing new ones.
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Equilibrium solver.
    #[arg(long, value_enum, default_value_t = SolverChoice::Cg)]
    pub solver: SolverChoice,
    /// CG preconditioner.
    #[arg(long, value_enum, default_value_t = PreconditionerChoice::Amg)]
    pub preconditioner: PreconditionerChoice,
    /// CG relative residual tolerance of each solve's first pass (‖b − Ku‖ ≤ tol·‖b‖).
    ///
    /// The accuracy of λ_c rests mainly on it, and at a fixed tolerance the error grows
    /// with L (about 0.1·tol·L^2.5); the default follows L to keep it near 1e-6. Measured
    /// at D = 4 against a solve to 1e-12, the largest λ_c error was: at L = 12 3.6e-7 with
    /// 1e-8 and 1.4e-5 with 1e-6; at L = 16 7.8e-7 with 1e-8; at L = 24 3.1e-6 with 1e-8,
    /// 6.6e-7 with 3.6e-9; at L = 32 (first 6516 breaks) 2.3e-6 with 1e-8, 6.9e-7 with
    /// 1.8e-9.
    ///
    /// [default: 1e-8 up to L = 16, 1e-8·(16/L)^2.5 above: 3.6e-9 at L = 24, 1.8e-9 at 32]
    #[arg(long)]
    pub tol: Option<f64>,
    /// Decision check: continue each solve to 10-fold tighter residuals until the weakest
    /// beam's λ_c is stable to this relative amount (0 turns the check off).
    #[arg(long, default_value_t = 1e-6)]
    pub lambda_tol: f64,
    /// CG iteration cap per solve.
    #[arg(long, default_value_t = 50_000)]
    pub max_iter: usize,
    /// Worker threads of this sample [default: 1, the fastest measured; run several samples
    /// at once to use more cores]. Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Overwrite an output directory that holds another run.
    #[arg(long)]
    pub force: bool,
    /// No progress bar and no summary on the terminal.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Failure criterion (SPEC "Model variants"): hhr (the paper's Eqs. 23–24, default),
    /// hhr-vector, linear-tension, principal, mises (the last two use the shear and torsion
    /// thresholds t_V, t_T).
    #[arg(long, default_value = "hhr", value_name = "NAME")]
    pub criterion: fracture::CriterionKind,
    /// Edge notch: remove the Z beams (x, y, ⌊L/2⌋ − 1) with x < N for every y before
    /// loading (0 = none; N < L).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub notch: usize,
}

#[derive(Debug, clap::Args)]
pub struct RoughnessArgs {
    /// Height-map file: CSV (one line per x), JSON `[[...]]`, or JSON with a `heights` field.
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}
