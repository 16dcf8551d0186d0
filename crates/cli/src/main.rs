//! `beamfrac`: break a disordered beam-lattice cube and measure its crack roughness.

mod args;
mod output;
mod progress;
mod roughness_cmd;
mod run;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = args::Cli::parse();
    let outcome = match cli.command {
        args::Command::Run(a) => run::run(a),
        args::Command::Roughness(a) => roughness_cmd::roughness(a),
    };
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
