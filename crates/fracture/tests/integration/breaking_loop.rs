//! The breaking loop: first break, CG against direct, determinism, replay.

use beam_fem::{
    BeamParams, BoundaryConditions, StiffnessCsr, beam_end_forces, load_vector, total_displacement,
};
use fracture::{
    Control, Ending, PreconditionerKind, RunSettings, Simulation, SolverSettings, ThresholdSet,
};
use lattice::{Axis, HangingPieces, IntactBeams, Lattice, Sides};
use solver::DirectSolver;

use super::common::*;

fn cg(preconditioner: PreconditionerKind) -> SolverSettings {
    SolverSettings::Cg {
        preconditioner,
        rel_tol: 1e-8,
        lambda_tol: Some(1e-8),
        max_iter: 50_000,
    }
}

/// The intact cube is in uniform tension with open and with periodic sides, so the first
/// break is the vertical beam with the smallest t_A, at λ = t_A (L − 1), force λ L²/(L − 1),
/// A = 1/(L − 1), no bending.
#[test]
fn first_break_is_the_weakest_vertical_beam() {
    let cases = [
        (Sides::Open, 4, 2.0, 1),
        (Sides::Open, 5, -4.0, 2),
        (Sides::Open, 6, 4.0, 3),
        (Sides::Open, 4, 1.0, 4),
        (Sides::Periodic, 3, 2.0, 1),
        (Sides::Periodic, 5, -4.0, 2),
        (Sides::Periodic, 6, 4.0, 3),
    ];
    for (sides, l, d, seed) in cases {
        let lat = Lattice::with_sides(l, sides).unwrap();
        let t = ThresholdSet::generate(&lat, d, seed).unwrap();
        let weakest = lat
            .beams()
            .filter(|&b| b % 3 == Axis::Z.index())
            .min_by(|&a, &b| t.get(a).unwrap().axial.total_cmp(&t.get(b).unwrap().axial))
            .unwrap();
        let mut first = None;
        let mut stop_after_one = |e: &fracture::BreakEvent, _: &fracture::Progress| {
            first = Some(e.clone());
            Control::Stop
        };
        let settings = RunSettings {
            sides,
            ..RunSettings::default()
        };
        let result = Simulation::new(&t, settings)
            .unwrap()
            .run(&mut stop_after_one)
            .unwrap();
        assert_eq!(result.ending, Ending::Interrupted);
        let e = first.unwrap();
        assert_eq!(e.beam, weakest, "{sides:?} L={l} D={d}");
        let h = (l - 1) as f64;
        let expect = t.get(weakest).unwrap().axial * h;
        assert!(
            (e.lambda - expect).abs() < 1e-9 * expect,
            "{sides:?} L={l}: λ = {} vs t_A(L−1) = {expect}",
            e.lambda
        );
        assert!((e.force - e.lambda * (l * l) as f64 / h).abs() < 1e-9 * e.force);
        assert!((e.a - 1.0 / h).abs() < 1e-10 && e.m < 1e-10);
    }
}

#[test]
fn iterative_equals_direct_break_for_break() {
    for l in [4, 5, 6] {
        for d in [2.0, 4.0, -4.0] {
            for seed in [1, 2] {
                let t = thresholds(l, d, seed);
                let direct = run(&t, SolverSettings::Direct);
                let iterative = run(&t, SolverSettings::default());
                assert_eq!(direct.ending, Ending::Split);
                assert_same_sequence(
                    &direct,
                    &iterative,
                    1e-6,
                    &format!("L={l} D={d} seed={seed}"),
                );
                assert!(direct.events.iter().all(|e| e.iterations.is_none()));
                assert!(iterative.events.iter().all(|e| e.iterations.is_some()));
                assert!(iterative.events.iter().all(|e| e.recovery.is_none()));
            }
        }
    }
}

/// Hanging nodes met along the break sequence of `r` (replayed on the lattice of `t`).
fn hanging_nodes_met(t: &ThresholdSet, r: &fracture::RunResult) -> usize {
    let lat = *t.lattice();
    let mut intact = IntactBeams::all(&lat);
    let mut pieces = HangingPieces::new(&lat);
    for e in &r.events[..r.events.len() - 1] {
        intact.remove(e.beam).unwrap();
        pieces.update(&lat, &intact);
    }
    pieces.count()
}

