//! The breaking loop's multigrid settings against the solver's defaults.

use beam_fem::{BeamParams, BoundaryConditions, LatticeOperator, load_vector};
use fracture::{lattice_multigrid, loop_amg_settings};
use lattice::{IntactBeams, Lattice, floating_nodes};
use solver::{
    Amg, AmgSettings, CgSettings, CgWorkspace, ConjugateGradient, NOT_AGGREGATED, box_aggregates,
    rigid_body_modes_3d,
};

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

    let (csr, loop_amg) = lattice_multigrid(&lat, &params, &intact, &free).unwrap();
    // the same hierarchy with the solver's default smoother
    let mut agg = box_aggregates([10; 3], [3; 3]);
    for n in lat.plane(0).chain(lat.plane(9)) {
        agg[n] = NOT_AGGREGATED;
    }
    let coords: Vec<[f64; 3]> = (0..lat.node_count())
        .map(|n| {
            let (x, y, z) = lat.coords(n);
            [x as f64, y as f64, z as f64]
        })
        .collect();
    let modes = rigid_body_modes_3d(&coords);
    let default_amg =
        Amg::new(csr.matrix(), &free, 6, &agg, &modes, AmgSettings::default()).unwrap();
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
