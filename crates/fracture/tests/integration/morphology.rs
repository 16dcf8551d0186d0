//! The crack morphology (docs/model.md "Crack morphology"): the surface measures against
//! exact planes and against a second implementation (QR least squares written here), the helix
//! sign, the channel shares against the end forces they are inferred from, and the record of a
//! cylinder's run.

use beam_fem::{BeamParams, EndForces, end_forces};
use fracture::{
    AxialBending, AxialBendingVector, BreakEvent, Channel, CriterionKind, FailureCriterion,
    LinearTension, Mises, Principal, RunSettings, SampleSummary, Silent, Threshold, ThresholdSet,
    channel_shares, crack_morphology, splitmix64, surface_morphology,
};
use lattice::{Geometry, Lattice, Sides};
use roughness::HeightMap;

fn uniform(i: u64) -> f64 {
    (splitmix64(i) >> 11) as f64 / (1u64 << 53) as f64
}

fn body(l: usize, g: Geometry) -> Lattice {
    Lattice::with_geometry(l, Sides::Open, g).unwrap()
}

fn map_of(l: usize, h: impl Fn(f64, f64) -> f64) -> HeightMap {
    // x-major, as HeightMap::values
    let values = (0..l * l)
        .map(|i| h((i / l) as f64, (i % l) as f64))
        .collect();
    HeightMap::new(l, l, values).unwrap()
}

/// A plane of slope s in any direction is inclined by atan(s) at every column, lies on its own
/// mean surface (w_⊥ = 0), and has no helical sense (its helix angles cancel by symmetry), on
/// both bodies and for several sizes, ρ = max(L/4, 1) among them.
#[test]
fn planes_are_inclined_by_their_slope_and_have_no_helix() {
    for g in [Geometry::Cube, Geometry::Cylinder] {
        for (l, slope, dir) in [
            (3, 0.5, 0.0),
            (8, 1.0, 0.3),
            (13, 2.0, 1.1),
            (16, 0.25, 2.0),
        ] {
            let (cx, cy) = (f64::cos(dir) * slope, f64::sin(dir) * slope);
            let map = map_of(l, |x, y| 3.0 + cx * x + cy * y);
            let s = surface_morphology(&body(l, g), &map);
            assert_eq!(s.fit_radius, (l as f64 / 4.0).max(1.0));
            assert!(
                (s.inclination_deg - slope.atan().to_degrees()).abs() < 1e-9,
                "{g} {l}: {s:?}"
            );
            assert!(s.w_normal < 1e-9, "{s:?}");
            assert!(s.helix_angle_deg.abs() < 1e-9, "{g} {l}: {s:?}");
        }
        let flat = surface_morphology(&body(10, g), &map_of(10, |_, _| 4.0));
        assert_eq!(
            (flat.inclination_deg, flat.helix_angle_deg, flat.w_normal),
            (0.0, 0.0, 0.0)
        );
    }
}

/// The helix angle's sign: a screw surface h = −kφ, which descends along the twist's +φ (the
/// hand of the principal-stress helicoid under a positive twist), has ψ > 0, and its mirror
/// image the same ψ < 0 and the same inclination (measured: ψ = 5.5° at k = 3, L = 24).
#[test]
fn the_helix_angle_has_the_sense_of_the_twist() {
    let l = 24;
    let c = (l as f64 - 1.0) / 2.0;
    let lattice = body(l, Geometry::Cylinder);
    // h = −k φ, φ from the +x direction, the cut along −x
    let screw = |sign: f64| map_of(l, move |x, y| sign * -3.0 * (y - c).atan2(x - c));
    let right = surface_morphology(&lattice, &screw(1.0));
    let left = surface_morphology(&lattice, &screw(-1.0));
    // the columns within ρ of the cut, where h climbs by 2πk along +φ, take a share away
    assert!(right.helix_angle_deg > 2.0, "{right:?}");
    assert!((right.helix_angle_deg + left.helix_angle_deg).abs() < 1e-9);
    assert!((right.inclination_deg - left.inclination_deg).abs() < 1e-9);
}

/// The surface measures equal a second implementation of docs/model.md's definitions: the
/// neighbourhoods listed directly, each least-squares plane by a QR factorisation (modified
/// Gram–Schmidt) of its design matrix, on random integer surfaces of both bodies.
#[test]
fn surface_measures_equal_a_qr_implementation() {
    for (case, (l, g)) in [
        (7, Geometry::Cylinder),
        (12, Geometry::Cube),
        (17, Geometry::Cylinder),
    ]
    .into_iter()
    .enumerate()
    {
        let lattice = body(l, g);
        let map = map_of(l, |x, y| {
            (uniform(1000 * case as u64 + (x * 31.0 + y) as u64) * 6.0).floor() + 0.3 * x
        });
        let s = surface_morphology(&lattice, &map);
        let r = reference(&lattice, &map);
        assert!((s.inclination_deg - r.0).abs() < 1e-9, "{s:?} {r:?}");
        assert!((s.helix_angle_deg - r.1).abs() < 1e-9, "{s:?} {r:?}");
        assert!((s.w_normal - r.2).abs() < 1e-9, "{s:?} {r:?}");
        assert!(s.w_normal > 0.1 && s.inclination_deg > 1.0);
    }
}

