//! The `beamfrac` program as a library: its arguments, the run and its files, the roughness
//! report, the pictures and the VTK export.
//!
//! The binary (`src/main.rs`) is a thin shell over this crate, and so is the Python package
//! (`python/`), which builds its `run`, `load`, `save` and `roughness` on the same functions,
//! so that a run from Python writes the bytes `beamfrac run` writes and refuses bad input
//! with the same messages. Errors are `anyhow` chains: this is the program's own library, not
//! a building block of the physics (those are `fracture`, `roughness` and below).
//!
//! | job | item |
//! | --- | --- |
//! | parse the command line | [`args::Cli`] |
//! | check a run's inputs, draw its thresholds, pick the solver and criterion | [`run::RunPlan::of`] |
//! | run it and make its summary | [`RunPlan::simulation`](run::RunPlan::simulation), [`RunPlan::summary`](run::RunPlan::summary) |
//! | a run's three files, written atomically / read back checked | [`output::write_run`], [`export::FinishedRun::load`] |
//! | save a run's state, resume it (`--resume`) | [`saved_run::SavedRun`], [`saved_run::StateSaver`] |
//! | `beamfrac roughness --json` of a height map in memory | [`roughness_cmd::json_report`] |
//!
//! # Reference
//! The run is the paper's quasi-static loop (Skjetne, Helle & Hansen 2014, Sec. 2), carried
//! out by `fracture`; the files it writes and reads, the VTK export's included, are
//! specified in `docs/model.md`, "Files".
//!
//! # Example
//! A run planned from the command line's words and carried out in memory:
//! ```
//! use beamfrac_cli::args::{Cli, Command};
//! use beamfrac_cli::run::RunPlan;
//! use clap::Parser;
//!
//! let cli = Cli::try_parse_from(["beamfrac", "run", "-o", "unused", "--size", "4"]).unwrap();
//! let Command::Run(args) = cli.command else { unreachable!() };
//! let plan = RunPlan::of(&args).unwrap();
//! let result = plan.simulation().unwrap().run(&mut fracture::Silent).unwrap();
//! let summary = plan.summary(&result).unwrap();
//! assert_eq!(summary.broken, result.events.len());
//! assert!(summary.w > 0.0);
//! ```

#![warn(missing_docs)]

// clap turns doc comments into `--help` text: the argument types are documented by their help
#[allow(missing_docs)]
pub mod args;
pub mod dir_claim;
pub mod export;
pub mod output;
pub mod progress;
pub mod render_cmd;
pub mod roughness_cmd;
pub mod run;
pub mod saved_run;
pub mod stop;
pub mod vtk;

/// Carries out a parsed command line; the binary's `main` after its CPU check.
pub fn execute(cli: args::Cli) -> anyhow::Result<()> {
    match cli.command {
        args::Command::Run(a) => run::run(a),
        args::Command::Roughness(a) => roughness_cmd::roughness(a),
        args::Command::Export(a) => export::export(a),
        args::Command::Render(a) => render_cmd::render(a),
    }
}
