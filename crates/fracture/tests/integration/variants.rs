//! The failure criteria beyond the paper (docs/model.md "Model variants") on single-beam loads whose
//! critical loads are worked out by hand in the comments.

use beam_fem::EndForces;
use fracture::{
    AxialBending, AxialBendingVector, CriterionKind, FailureCriterion, LinearTension, Mises,
    Principal, Threshold,
};

/// t_A = 0.5, t_M = 0.25, t_V = 2, t_T = 0.8.
const T: Threshold = Threshold {
    axial: 0.5,
    bending: 0.25,
    shear: 2.0,
    torsion: 0.8,
};

// [N1, Vy1, Vz1, T1, My1, Mz1, N2, Vy2, Vz2, T2, My2, Mz2]
const N1: usize = 0;
const VY1: usize = 1;
const VZ1: usize = 2;
const T1: usize = 3;
const MY1: usize = 4;
const MZ1: usize = 5;
const N2: usize = 6;
const VY2: usize = 7;
const VZ2: usize = 8;
const T2: usize = 9;
const MY2: usize = 10;
const MZ2: usize = 11;

fn load(entries: &[(usize, f64)]) -> EndForces {
    let mut f = [0.0; 12];
    for &(i, v) in entries {
        f[i] = v;
    }
    EndForces(f)
}

/// λ_c of the five criteria, in the order hhr, hhr-vector, linear-tension, principal, mises.
fn all(f: &EndForces) -> [f64; 5] {
    [
        AxialBending.critical_load(f, &T),
        AxialBendingVector.critical_load(f, &T),
        LinearTension.critical_load(f, &T),
        Principal.critical_load(f, &T),
        Mises.critical_load(f, &T),
    ]
}

fn assert_close(got: [f64; 5], want: [f64; 5], what: &str) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let ok = if w.is_infinite() {
            *g == w
        } else {
            (g - w).abs() <= 1e-14 * w
        };
        assert!(ok, "{what}: criterion {i} gives {g}, expected {w}");
    }
}

const INF: f64 = f64::INFINITY;

#[test]
fn pure_tension_and_pure_compression() {
    // A = 0.2: A/t_A = 0.4. hhr: a = 0.16, b = 0, λ = 2/√0.64 = 2.5; linear: g = 0.4;
    // principal: σ = 0.4, τ = 0, g = 0.2 + √0.04 = 0.4; mises: g = √0.16 = 0.4. All λ = 2.5.
    let tension = load(&[(N1, -0.2), (N2, 0.2)]);
    assert_close(all(&tension), [2.5; 5], "tension");
    // A = −0.2: the quadratic criteria count it like tension, A₊ = 0 for the others.
    let compression = load(&[(N1, 0.2), (N2, -0.2)]);
    assert_close(all(&compression), [2.5, 2.5, INF, INF, INF], "compression");
}

#[test]
fn pure_bending_about_y_and_about_z() {
    // My1 = 0.1, My2 = −0.05: max |M| = 0.1 by either measure, |M|/t_M = 0.4.
    // hhr: b = 0.4, λ = 2/(0.4 + 0.4) = 2.5; the others: g = 0.4 (principal 0.2 + 0.2).
    let about_y = load(&[(MY1, 0.1), (MY2, -0.05)]);
    assert_close(all(&about_y), [2.5; 5], "bending about y");
    // Mz2 = −0.1 alone: the same.
    let about_z = load(&[(MZ2, -0.1)]);
    assert_close(all(&about_z), [2.5; 5], "bending about z");
}

#[test]
fn oblique_bending_separates_the_plane_maximum_from_the_vector() {
    // My1 = 0.03, Mz1 = 0.04: hhr takes max(0.03, 0.04) = 0.04, b = 0.16, λ = 1/0.16 = 6.25;
    // the others |M_1| = √(0.0009 + 0.0016) = 0.05, 0.05/0.25 = 0.2, λ = 5.
    let f = load(&[(MY1, 0.03), (MZ1, 0.04)]);
    assert_close(all(&f), [6.25, 5.0, 5.0, 5.0, 5.0], "oblique bending");
    assert_eq!(AxialBending.bending_measure(&f), 0.04);
    for m in [
        AxialBendingVector.bending_measure(&f),
        LinearTension.bending_measure(&f),
        Principal.bending_measure(&f),
        Mises.bending_measure(&f),
    ] {
        assert!((m - 0.05).abs() < 1e-16, "{m}");
    }
}

#[test]
fn pure_shear_and_pure_torsion() {
    // Vy = ±0.3, Vz = ±0.4 at both ends: |V_e| = 0.5, τ = 0.5/t_V = 0.25, σ = 0.
    // principal: g = 0 + √(0 + 0.0625) = 0.25, λ = 4; mises: g = √3 · 0.25, λ = 4/√3.
    // hhr, hhr-vector and linear-tension ignore shear: λ = ∞.
    let shear = load(&[(VY1, 0.3), (VZ1, 0.4), (VY2, -0.3), (VZ2, -0.4)]);
    let want = [INF, INF, INF, 4.0, 4.0 / 3f64.sqrt()];
    assert_close(all(&shear), want, "shear");
    // T1 = −0.2, T2 = 0.2: τ = 0.2/t_T = 0.25, the same numbers.
    let torsion = load(&[(T1, -0.2), (T2, 0.2)]);
    assert_close(all(&torsion), want, "torsion");
    // nothing at all: g = 0, λ = ∞ for every criterion
    assert_close(all(&load(&[])), [INF; 5], "unloaded");
}

