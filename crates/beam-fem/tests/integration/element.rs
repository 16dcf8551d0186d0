//! The 12×12 element: symmetry, definiteness, closed forms, cantilever, rigid motions.

use beam_fem::*;
use lattice::Axis;
use nalgebra::{SMatrix, SVector};

use super::common::*;

#[test]
fn element_is_symmetric_psd_with_six_zero_modes() {
    let p = BeamParams::default();
    for axis in Axis::ALL {
        let k = global_matrix(&p, axis);
        assert_eq!(k, k.transpose(), "axis {axis:?}");
        let eig = k.symmetric_eigen().eigenvalues;
        let zero = eig.iter().filter(|e| e.abs() < 1e-12).count();
        assert_eq!(zero, 6, "axis {axis:?}: {eig}");
        assert!(eig.iter().all(|&e| e > -1e-12), "axis {axis:?}: {eig}");
    }
}

#[test]
fn closed_form_entries() {
    let k = local_matrix(&BeamParams::default());
    let close = |i: usize, j: usize, v: f64| {
        assert!(
            (k[(i, j)] - v).abs() < 1e-15,
            "k[{i},{j}] = {} ≠ {v}",
            k[(i, j)]
        );
    };
    close(0, 0, 1.0); // axial
    close(0, 6, -1.0);
    close(3, 3, 1.0); // torsion
    close(3, 9, -1.0);
    close(1, 1, 1.0 / 5.0); // transverse
    close(1, 7, -1.0 / 5.0);
    close(2, 2, 1.0 / 5.0);
    close(1, 5, 1.0 / 10.0); // moment–shear coupling, v–θz
    close(1, 11, 1.0 / 10.0);
    close(2, 4, -1.0 / 10.0); // w–θy has the opposite sign
    close(5, 5, 1.0 / 6.0); // own-end moment
    close(4, 4, 1.0 / 6.0);
    close(5, 11, -1.0 / 15.0); // far-end moment
    close(4, 10, -1.0 / 15.0);
    close(0, 1, 0.0);
    close(3, 4, 0.0);
    // the three distinct non-zero moment entries per plane and nothing else couples planes
    let p = BeamParams::default().stiffness();
    assert!((p.own_moment - 1.0 / 6.0).abs() < 1e-15);
    assert!((p.far_moment + 1.0 / 15.0).abs() < 1e-15);
}

/// Clamp end 1, load end 2, solve the 6×6 system of end 2.
fn cantilever(params: &BeamParams, load: [f64; 6]) -> [f64; 6] {
    let k = local_matrix(params);
    let k22: SMatrix<f64, 6, 6> = k.fixed_view::<6, 6>(6, 6).into();
    let u = k22
        .cholesky()
        .expect("end block is SPD")
        .solve(&SVector::from(load));
    [u[0], u[1], u[2], u[3], u[4], u[5]]
}

#[test]
fn cantilever_formulas() {
    for params in [
        BeamParams::default(),
        BeamParams {
            alpha: 0.5,
            beta: 2.0,
            gamma: 3.0,
            epsilon: 1.5,
        },
    ] {
        let f = 0.7;
        let (ei, ga, ea, gj) = (
            1.0 / params.gamma,
            1.0 / params.beta,
            1.0 / params.alpha,
            1.0 / params.epsilon,
        );
        // transverse force along y': deflection Fℓ³/(3EI) + Fℓ/(GA), rotation θz = Fℓ²/(2EI)
        let u = cantilever(&params, [0.0, f, 0.0, 0.0, 0.0, 0.0]);
        assert!((u[1] - (f / (3.0 * ei) + f / ga)).abs() < 1e-12, "{u:?}");
        assert!((u[5] - f / (2.0 * ei)).abs() < 1e-12, "{u:?}");
        // along z': same deflection, rotation about y' is negative (dw/dx = −θy)
        let u = cantilever(&params, [0.0, 0.0, f, 0.0, 0.0, 0.0]);
        assert!((u[2] - (f / (3.0 * ei) + f / ga)).abs() < 1e-12, "{u:?}");
        assert!((u[4] + f / (2.0 * ei)).abs() < 1e-12, "{u:?}");
        // axial and torsion
        let u = cantilever(&params, [f, 0.0, 0.0, f, 0.0, 0.0]);
        assert!(
            (u[0] - f / ea).abs() < 1e-12 && (u[3] - f / gj).abs() < 1e-12,
            "{u:?}"
        );
        // end moment M about z': rotation Mℓ/EI, deflection Mℓ²/(2EI)
        let u = cantilever(&params, [0.0, 0.0, 0.0, 0.0, 0.0, f]);
        assert!(
            (u[5] - f / ei).abs() < 1e-12 && (u[1] - f / (2.0 * ei)).abs() < 1e-12,
            "{u:?}"
        );
    }
}

#[test]
fn rigid_motions_give_zero_end_forces() {
    let k = BeamParams::default().stiffness();
    let mut r = rng(7);
    for axis in Axis::ALL {
        for _ in 0..20 {
            let t: [f64; 3] = random_vec(&mut r, 3).try_into().unwrap();
            let w: [f64; 3] = random_vec(&mut r, 3).try_into().unwrap();
            let origin: [f64; 3] = random_vec(&mut r, 3).try_into().unwrap();
            let mut far = origin;
            far[axis.index()] += 1.0;
            let ui = rigid_motion(t, w, origin);
            let uj = rigid_motion(t, w, far);
            let f = end_forces(&k, axis.index(), &ui, &uj);
            assert!(max_abs(&f.0) < 1e-14, "axis {axis:?}: {:?}", f.0);
        }
    }
}

#[test]
fn end_forces_equal_element_matrix_times_displacement() {
    let p = BeamParams::default();
    let k = p.stiffness();
    let mut r = rng(11);
    for axis in Axis::ALL {
        let g = global_matrix(&p, axis);
        let u = random_vec(&mut r, 12);
        let f = g * SVector::<f64, 12>::from_column_slice(&u);
        let ui: [f64; 6] = u[..6].try_into().unwrap();
        let uj: [f64; 6] = u[6..].try_into().unwrap();
        let (lo, hi) = nodal_forces(&k, axis.index(), &ui, &uj);
        let fast: Vec<f64> = lo.iter().chain(&hi).copied().collect();
        assert!(max_abs_diff(&fast, f.as_slice()) < 1e-14, "axis {axis:?}");
        // local order: N2 is the axial component at the upper end, positive in tension
        let e = end_forces(&k, axis.index(), &[0.0; 6], &{
            let mut v = [0.0; 6];
            v[axis.index()] = 0.25;
            v
        });
        assert!((e.axial() - 0.25).abs() < 1e-15);
        assert_eq!(e.max_bending(), 0.0);
    }
}

#[test]
fn bad_parameters_are_rejected() {
    let p = BeamParams {
        beta: -1.0,
        ..BeamParams::default()
    };
    assert!(p.validate().is_err());
    let p = BeamParams {
        gamma: f64::NAN,
        ..BeamParams::default()
    };
    assert!(p.validate().is_err());
}
