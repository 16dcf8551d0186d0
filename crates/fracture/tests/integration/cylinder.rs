//! The twisted cylinder (docs/model.md "Torsion of a cylinder") in the breaking loop: CG against
//! the direct solver for every criterion, its thresholds and their file, the summary and the
//! widths over the chords.

use fracture::{
    CriterionKind, Ending, FractureError, RunResult, RunSettings, SampleSummary, Silent,
    SolverSettings, ThresholdSet, crack_roughness, mean_crack_height,
};
use lattice::{Geometry, Lattice, Sides};
use roughness::HeightMap;

use super::common::assert_same_sequence;

fn cylinder(l: usize, d: f64, seed: u64) -> ThresholdSet {
    let lat = Lattice::with_geometry(l, Sides::Open, Geometry::Cylinder).unwrap();
    ThresholdSet::generate(&lat, d, seed).unwrap()
}

fn run_with(t: &ThresholdSet, kind: CriterionKind, solver: SolverSettings) -> RunResult {
    let settings = RunSettings {
        solver,
        ..RunSettings::for_size(t.lattice().size())
    };
    kind.simulation(t, settings)
        .unwrap()
        .run(&mut Silent)
        .unwrap()
}

/// The default solver (AMG-preconditioned CG with the decision check) breaks the same beams
/// in the same order as the direct solver on the cylinder, for every criterion, with λ_c and
/// the torque to 1e-6; every break is a beam of the cylinder, and the torque is positive.
#[test]
fn cylinder_iterative_equals_direct_for_every_criterion() {
    for (i, kind) in CriterionKind::ALL.into_iter().enumerate() {
        // odd L only for the criteria that see torsion (the others are refused there)
        let (l, d, seed) = ([6, 8, 6, 7, 7][i], [2.0, -4.0][i % 2], 30 + i as u64);
        let t = cylinder(l, d, seed);
        let direct = run_with(&t, kind, SolverSettings::Direct);
        let iterative = run_with(&t, kind, SolverSettings::for_size(l));
        assert_eq!(direct.ending, Ending::Split);
        assert_same_sequence(&direct, &iterative, 1e-6, &format!("{kind}, L = {l}"));
        for e in &direct.events {
            assert!(t.lattice().beam_exists(e.beam), "{kind}: beam {}", e.beam);
            assert!(e.force > 0.0 && e.lambda > 0.0, "{kind}: {e:?}");
        }
    }
}

/// The cylinder's beams draw the thresholds of their slots (those the cube's beams there
/// have); the slots of the beams it lacks are empty, in the set and in the file, which
/// records the geometry and reads back to the same set. The cube's file does not name it.
#[test]
fn thresholds_follow_the_slots_and_the_file_records_the_cylinder() {
    let (l, d, seed) = (7, 2.0, 5);
    let cyl = cylinder(l, d, seed);
    let cube = ThresholdSet::generate(&Lattice::new(l).unwrap(), d, seed).unwrap();
    let mut absent = 0;
    for b in 0..cyl.lattice().slot_count() {
        if cyl.lattice().beam_exists(b) {
            assert_eq!(cyl.get(b), cube.get(b), "slot {b}");
        } else {
            assert!(cyl.get(b).is_none(), "slot {b}");
            absent += usize::from(cube.get(b).is_some());
        }
    }
    assert!(absent > 0);
    let text = cyl.to_json();
    assert!(
        text.contains("\"geometry\":\"cylinder\""),
        "{}",
        &text[..200]
    );
    let back = ThresholdSet::from_json(&text).unwrap();
    assert_eq!(back, cyl);
    assert_eq!(back.lattice().geometry(), Geometry::Cylinder);
    assert!(!cube.to_json().contains("geometry"));
    // a cylinder file with a threshold in a slot the cylinder lacks is refused
    let mut file = cyl.to_file();
    let outside = (0..file.t_a.len())
        .find(|&b| cube.get(b).is_some() && cyl.get(b).is_none())
        .unwrap();
    file.t_a[outside] = Some(0.5);
    file.t_m[outside] = Some(0.5);
    if let (Some(v), Some(t)) = (&mut file.t_v, &mut file.t_t) {
        v[outside] = Some(0.5);
        t[outside] = Some(0.5);
    }
    assert!(matches!(
        ThresholdSet::from_file(&file),
        Err(FractureError::BadThresholds(_))
    ));
}