#[test]
fn combined_loads_take_the_worse_end() {
    // A = 0.1 (A/t_A = 0.2), My1 = 0.05 (0.2), T1 = 0.24, T2 = −0.24 (0.3 each),
    // V2 = (0.6, 0.8) (|V_2| = 1, 0.5).
    // End 1: σ = 0.2 + 0.2 = 0.4, τ = 0.3; end 2: σ = 0.2, τ = 0.5 + 0.3 = 0.8.
    // principal: end 1 0.2 + √(0.04 + 0.09) = 0.5606, end 2 0.1 + √(0.01 + 0.64) = 0.9062,
    //   λ = 1/(0.1 + √0.65);
    // mises: end 1 √(0.16 + 0.27) = 0.656, end 2 √(0.04 + 1.92) = 1.4, λ = 1/1.4;
    // hhr and hhr-vector (|M| = 0.05 both ways): a = 0.04, b = 0.2,
    //   λ = 2/(0.2 + √(0.04 + 0.16)) = 2/(0.2 + √0.2); linear: g = 0.4, λ = 2.5.
    let mixed = [
        (N1, -0.1),
        (N2, 0.1),
        (MY1, 0.05),
        (T1, 0.24),
        (T2, -0.24),
        (VY2, 0.6),
        (VZ2, 0.8),
    ];
    let hhr = 2.0 / (0.2 + 0.2f64.sqrt());
    let tension = load(&mixed);
    assert_close(
        all(&tension),
        [hhr, hhr, 2.5, 1.0 / (0.1 + 0.65f64.sqrt()), 1.0 / 1.4],
        "combined, tension",
    );
    // The same with A = −0.1: σ = 0.2 at end 1 and 0 at end 2.
    // principal: end 1 0.1 + √(0.01 + 0.09) = 0.416, end 2 0 + 0.8 = 0.8, λ = 1.25;
    // mises: end 1 √(0.04 + 0.27) = 0.557, end 2 √(3 · 0.64) = 0.8√3, λ = 1/(0.8√3);
    // hhr unchanged (A²); linear: g = 0.2, λ = 5.
    let mut compressed = mixed;
    compressed[0].1 = 0.1;
    compressed[1].1 = -0.1;
    let compression = load(&compressed);
    assert_close(
        all(&compression),
        [hhr, hhr, 5.0, 1.25, 1.0 / (0.8 * 3f64.sqrt())],
        "combined, compression",
    );
}

#[test]
fn a_missing_shear_threshold_is_a_nan_not_a_number() {
    let t = Threshold {
        shear: f64::NAN,
        torsion: f64::NAN,
        ..T
    };
    let f = load(&[(N2, 0.2)]);
    assert!(Principal.critical_load(&f, &t).is_nan());
    assert!(Mises.critical_load(&f, &t).is_nan());
    assert_eq!(LinearTension.critical_load(&f, &t), 2.5);
}

#[test]
fn names_parse_and_unknown_names_list_the_valid_ones() {
    for k in CriterionKind::ALL {
        assert_eq!(k.flag().parse::<CriterionKind>().unwrap(), k);
    }
    assert_eq!(CriterionKind::default(), CriterionKind::Hhr);
    // the default's summary name is the one every earlier summary and campaign hash holds
    assert_eq!(
        CriterionKind::Hhr.name(),
        "axial-bending (Skjetne et al. 2014, Eq. 23)"
    );
    let err = "tresca".parse::<CriterionKind>().unwrap_err().to_string();
    assert_eq!(
        err,
        "unknown failure criterion `tresca`: valid names are hhr, hhr-vector, linear-tension, principal, mises"
    );
    assert!(CriterionKind::Principal.uses_shear_torsion());
    assert!(CriterionKind::Mises.uses_shear_torsion());
    assert!(!CriterionKind::LinearTension.uses_shear_torsion());
}

/// The default criterion through [`CriterionKind`] gives, bit for bit, what the program gave
/// before the variants existed: figures of `beamfrac run -L 6 -D -4 -s 1 --solver direct`
/// from the build of commit de42ba5 (events.jsonl and summary.json were byte-identical to
/// this build's).
#[test]
fn the_default_is_the_run_of_before_bit_for_bit() {
    let t = super::common::thresholds(6, -4.0, 1);
    let settings = fracture::RunSettings {
        solver: fracture::SolverSettings::Direct,
        ..fracture::RunSettings::default()
    };
    let r = CriterionKind::default()
        .simulation(&t, settings)
        .unwrap()
        .run(&mut fracture::Silent)
        .unwrap();
    assert_eq!(r.events.len(), 195);
    let last = r.events.last().unwrap();
    assert_eq!((last.beam, last.lambda), (224, 1298.6714950549867));
    assert_eq!(
        (r.events[100].beam, r.events[100].m),
        (525, 0.03192532879446142)
    );
    assert_eq!(r.peak().unwrap().force, 158.55368186423172);
    assert_eq!(r.roughness.unwrap().w, 0.4802997300517987);
}
