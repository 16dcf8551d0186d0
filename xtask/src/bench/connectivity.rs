//! Section 7: cost of the connectivity check after each break, against one operator apply.
//!
//! Beams (outside the fixed planes, skipping unloaded ones whose ends float) are removed in a
//! seeded random order until the cube splits; every removal is followed by
//! `Connectivity::after_break`, exactly as in the breaking loop. The mean and the largest cost
//! per break are compared with one application of the matrix-free operator on the intact
//! lattice, the cheapest part of a solve.

use std::time::Instant;

use anyhow::Result;
use beam_fem::{BeamParams, LatticeOperator};
use lattice::{BreakOutcome, Connectivity, IntactBeams, Lattice};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use solver::LinearOperator;

use super::Config;
use super::table::{Align, Table};

/// Runs section 7.
pub fn section(config: &Config) -> Result<String> {
    let mut table = Table::new(&[
        ("L", Align::Right),
        ("breaks to split", Align::Right),
        ("floating events", Align::Right),
        ("mean µs/break", Align::Right),
        ("max µs/break", Align::Right),
        ("µs/apply", Align::Right),
        ("mean / apply", Align::Right),
    ]);
    for &l in &config.kernel_sizes {
        let lat = Lattice::new(l)?;
        let mut intact = IntactBeams::all(&lat);
        let mut conn = Connectivity::new(&lat);
        let mut order: Vec<usize> = lat
            .beams()
            .filter(|&b| !lat.in_fixed_plane_beam(b))
            .collect();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        let (mut total, mut worst, mut breaks, mut floats) = (0.0f64, 0.0f64, 0usize, 0usize);
        for &b in &order {
            let (lo, hi) = lat.beam_ends(b);
            if conn.is_floating(lo) || conn.is_floating(hi) {
                continue;
            }
            intact.remove(b)?;
            let start = Instant::now();
            let out = conn.after_break(&lat, &intact, b);
            let us = start.elapsed().as_secs_f64() * 1e6;
            total += us;
            worst = worst.max(us);
            breaks += 1;
            floats += usize::from(matches!(out, BreakOutcome::Floating(_)));
            if out == BreakOutcome::Split {
                break;
            }
        }
        let op = LatticeOperator::new(&lat, &BeamParams::default(), &IntactBeams::all(&lat))?;
        let x = vec![1.0; lat.dof_count()];
        let mut y = vec![0.0; lat.dof_count()];
        let apply = config.timer.median(|| op.apply(&x, &mut y)).as_secs_f64() * 1e6;
        let mean = total / breaks as f64;
        table.push(vec![
            l.to_string(),
            breaks.to_string(),
            floats.to_string(),
            format!("{mean:.2}"),
            format!("{worst:.0}"),
            format!("{apply:.1}"),
            format!("{:.3}", mean / apply),
        ]);
    }
    Ok(format!(
        "\n## 7. Connectivity check per break\n\nRandom removal order (seed 7) until the cube \
         splits, `Connectivity::after_break` after each removal; compared with one matrix-free \
         operator apply (a solve costs tens to hundreds of applies).\n\n{}",
        table.markdown()
    ))
}