/// The summary names the cylinder; its widths and crack plane do not see the columns outside
/// the rod (whose heights are its bottom nodes, no measurement): setting those heights to
/// anything leaves them unchanged, while changing a column inside changes the widths.
#[test]
fn summary_names_the_cylinder_and_its_widths_ignore_the_outside() {
    let t = cylinder(8, 2.0, 11);
    let lat = *t.lattice();
    let kind = CriterionKind::Principal;
    let result = run_with(&t, kind, SolverSettings::for_size(8));
    let map = result.heights.clone().unwrap();
    let l = lat.size();
    let inside = |x: usize, y: usize| lat.geometry().contains_column(l, x, y);
    for x in 0..l {
        for y in 0..l {
            if !inside(x, y) {
                assert_eq!(map.get(x, y), 0.0, "({x}, {y})");
            }
        }
    }
    let summary = SampleSummary::new(
        &t,
        &result,
        RunSettings::for_size(8).params,
        SolverSettings::for_size(8),
        kind,
    )
    .unwrap();
    let text = serde_json::to_string(&summary).unwrap();
    assert!(text.contains("\"geometry\":\"cylinder\""));
    let r = crack_roughness(&lat, &map);
    assert_eq!((summary.w_x, summary.w_y, summary.w), (r.w_x, r.w_y, r.w));
    let moved = HeightMap::from_fn(l, l, |x, y| {
        if inside(x, y) {
            map.get(x, y)
        } else {
            3.0 + (x * y) as f64
        }
    })
    .unwrap();
    assert_eq!(crack_roughness(&lat, &moved), r);
    assert_eq!(
        mean_crack_height(&lat, &moved),
        mean_crack_height(&lat, &map)
    );
    let cube = Lattice::new(l).unwrap();
    assert_ne!(crack_roughness(&cube, &moved), crack_roughness(&cube, &map));
    let bumped = HeightMap::from_fn(l, l, |x, y| {
        map.get(x, y) + if (x, y) == (l / 2, l / 2) { 1.5 } else { 0.0 }
    })
    .unwrap();
    assert_ne!(crack_roughness(&lat, &bumped), r);
    let back: SampleSummary = serde_json::from_str(&text).unwrap();
    assert_eq!(back.geometry, Geometry::Cylinder);
}

/// The edge notch is a variant of the cube: on a cylinder it is refused, not half applied.
#[test]
fn a_notch_on_the_cylinder_is_refused() {
    let t = cylinder(6, 2.0, 1);
    let settings = RunSettings {
        notch: 2,
        ..RunSettings::for_size(6)
    };
    assert!(matches!(
        CriterionKind::Hhr.simulation(&t, settings),
        Err(FractureError::BadNotch(_))
    ));
}

/// On an odd L the axis column carries torque by torsion alone, which the criteria that read
/// only A and M cannot break: they are refused there, with the reason; principal and mises run.
#[test]
fn odd_cylinders_need_a_criterion_that_sees_torsion() {
    let t = cylinder(5, 2.0, 4);
    for kind in CriterionKind::ALL {
        let made = kind.simulation(&t, RunSettings::for_size(5));
        if kind.uses_shear_torsion() {
            assert!(made.is_ok(), "{kind:?}");
        } else {
            let e = made.err().unwrap().to_string();
            assert!(
                e.contains("odd L = 5") && e.contains("does not see torsion"),
                "{e}"
            );
        }
    }
}
