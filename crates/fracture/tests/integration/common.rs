//! Shared helpers.

use fracture::{RunResult, RunSettings, Silent, Simulation, SolverSettings, ThresholdSet};
use lattice::Lattice;

pub fn thresholds(l: usize, d: f64, seed: u64) -> ThresholdSet {
    ThresholdSet::generate(&Lattice::new(l).unwrap(), d, seed).unwrap()
}

pub fn run(t: &ThresholdSet, solver: SolverSettings) -> RunResult {
    let settings = RunSettings {
        solver,
        ..RunSettings::default()
    };
    Simulation::new(t, settings)
        .unwrap()
        .run(&mut Silent)
        .unwrap()
}

/// Asserts that two runs break the same beams in the same order, with λ and force agreeing to
/// `rel` and identical crack surfaces.
pub fn assert_same_sequence(a: &RunResult, b: &RunResult, rel: f64, what: &str) {
    assert_eq!(a.events.len(), b.events.len(), "{what}: number of breaks");
    for (ea, eb) in a.events.iter().zip(&b.events) {
        assert_eq!(ea.beam, eb.beam, "{what}: break {}", ea.step);
        let close = |x: f64, y: f64| (x - y).abs() <= rel * x.abs().max(y.abs());
        assert!(
            close(ea.lambda, eb.lambda),
            "{what}: λ at break {}: {} vs {}",
            ea.step,
            ea.lambda,
            eb.lambda
        );
        assert!(
            close(ea.force, eb.force),
            "{what}: force at break {}",
            ea.step
        );
    }
    assert_eq!(a.heights, b.heights, "{what}: heights");
    let (ra, rb) = (a.roughness.unwrap(), b.roughness.unwrap());
    assert!((ra.w - rb.w).abs() <= 1e-12 * ra.w.max(1.0), "{what}: W");
}
