//! Section 8: the model variants at the default's speed? Whole samples under every failure
//! criterion, with an edge notch and with periodic sides, beside the paper's model on the same seed (issue #23).
//!
//! The thresholds t_A and t_M are the same under every criterion (t_V and t_T come from
//! streams of their own), so the samples differ only in which beams the criterion picks; a
//! criterion that breaks more beams before the split takes longer for that reason alone, so
//! the figure to compare is the time per break, with its CG iterations.

use anyhow::Result;
use fracture::{CriterionKind, RunSettings};

use super::Config;
use super::samples::{Model, SampleRecord, run_sample};
use super::table::{Align, Table, heading, num, ratio};

/// Disorder and seed of the variant runs.
const D: f64 = 2.0;
const SEED: u64 = 1;
/// Solves above this many CG iterations are counted (issue #25's bound).
const MANY_ITERATIONS: usize = 30;

/// The variants measured at size `l`: every criterion, then the paper's criterion with a
/// notch of ⌊L/4⌋ and with periodic sides.
fn models(l: usize) -> Vec<(String, Model)> {
    let mut out: Vec<(String, Model)> = CriterionKind::ALL
        .into_iter()
        .map(|criterion| {
            (
                criterion.flag().to_string(),
                Model {
                    criterion,
                    ..Model::default()
                },
            )
        })
        .collect();
    out.push((
        format!("hhr, notch {}", l / 4),
        Model {
            notch: l / 4,
            ..Model::default()
        },
    ));
    out.push((
        "hhr, periodic".into(),
        Model {
            sides: lattice::Sides::Periodic,
            ..Model::default()
        },
    ));
    out
}

pub fn section(config: &Config) -> Result<String> {
    let mut table = Table::new(&[
        ("L", Align::Right),
        ("model", Align::Left),
        ("breaks", Align::Right),
        ("status", Align::Left),
        ("wall (s)", Align::Right),
        ("CPU (s)", Align::Right),
        ("CPU ms/break", Align::Right),
        ("× hhr per break", Align::Right),
        ("mean CG it./break", Align::Right),
        ("max it.", Align::Right),
        ("solves > 30 it.", Align::Right),
    ]);
    for &l in &config.iteration_sizes {
        let solver = RunSettings::for_size(l).solver;
        let mut baseline: Option<f64> = None;
        for (label, model) in models(l) {
            let r: SampleRecord = run_sample(l, D, SEED, solver, model, config, &label)?;
            let per_break = r.cpu_seconds.unwrap_or(r.seconds) / r.breaks.max(1) as f64;
            let base = *baseline.get_or_insert(per_break);
            let total: usize = r.iterations.iter().sum();
            table.push(vec![
                l.to_string(),
                label,
                r.breaks.to_string(),
                r.status().into(),
                num(r.seconds),
                r.cpu_seconds.map_or("–".into(), num),
                num(1e3 * per_break),
                ratio(per_break / base),
                num(total as f64 / r.breaks.max(1) as f64),
                r.iterations.iter().max().copied().unwrap_or(0).to_string(),
                r.iterations
                    .iter()
                    .filter(|&&i| i > MANY_ITERATIONS)
                    .count()
                    .to_string(),
            ]);
        }
    }
    Ok(format!(
        "{}One sample (D = {D}, seed {SEED}) per size and model variant, with the default run \
         settings of its size, one thread, timed like section 5 (budget: {}), and the CPU time \
         of its thread (where it can be read; else the wall time), which other processes on \
         the machine disturb less. The first row of each size is the paper's model (`hhr`); \
         `× hhr per break` divides each row's CPU time per break by it (same run, same \
         machine). The criteria see the same t_A and t_M; \
         they differ in the beams they break, hence in the number of breaks.\n\n{}",
        heading("8. Model variants"),
        config.budget.map_or("none".into(), |b| format!(
            "{} s per sample",
            b.as_secs_f64()
        )),
        table.markdown()
    ))
}
