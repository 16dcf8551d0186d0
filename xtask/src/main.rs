//! `cargo xtask …`: developer tasks of the beamfrac workspace.
//!
//! - `bench`: operator, solver and whole-sample benchmarks; writes `docs/benchmarks.md`.
//! - `compare`: break sequences of the iterative solver against the direct one.

mod bench;
mod compare;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "xtask", about = "beamfrac developer tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Benchmarks: operator apply, CG iterations, time per break.
    Bench(bench::BenchArgs),
    /// Run samples with CG and with the direct solver and compare them break for break.
    Compare(compare::CompareArgs),
}

fn main() -> std::process::ExitCode {
    let outcome = match Cli::parse().command {
        Command::Bench(a) => bench::run(a),
        Command::Compare(a) => compare::run(a),
    };
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