#[test]
fn iterative_equals_direct_where_pieces_hang() {
    // The iterative solver takes pieces hanging by one beam out of the solve, the direct
    // one keeps the whole lattice: the same breaks show that the pieces carried no force.
    let mut hanging = 0;
    for (l, d, seed) in [(6, 4.0, 4), (7, 2.0, 5), (7, -4.0, 6)] {
        let t = thresholds(l, d, seed);
        let direct = run(&t, SolverSettings::Direct);
        let amg = run(&t, cg(PreconditionerKind::Amg));
        assert_same_sequence(&direct, &amg, 1e-6, &format!("L={l} D={d} seed={seed}"));
        hanging += hanging_nodes_met(&t, &direct);
    }
    assert!(
        hanging >= 10,
        "the samples met only {hanging} hanging nodes"
    );
}

#[test]
fn a_piece_hanging_by_one_beam_carries_no_force() {
    // Three nodes joined by two beams, held by the +z beam of the first only; the direct
    // solve of the whole lattice.
    let lat = Lattice::new(6).unwrap();
    let piece = [lat.node(2, 2, 2), lat.node(3, 2, 2), lat.node(3, 3, 2)];
    let inner = [
        lat.beam(piece[0], Axis::X).unwrap(),
        lat.beam(piece[1], Axis::Y).unwrap(),
    ];
    let bridge = lat.beam(piece[0], Axis::Z).unwrap();
    let mut intact = IntactBeams::all(&lat);
    for &n in &piece {
        for (b, _) in lat.incident_beams(n).collect::<Vec<_>>() {
            if b != bridge && !inner.contains(&b) && intact.is_intact(b) {
                intact.remove(b).unwrap();
            }
        }
    }
    let new = HangingPieces::new(&lat).update(&lat, &intact);
    assert_eq!(new.nodes, piece.to_vec());
    assert_eq!(new.bridges, vec![bridge]);

    let params = BeamParams::default();
    let bc = BoundaryConditions::open_cube(&lat);
    let free = bc.free_dofs(&vec![false; lat.node_count()]);
    let csr = StiffnessCsr::assemble(&lat, &params, &intact).unwrap();
    let dofs = lat.dof_count();
    let (mut b, mut scratch, mut x, mut u) = (
        vec![0.0; dofs],
        vec![0.0; dofs],
        vec![0.0; dofs],
        vec![0.0; dofs],
    );
    load_vector(&csr, &bc, &free, &mut b, &mut scratch);
    DirectSolver::factorize(csr.matrix(), Some(&free))
        .unwrap()
        .solve(&b, &mut x)
        .unwrap();
    total_displacement(&x, &bc, &free, &mut u);
    let k = params.stiffness();
    let size = |beam| {
        let f = beam_end_forces(&lat, &k, &u, beam);
        f.axial().abs() + f.max_bending()
    };
    let body = size(lat.beam(lat.node(1, 1, 2), Axis::Z).unwrap());
    assert!(body > 0.01, "a body beam is loaded: {body}");
    for beam in inner.into_iter().chain([bridge]) {
        assert!(
            size(beam) < 1e-12 * body,
            "beam {beam}: {} against {body}",
            size(beam)
        );
    }
}

#[test]
fn multigrid_equals_direct_break_for_break() {
    for (l, d, seed) in [(6, 2.0, 1), (7, -4.0, 2), (6, 4.0, 3)] {
        let t = thresholds(l, d, seed);
        let direct = run(&t, SolverSettings::Direct);
        let amg = run(&t, cg(PreconditionerKind::Amg));
        assert_same_sequence(&direct, &amg, 1e-6, &format!("AMG L={l} D={d} seed={seed}"));
    }
}

#[test]
fn jacobi_gives_the_same_sequence() {
    let t = thresholds(5, 2.0, 5);
    let a = run(&t, cg(PreconditionerKind::Jacobi));
    let b = run(&t, cg(PreconditionerKind::BlockJacobi));
    assert_same_sequence(&a, &b, 1e-6, "jacobi vs block-jacobi");
}