/// (θ, ψ, w_⊥) by the definitions, with QR least squares.
fn reference(lattice: &Lattice, map: &HeightMap) -> (f64, f64, f64) {
    let l = lattice.size();
    let g = lattice.geometry();
    let rho = (l as f64 / 4.0).max(1.0);
    let c = (l as f64 - 1.0) / 2.0;
    let (mut theta, mut psi, mut psi_n, mut d2, mut n) = (0.0, 0.0, 0, 0.0, 0);
    for px in 0..l {
        for py in 0..l {
            if !g.contains_column(l, px, py) {
                continue;
            }
            let mut rows = Vec::new();
            for qx in 0..l {
                for qy in 0..l {
                    let (dx, dy) = (qx as f64 - px as f64, qy as f64 - py as f64);
                    if g.contains_column(l, qx, qy) && dx * dx + dy * dy <= rho * rho + 1e-12 {
                        rows.push(([1.0, dx, dy], map.get(qx, qy)));
                    }
                }
            }
            let [a, b, cc] = qr_least_squares(&rows);
            let slope = (b * b + cc * cc).sqrt();
            theta += slope.atan();
            let d = (map.get(px, py) - a) * (1.0 + slope * slope).powf(-0.5);
            d2 += d * d;
            n += 1;
            let (rx, ry) = (px as f64 - c, py as f64 - c);
            let r = (rx * rx + ry * ry).sqrt();
            if r > 0.0 {
                let e_phi = (-ry / r, rx / r);
                psi += (-(b * e_phi.0 + cc * e_phi.1)).atan();
                psi_n += 1;
            }
        }
    }
    (
        (theta / n as f64).to_degrees(),
        (psi / psi_n as f64).to_degrees(),
        (d2 / n as f64).sqrt(),
    )
}

fn qr_least_squares(rows: &[([f64; 3], f64)]) -> [f64; 3] {
    let m = rows.len();
    let mut q: Vec<Vec<f64>> = (0..3)
        .map(|j| rows.iter().map(|r| r.0[j]).collect())
        .collect();
    let mut r = [[0.0; 3]; 3];
    for j in 0..3 {
        for i in 0..j {
            let dot: f64 = (0..m).map(|k| q[i][k] * q[j][k]).sum();
            r[i][j] = dot;
            for k in 0..m {
                q[j][k] -= dot * q[i][k];
            }
        }
        let norm = (0..m).map(|k| q[j][k] * q[j][k]).sum::<f64>().sqrt();
        r[j][j] = norm;
        for k in 0..m {
            q[j][k] /= norm;
        }
    }
    let qtb: Vec<f64> = (0..3)
        .map(|i| (0..m).map(|k| q[i][k] * rows[k].1).sum())
        .collect();
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        x[i] = (qtb[i] - (i + 1..3).map(|j| r[i][j] * x[j]).sum::<f64>()) / r[i][i];
    }
    x
}

/// Random end forces of real beams (from random end displacements through the element), so
/// that V₂ = −V₁ and T₂ = −T₁ as in every run.
fn beam_forces(i: u64) -> EndForces {
    let k = BeamParams::default().stiffness();
    let u = |j: u64| std::array::from_fn(|c| uniform(100 * i + 10 * j + c as u64) * 2.0 - 1.0);
    end_forces(&k, (i % 3) as usize, &u(0), &u(1))
}

fn event(lambda: f64, a: f64, m: f64) -> BreakEvent {
    BreakEvent {
        step: 1,
        beam: 0,
        x: 0,
        y: 0,
        z: 0,
        axis: 2,
        lambda,
        force: lambda,
        a,
        m,
        iterations: None,
        residual: None,
        recovery: None,
    }
}

