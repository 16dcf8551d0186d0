//! Snapshots of crack surfaces (height maps as text grids) and rounded summaries for fixed
//! seeds, one per disorder type: D > 0, D < 0, D = 0. Floats are rounded to 6 significant
//! digits so that round-off does not churn the snapshots, while a change of physics,
//! numbering or random stream shows. Snapshots are never written under CI.

use fracture::{RunResult, RunSettings, Silent, Simulation, SolverSettings, ThresholdSet};
use lattice::Lattice;

fn sample(l: usize, d: f64, seed: u64) -> RunResult {
    let t = ThresholdSet::generate(&Lattice::new(l).unwrap(), d, seed).unwrap();
    let settings = RunSettings {
        solver: SolverSettings::default(),
        ..RunSettings::default()
    };
    Simulation::new(&t, settings)
        .unwrap()
        .run(&mut Silent)
        .unwrap()
}

fn round(v: f64) -> String {
    format!("{v:.5e}")
}

/// The crack surface as rows of y (top to bottom: y = L−1 … 0), columns x, then a summary.
fn describe(r: &RunResult) -> String {
    let h = r.heights.as_ref().unwrap();
    let mut s = String::new();
    for y in (0..h.ly()).rev() {
        let row: Vec<String> = (0..h.lx()).map(|x| format!("{}", h.get(x, y))).collect();
        s += &row.join(" ");
        s += "\n";
    }
    let w = r.roughness.unwrap();
    let peak = r.peak().unwrap();
    let first = &r.events[0];
    let last = r.events.last().unwrap();
    s += &format!(
        "broken {}\npeak_force {} at step {}\nfirst beam {} lambda {}\nlast beam {} lambda {}\nw_x {} w_y {} w {}\n",
        r.events.len(),
        round(peak.force),
        peak.step,
        first.beam,
        round(first.lambda),
        last.beam,
        round(last.lambda),
        round(w.w_x),
        round(w.w_y),
        round(w.w),
    );
    s
}

#[test]
fn surface_weak_tail_d2() {
    insta::assert_snapshot!(describe(&sample(6, 2.0, 1)));
}

#[test]
fn surface_strong_tail_d_minus4() {
    insta::assert_snapshot!(describe(&sample(6, -4.0, 1)));
}

#[test]
fn surface_no_disorder() {
    insta::assert_snapshot!(describe(&sample(5, 0.0, 1)));
}