/// Also at L = 9, where the multigrid's fine level runs in `f32` (AVX2 builds,
/// L ≥ 8): streamed on one thread, in parallel sweeps on two.
#[test]
fn same_seed_same_events_bit_for_bit_on_1_and_2_threads() {
    for (l, seed) in [(7, 11), (9, 12)] {
        same_events_on_1_and_2_threads(l, seed);
    }
}

fn same_events_on_1_and_2_threads(l: usize, seed: u64) {
    let t = thresholds(l, 2.0, seed);
    let events = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let r = pool.install(|| run(&t, SolverSettings::default()));
        let lines: Vec<String> = r
            .events
            .iter()
            .map(|e| serde_json::to_string(e).unwrap())
            .collect();
        (lines, serde_json::to_string(&r.heights).unwrap())
    };
    let one = events(1);
    assert_eq!(one, events(2));
    assert_eq!(one, events(1), "and again");
}

#[test]
fn run_ends_with_a_split_and_a_consistent_surface() {
    let t = thresholds(6, 2.0, 8);
    let r = run(&t, SolverSettings::default());
    let lat = *t.lattice();
    let heights = r.heights.as_ref().unwrap();
    for x in 0..6 {
        for y in 0..6 {
            let h = heights.get(x, y) as usize;
            assert!(h <= 4, "0 ≤ h ≤ L−2");
            assert!(r.lower_part[lat.node(x, y, h)]);
            assert!((h + 1..6).all(|z| !r.lower_part[lat.node(x, y, z)]));
        }
    }
    // steps count from 1, the peak force is the largest force
    assert!(r.events.iter().enumerate().all(|(i, e)| e.step == i + 1));
    let peak = r.peak().unwrap();
    assert!(r.events.iter().all(|e| e.force <= peak.force));
    // every beam broke at most once
    let mut beams: Vec<_> = r.events.iter().map(|e| e.beam).collect();
    beams.sort();
    beams.dedup();
    assert_eq!(beams.len(), r.events.len());
}

#[test]
fn zero_disorder_is_deterministic_and_splits() {
    let t = thresholds(5, 0.0, 1);
    let direct = run(&t, SolverSettings::Direct);
    let iterative = run(&t, SolverSettings::default());
    assert_same_sequence(&direct, &iterative, 1e-6, "D = 0");
}

#[test]
fn default_tolerance_tightens_above_l16() {
    use fracture::{LARGEST_L_AT_BASE_TOL, default_rel_tol};
    for l in 3..=LARGEST_L_AT_BASE_TOL {
        assert_eq!(
            SolverSettings::for_size(l),
            SolverSettings::default(),
            "L = {l}"
        );
        assert_eq!(RunSettings::for_size(l), RunSettings::default(), "L = {l}");
    }
    // continuous at L = 16, then falling as L^-2.5 (error ≈ 0.1·tol·L^2.5 stays put)
    let mut previous = default_rel_tol(LARGEST_L_AT_BASE_TOL);
    for l in LARGEST_L_AT_BASE_TOL + 1..=128 {
        let tol = default_rel_tol(l);
        assert!(tol < previous && tol > 0.8 * previous, "L = {l}: {tol:e}");
        let scaled = tol * (l as f64).powf(2.5);
        assert!(
            (scaled / (1e-8 * 16f64.powf(2.5)) - 1.0).abs() < 1e-12,
            "L = {l}"
        );
        SolverSettings::for_size(l).validate().unwrap();
        previous = tol;
    }
    assert!((default_rel_tol(24) - 3.63e-9).abs() < 0.01e-9);
    assert!((default_rel_tol(32) - 1.77e-9).abs() < 0.01e-9);
}