/// For every criterion and random beams, the channel shares inferred from the event (λ_c, A, m)
/// and the thresholds are non-negative and add up to 1; for `principal` and `mises` the shear
/// and torsion share equals the one computed from the beam's own |V| and |T| at its failing
/// end, which the event does not carry.
#[test]
fn channel_shares_add_up_and_match_the_end_forces() {
    let criteria: [(CriterionKind, &dyn FailureCriterion); 5] = [
        (CriterionKind::Hhr, &AxialBending),
        (CriterionKind::HhrVector, &AxialBendingVector),
        (CriterionKind::LinearTension, &LinearTension),
        (CriterionKind::Principal, &Principal),
        (CriterionKind::Mises, &Mises),
    ];
    let mut dominant_seen = [false; 3];
    for i in 0..400u64 {
        let f = beam_forces(i);
        let t = Threshold {
            axial: 0.2 + uniform(7 * i + 1) * 2.0,
            bending: 0.2 + uniform(7 * i + 2) * 2.0,
            shear: 0.2 + uniform(7 * i + 3) * 2.0,
            torsion: 0.2 + uniform(7 * i + 4) * 2.0,
        };
        for (kind, c) in criteria {
            let lambda = c.critical_load(&f, &t);
            if !lambda.is_finite() {
                continue;
            }
            let e = event(lambda, f.axial(), c.bending_measure(&f));
            let s = channel_shares(kind, &e, &t);
            let sum = s.axial + s.bending + s.shear_torsion;
            assert!((sum - 1.0).abs() < 1e-12, "{kind:?} {s:?}");
            assert!(s.axial >= 0.0 && s.bending >= 0.0 && s.shear_torsion >= 0.0);
            if kind.uses_shear_torsion() {
                let g = 1.0 / lambda;
                let tau = shear_stress(&f, &t);
                let expected = match kind {
                    CriterionKind::Principal => tau * tau / (g * g),
                    _ => 3.0 * tau * tau / (g * g),
                };
                assert!(
                    (s.shear_torsion - expected).abs() < 1e-9,
                    "{kind:?} {s:?} {expected}"
                );
            } else {
                assert_eq!(s.shear_torsion, 0.0);
            }
            dominant_seen[s.dominant() as usize] = true;
        }
    }
    assert_eq!(dominant_seen, [true; 3], "every channel wins somewhere");
}

/// τ = |V|/t_V + |T|/t_T from the end forces (the same at both ends of a beam).
fn shear_stress(f: &EndForces, t: &Threshold) -> f64 {
    let v = |e: usize| f.0[6 * e + 1].hypot(f.0[6 * e + 2]);
    let q = |e: usize| f.0[6 * e + 3].abs();
    let tau = [0, 1].map(|e| v(e) / t.shear + q(e) / t.torsion);
    assert!((tau[0] - tau[1]).abs() <= 1e-15 * tau[0].max(1.0));
    tau[0]
}

#[test]
fn dominant_channel_prefers_the_first_on_ties() {
    let s = fracture::ChannelShares {
        axial: 0.5,
        bending: 0.5,
        shear_torsion: 0.0,
    };
    assert_eq!(s.dominant(), Channel::Axial);
    let s = fracture::ChannelShares {
        axial: 0.2,
        bending: 0.3,
        shear_torsion: 0.5,
    };
    assert_eq!(s.dominant(), Channel::ShearTorsion);
}

/// A cylinder's summary records its morphology, which equals the one computed again from the
/// run's events, thresholds and heights (what its files hold); the fractions of breaks add up
/// to 1, the hhr criterion never breaks by shear; a cube's summary has none.
#[test]
fn a_cylinder_summary_records_its_morphology() {
    for kind in [CriterionKind::Hhr, CriterionKind::Principal] {
        let lat = body(8, Geometry::Cylinder);
        let t = ThresholdSet::generate(&lat, 2.0, 5).unwrap();
        let s = RunSettings::for_size(8);
        let r = kind.simulation(&t, s).unwrap().run(&mut Silent).unwrap();
        let summary = SampleSummary::new(&t, &r, s.params, s.solver, kind).unwrap();
        let m = summary
            .morphology
            .expect("a cylinder records its morphology");
        let again = crack_morphology(&t, kind, &r.events, r.heights.as_ref().unwrap()).unwrap();
        assert_eq!(m, again);
        let b = m.broken_by;
        assert!(
            (b.axial + b.bending + b.shear_torsion - 1.0).abs() < 1e-12,
            "{b:?}"
        );
        if kind == CriterionKind::Hhr {
            assert_eq!(b.shear_torsion, 0.0);
        }
        let json = serde_json::to_string(&summary).unwrap();
        assert!(
            json.contains("\"morphology\":{\"fit_radius\":2.0,\"inclination_deg\""),
            "{json}"
        );
        let back: SampleSummary = serde_json::from_str(&json).unwrap();
        assert_eq!(back, summary);
    }
    let cube = ThresholdSet::generate(&Lattice::new(5).unwrap(), 2.0, 5).unwrap();
    let s = RunSettings::for_size(5);
    let r = CriterionKind::Hhr
        .simulation(&cube, s)
        .unwrap()
        .run(&mut Silent)
        .unwrap();
    let summary = SampleSummary::new(&cube, &r, s.params, s.solver, CriterionKind::Hhr).unwrap();
    assert!(summary.morphology.is_none());
    assert!(
        !serde_json::to_string(&summary)
            .unwrap()
            .contains("morphology")
    );
}
