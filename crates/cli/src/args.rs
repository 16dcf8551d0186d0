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
    /// Write the VTK files (lattice.vtu, crack_surface.vtu) of a finished run, for ParaView.
    Export(ExportArgs),
    /// Draw the crack surface (or the broken beams) of a finished run as a PNG.
    Render(RenderArgs),
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Directory of a finished `beamfrac run`.
    pub dir: PathBuf,
    /// Where to write the VTK files [default: DIR].
    #[arg(long, short = 'o')]
    pub out: Option<PathBuf>,
    /// Print nothing.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Directory of a finished `beamfrac run`.
    pub dir: PathBuf,
    /// PNG file to write.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Draw the broken beams in 3D, coloured by break step, instead of the crack surface.
    #[arg(long)]
    pub broken: bool,
    /// Image width in pixels.
    #[arg(long, default_value_t = 900, allow_negative_numbers = true, value_parser = parse_width)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 700, allow_negative_numbers = true, value_parser = parse_height)]
    pub height: u32,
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
    /// Smoothed-aggregation algebraic multigrid (default: faster than block-Jacobi from
    /// L ≈ 8 on, docs/benchmarks.md 11; block-Jacobi needs less memory).
    Amg,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Lattice size L (nodes per edge) [default: 8]. Taken from the file with --thresholds.
    #[arg(long, short = 'L', allow_negative_numbers = true, value_parser = parse_size)]
    pub size: Option<usize>,
    /// Disorder exponent D (thresholds t = r^D) [default: 2]. Taken from the file with --thresholds.
    #[arg(long, short = 'D', allow_negative_numbers = true)]
    pub disorder: Option<f64>,
    /// Seed of the threshold stream [default: 1]. Taken from the file with --thresholds.
    #[arg(long, short = 's', allow_negative_numbers = true, value_parser = parse_seed)]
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
    /// With the decision check (--lambda-tol) it sets the accuracy of λ_c: at a fixed
    /// tolerance the λ_c error grows with L, so the default tightens with L to keep it near
    /// 1e-6 at every size; the first pass alone, without the check, does not hold 1e-6.
    /// The measured errors: docs/benchmarks.md 5i and 5j (by size and tolerance) and 5u
    /// (without the check).
    ///
    /// [default: 1e-8 up to L = 16, 1e-8·(16/L)^2.5 above: 3.6e-9 at L = 24, 1.8e-9 at 32]
    #[arg(long, allow_negative_numbers = true, value_parser = parse_tol)]
    pub tol: Option<f64>,
    /// Decision check: continue each solve to 10-fold tighter residuals until the weakest
    /// beam's λ_c is stable to this relative amount (a positive number), or `off` for no
    /// check (each solve stops at --tol: λ_c is then only as accurate as --tol alone gives).
    #[arg(
        long,
        default_value = "1e-6",
        value_name = "TOL|off",
        allow_negative_numbers = true,
        value_parser = parse_lambda_tol
    )]
    pub lambda_tol: LambdaTol,
    /// CG iteration cap per solve.
    #[arg(long, default_value_t = 50_000, allow_negative_numbers = true, value_parser = parse_max_iter)]
    pub max_iter: usize,
    /// Worker threads of this sample [default: 1, the fastest measured (docs/benchmarks.md
    /// 8); run several samples at once to use more cores]. Results do not depend on it.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Overwrite an output directory that holds another run (or a stopped one's state).
    #[arg(long)]
    pub force: bool,
    /// Continue the run stopped in --out from its saved state (run.state, written every 10
    /// minutes and at a stop). Every input comes from that directory, so the flags that set
    /// inputs are refused beside it; the results are those of the run never stopped.
    #[arg(
        long,
        conflicts_with_all = [
            "size", "disorder", "seed", "thresholds", "solver", "preconditioner", "tol",
            "lambda_tol", "max_iter", "force", "criterion", "notch", "sides", "geometry",
        ]
    )]
    pub resume: bool,
    /// Test hook: also save the run's state after every N-th break.
    #[arg(long, hide = true, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub state_every: Option<u64>,
    /// No progress bar and no summary on the terminal.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Also write lattice.vtu and crack_surface.vtu (VTK XML for ParaView; see `export`).
    #[arg(long)]
    pub vtk: bool,
    /// Failure criterion (docs/model.md "Model variants"): hhr (the paper's Eqs. 23–24, default),
    /// hhr-vector, linear-tension, principal, mises (the last two use the shear and torsion
    /// thresholds t_V, t_T).
    #[arg(long, default_value = "hhr", value_name = "NAME")]
    pub criterion: fracture::CriterionKind,
    /// Edge notch: remove the Z beams (x, y, ⌊L/2⌋ − 1) with x < N for every y before
    /// loading (0 = none; N < L).
    #[arg(
        long,
        default_value_t = 0,
        value_name = "N",
        allow_negative_numbers = true,
        value_parser = parse_notch
    )]
    pub notch: usize,
    /// Side faces (docs/model.md "Model variants"): open (the paper's, default) or periodic (X and Y
    /// beams wrap around from x = L−1 to x = 0 and y = L−1 to y = 0; needs L ≥ 3). Taken
    /// from the file with --thresholds.
    #[arg(long, value_name = "open|periodic")]
    pub sides: Option<lattice::Sides>,
    /// Body and loading (docs/model.md "Torsion of a cylinder"): cube (default, pulled along
    /// z) or cylinder (radius L/2 about the vertical centre line, bottom clamped, top plane
    /// twisted about the axis; λ is the twist angle in radians, the force the torque; needs
    /// open sides and no notch). Taken from the file with --thresholds.
    #[arg(long, value_name = "cube|cylinder")]
    pub geometry: Option<lattice::Geometry>,
}

