//! The breaking loop's multigrid settings against the solver's defaults.

use beam_fem::{BeamParams, BoundaryConditions, LatticeOperator, load_vector};
use fracture::{lattice_multigrid, lattice_multigrid_with, loop_amg_settings};
use lattice::{IntactBeams, Lattice, floating_nodes};
use solver::{Amg, AmgSettings, CgSettings, CgWorkspace, ConjugateGradient};

/// A lattice with about 30 % of its beams removed (a fixed pseudo-random choice).
fn damaged(l: usize) -> (Lattice, IntactBeams) {
    let lat = Lattice::new(l).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let beams: Vec<_> = intact.iter().collect();
    for b in beams {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        if state % 10 < 3 {
            intact.remove(b).unwrap();
        }
    }
    (lat, intact)
}

#[test]
fn the_loop_smoother_takes_fewer_iterations_than_the_solver_defaults() {
    let (lat, intact) = damaged(10);
    let params = BeamParams::default();
    let bc = BoundaryConditions::open_cube(&lat);
    let free = bc.free_dofs(&floating_nodes(&lat, &intact));
    let mut op = LatticeOperator::new(&lat, &params, &intact).unwrap();
    op.set_free_dofs(&free).unwrap();
    let n = lat.dof_count();
    let (mut b, mut scratch) = (vec![0.0; n], vec![0.0; n]);
    load_vector(&op, &bc, &free, &mut b, &mut scratch);

    let (_, loop_amg) = lattice_multigrid(&lat, &params, &intact, &free).unwrap();
    // the same hierarchy with the solver's default smoother
    let (_, default_amg) =
        lattice_multigrid_with(&lat, &params, &intact, &free, AmgSettings::default()).unwrap();
    assert_eq!(loop_amg.num_levels(), default_amg.num_levels());
    assert!(loop_amg_settings().smoother_degree > AmgSettings::default().smoother_degree);

    let cg = ConjugateGradient::new(CgSettings {
        rel_tol: 1e-8,
        max_iter: 500,
    });
    let mut work = CgWorkspace::new(n);
    let mut iterations = |amg: &Amg| {
        let mut x = vec![0.0; n];
        cg.solve(&op, &amg.with_fine(&op), &b, &mut x, &mut work)
            .unwrap()
            .iterations
    };
    let (with_loop, with_default) = (iterations(&loop_amg), iterations(&default_amg));
    assert!(
        with_loop < with_default,
        "loop settings {with_loop} vs defaults {with_default} iterations"
    );
}