#[test]
fn bad_settings_are_errors() {
    let t = thresholds(4, 2.0, 1);
    let bad = SolverSettings::Cg {
        preconditioner: PreconditionerKind::Jacobi,
        rel_tol: -1.0,
        lambda_tol: None,
        max_iter: 10,
    };
    assert!(
        Simulation::new(
            &t,
            RunSettings {
                solver: bad,
                ..RunSettings::default()
            }
        )
        .is_err()
    );
    // an iteration cap too small for the tolerance is a solver error, not a silent result
    // (the first solve starts from the exact intact state and needs no iteration)
    let tiny = SolverSettings::Cg {
        preconditioner: PreconditionerKind::Jacobi,
        rel_tol: 1e-12,
        lambda_tol: None,
        max_iter: 2,
    };
    let sim = Simulation::new(
        &t,
        RunSettings {
            solver: tiny,
            ..RunSettings::default()
        },
    )
    .unwrap();
    let err = sim.run(&mut fracture::Silent).unwrap_err();
    assert!(err.to_string().contains("break 2"), "{err}");
}

#[test]
fn shipped_regression_sample_replays() {
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/regression/L5_D2_seed42"
    );
    let text = std::fs::read_to_string(format!("{dir}/thresholds.json")).unwrap();
    let t = ThresholdSet::from_json(&text).unwrap();
    let expected: Vec<fracture::BreakEvent> =
        std::fs::read_to_string(format!("{dir}/events.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
    // λ and force to 1e-8 (direct) or 1e-7 (CG with its default tolerances, which give λ to
    // a few 1e-8 here)
    for (solver, rel) in [
        (SolverSettings::Direct, 1e-8),
        (SolverSettings::default(), 1e-7),
    ] {
        let r = run(&t, solver);
        assert_eq!(r.events.len(), expected.len());
        for (e, x) in r.events.iter().zip(&expected) {
            assert_eq!(
                (e.beam, e.x, e.y, e.z, e.axis),
                (x.beam, x.x, x.y, x.z, x.axis),
                "break {}",
                e.step
            );
            // unit-load A and |M| to 1e-6 relative above an absolute floor of 1e-10 (CG's
            // tolerance is relative to the whole load vector)
            assert!(
                (e.lambda - x.lambda).abs() <= rel * x.lambda,
                "λ at break {}: {} vs {} ({:.1e})",
                e.step,
                e.lambda,
                x.lambda,
                (e.lambda - x.lambda).abs() / x.lambda
            );
            assert!(
                (e.force - x.force).abs() <= rel * x.force,
                "force at break {}",
                e.step
            );
            assert!(
                (e.a - x.a).abs() <= 1e-6 * x.a.abs() + 1e-10,
                "A at break {}",
                e.step
            );
            assert!(
                (e.m - x.m).abs() <= 1e-6 * x.m.abs() + 1e-10,
                "|M| at break {}",
                e.step
            );
        }
    }
}

/// Regression (session 23): this `mises` sample of the campaign `data/campaigns/mises.toml`
/// (D = 4, L = 14, sample 2) stopped at break 3673, where CG broke down under the updated
/// multigrid hierarchy (`rᵀz < 0` after 3 iterations: the first coarse level's `λ_max(D⁻¹A)`
/// had risen 22 % above its Chebyshev bound, `docs/benchmarks.md` 5s). The engine now
/// rebuilds the hierarchy and restarts the solve, so the sample runs to the split.
#[test]
fn a_multigrid_breakdown_is_recovered_by_a_rebuild() {
    let t = thresholds(14, 4.0, 16_740_254_438_342_532_472);
    let settings = RunSettings {
        solver: SolverSettings::Cg {
            preconditioner: PreconditionerKind::Amg,
            rel_tol: 1e-8,
            lambda_tol: Some(1e-8),
            max_iter: 50_000,
        },
        ..RunSettings::for_size(14)
    };
    let result = fracture::CriterionKind::Mises
        .simulation(&t, settings)
        .unwrap()
        .run(&mut fracture::Silent)
        .unwrap();
    assert!(result.events.len() > 3673, "{} breaks", result.events.len());
    assert!(result.roughness.is_some(), "the cube did not split");
    // the recovery is recorded at the break whose solve broke down, and only there
    let recovered: Vec<_> = result
        .events
        .iter()
        .filter_map(|e| e.recovery.map(|r| (e.step, r)))
        .collect();
    assert_eq!(recovered, [(3673, fracture::Recovery::Rebuilt)]);
}