#[derive(Debug, clap::Args)]
pub struct RoughnessArgs {
    /// Height-map file: CSV (one line per x), JSON `[[...]]`, or JSON with a `heights` field.
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also compute the local measures of docs/model.md "Local roughness": Δh(ℓ), w(ℓ), the kurtosis of
    /// p(Δh(ℓ)), S(k), and ζ from each with its jackknife error.
    #[arg(long)]
    pub local: bool,
    /// Traces of the local measures. `x`: the X traces h(·, y), one per y, i.e. the columns
    /// of a CSV file (line x holds h(x, 0..ly)). `y`: the Y traces h(x, ·), i.e. each CSV line
    /// (each `heights[x]` of JSON) is one profile: use it for a file of measured 1-D
    /// profiles. `both`: all of them.
    #[arg(long, value_enum, default_value_t = AlongChoice::Both, requires = "local")]
    pub along: AlongChoice,
    /// Traces are open (least-squares line removed) or periodic (mean removed; in the local
    /// measures lags and windows wrap), as the sample's `--sides`: W_x, W_y, W and the local
    /// measures follow it.
    #[arg(long, value_enum, default_value_t = SidesChoice::Open)]
    pub sides: SidesChoice,
    /// One fit window LMIN:LMAX (in ℓ; 2π/k for the spectrum) for all three ζ. Default: each
    /// measure's own window (roughness::FitWindow::default_for), printed with the result.
    #[arg(
        long,
        value_name = "LMIN:LMAX",
        allow_hyphen_values = true,
        value_parser = parse_window,
        requires = "local"
    )]
    pub window: Option<(f64, f64)>,
    /// How open traces are detrended before their spectrum S(k): `end-points` (the
    /// convention: the line through the first and last point, so the trace's periodic
    /// continuation has no jump) or `least-squares` (the line of Δh, w and W, for
    /// comparison: its jump adds a k⁻² spectrum that caps the fitted ζ well below the
    /// surface's; see the roughness crate's bias table). Periodic traces ignore it.
    #[arg(long, value_enum, default_value_t = SpectrumDetrendChoice::EndPoints, requires = "local")]
    pub spectrum_detrend: SpectrumDetrendChoice,
}

/// Detrending of open traces before S(k) (`roughness::SpectrumDetrend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SpectrumDetrendChoice {
    /// The least-squares line removed (for comparison).
    LeastSquares,
    /// The line through the end points removed (the convention).
    EndPoints,
}

/// Traces of `beamfrac roughness --local`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AlongChoice {
    /// X traces h(·, y): the CSV columns.
    X,
    /// Y traces h(x, ·): the CSV lines (one profile per line).
    Y,
    /// Both.
    Both,
}

/// Boundaries of the traces of `beamfrac roughness --local`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SidesChoice {
    /// Least-squares line removed; lags inside the trace.
    Open,
    /// Mean removed; lags and windows wrap around.
    Periodic,
}

/// `--lambda-tol`: the relative tolerance of the decision check, `None` for `off`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambdaTol(pub Option<f64>);

fn parse_lambda_tol(text: &str) -> Result<LambdaTol, String> {
    if text.trim() == "off" {
        return Ok(LambdaTol(None));
    }
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(LambdaTol(Some(v))),
        Ok(0.0) => Err(format!(
            "--lambda-tol must be a positive number, got {text} (to turn the decision check \
             off, write --lambda-tol off)"
        )),
        _ => Err(format!(
            "--lambda-tol must be a positive finite number or `off`, got {text}"
        )),
    }
}

/// A whole number ≥ 0 for `flag`, with a message that says so (a bare `-1` would otherwise
/// meet the generic "invalid digit").
fn non_negative_integer<T: std::str::FromStr>(flag: &str, text: &str) -> Result<T, String> {
    text.trim()
        .parse::<T>()
        .map_err(|_| format!("{flag} must be a non-negative integer, got {text}"))
}

fn parse_seed(text: &str) -> Result<u64, String> {
    non_negative_integer("--seed", text)
}

fn parse_size(text: &str) -> Result<usize, String> {
    non_negative_integer("--size", text)
}

fn parse_notch(text: &str) -> Result<usize, String> {
    non_negative_integer("--notch", text)
}

/// A whole number ≥ 1 for `flag`, with a message that says so.
fn positive_integer<T: std::str::FromStr + PartialEq + From<u8>>(
    flag: &str,
    text: &str,
) -> Result<T, String> {
    match text.trim().parse::<T>() {
        Ok(v) if v != T::from(0) => Ok(v),
        _ => Err(format!("{flag} must be a positive integer, got {text}")),
    }
}

fn parse_max_iter(text: &str) -> Result<usize, String> {
    positive_integer("--max-iter", text)
}

fn parse_threads(text: &str) -> Result<usize, String> {
    positive_integer("--threads", text)
}

fn parse_width(text: &str) -> Result<u32, String> {
    positive_integer("--width", text)
}

fn parse_height(text: &str) -> Result<u32, String> {
    positive_integer("--height", text)
}

fn parse_tol(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "--tol must be a positive finite number, got {text}"
        )),
    }
}

fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| format!("`{text}` is not LMIN:LMAX"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{v}` is not a number"))
    };
    let (lo, hi) = (parse(a)?, parse(b)?);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return Err(format!(
            "window {lo}:{hi} must have 0 < LMIN <= LMAX, both finite"
        ));
    }
    Ok((lo, hi))
}
