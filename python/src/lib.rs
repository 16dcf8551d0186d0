//! `beamfrac._beamfrac`: the compiled half of the Python package `beamfrac`.
//!
//! Every function here is a thin layer over the workspace's crates, so Python runs the code
//! the command line runs, not a second copy of it:
//! - `run::run` turns its arguments into the words of `beamfrac run` and parses them with the
//!   program's own parser ([`beamfrac_cli::args::Cli`]), so bad input is refused with the
//!   command line's message, then carries the run out with [`beamfrac_cli::run::RunPlan`];
//! - `run::RunRecord::save` writes the files `beamfrac run` writes, with its functions
//!   ([`beamfrac_cli::output::write_run`]); `run::load` reads them with `beamfrac export`'s checks;
//! - `roughness::roughness_json` is `beamfrac roughness --json` on an array;
//! - `scaling::scaling_json` is the `scaling` crate's finite-size analysis on arrays;
//! - `campaign::campaign_samples` reads a campaign's results directory (`campaign::store`);
//! - `campaign_run::campaign_run` runs a campaign's samples with `campaign::run::Runner`, as
//!   `cargo xtask campaign` does, `campaign_run::campaign_status` gives its status table and
//!   `campaign_run::campaign_survey` the same survey per sample.
//!
//! The Python side (`python/beamfrac/*.py`) gives these their keyword arguments, docstrings and
//! numpy types. Errors: bad input raises `ValueError`, a file that cannot be read or written
//! `OSError`; a panic is caught and raised as `RuntimeError`, never as Python's
//! `PanicException`.

mod campaign;
mod campaign_run;
mod errors;
mod roughness;
mod run;
mod scaling;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _beamfrac(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::load, m)?)?;
    m.add_class::<run::RunRecord>()?;
    m.add_function(wrap_pyfunction!(roughness::roughness_json, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::scaling_json, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_samples, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run::campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run::campaign_status, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run::campaign_survey, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_RESAMPLES", ::scaling::DEFAULT_RESAMPLES)?;
    m.add("DEFAULT_SEED", ::scaling::DEFAULT_SEED)?;
    m.add(
        "DEFAULT_CORRECTION_MIN_L",
        ::scaling::DEFAULT_CORRECTION_MIN_L,
    )?;
    Ok(())
}
