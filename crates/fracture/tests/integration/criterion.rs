//! The paper's failure criterion and the tie rule.

use beam_fem::EndForces;
use fracture::{AxialBending, FailureCriterion, Threshold, critical_load, pick_weakest};

fn forces(a: f64, m: [f64; 4]) -> EndForces {
    // [N1, Vy1, Vz1, T1, My1, Mz1, N2, Vy2, Vz2, T2, My2, Mz2]
    EndForces([
        -a, 0.3, 0.1, 5.0, m[0], m[1], a, -0.3, -0.1, -5.0, m[2], m[3],
    ])
}

#[test]
fn pure_axial_and_pure_bending() {
    let t = Threshold {
        axial: 0.4,
        bending: 0.7,
        shear: f64::NAN,
        torsion: f64::NAN,
    };
    let c = AxialBending;
    let lc = c.critical_load(&forces(0.2, [0.0; 4]), &t);
    assert!((lc - 2.0).abs() < 1e-15);
    // compression counts like tension
    assert_eq!(lc, c.critical_load(&forces(-0.2, [0.0; 4]), &t));
    // |M| is the largest of four moments, sign ignored; torsion and shear ignored
    let lc = c.critical_load(&forces(0.0, [0.1, -0.35, 0.2, 0.3]), &t);
    assert!((lc - 2.0).abs() < 1e-15);
    assert_eq!(c.critical_load(&forces(0.0, [0.0; 4]), &t), f64::INFINITY);
}

#[test]
fn combined_load_solves_the_quadratic() {
    let t = Threshold {
        axial: 0.3,
        bending: 1.7,
        shear: f64::NAN,
        torsion: f64::NAN,
    };
    for (a, m) in [(0.1, 0.2), (1e-9, 3.0), (2.0, 1e-12), (0.5, 0.5)] {
        let lc = critical_load(a, m, &t);
        let lhs = (lc * a / t.axial).powi(2) + lc * m / t.bending;
        assert!((lhs - 1.0).abs() < 1e-13, "a={a} m={m}: {lhs}");
        assert!(lc > 0.0);
    }
    // stable for tiny a: no cancellation, λ → t_M/|M|
    let lc = critical_load(1e-12, 2.0, &t);
    assert!((lc - t.bending / 2.0).abs() < 1e-12);
}

#[test]
fn ties_go_to_the_lowest_index() {
    assert_eq!(pick_weakest(&[3.0, 2.0, 2.0, 5.0]), Some(1));
    assert_eq!(pick_weakest(&[3.0, 2.0 + 1e-12, 2.0, 5.0]), Some(1));
    assert_eq!(pick_weakest(&[3.0, 2.0 + 1e-6, 2.0, 5.0]), Some(2));
    assert_eq!(pick_weakest(&[f64::INFINITY; 3]), None);
    assert_eq!(pick_weakest(&[1.0, f64::NAN]), None);
}
