//! The model's x ↔ y mirror symmetry. Mirroring every threshold across the plane x = y (the
//! beam along X from node (x, y, z) takes the thresholds of the beam along Y from (y, x, z),
//! Z beams stay along Z) must break the mirrored beams in the same order with the same λ_c,
//! and give the transposed crack surface, so W_x and W_y trade places. A hidden preference of
//! one side direction anywhere (boundary conditions, element orientation, assembly, the
//! criteria's bending and shear measures, the notch-free height extraction) breaks this.

use fracture::{CriterionKind, RunResult, RunSettings, Silent, SolverSettings, ThresholdSet};
use lattice::{Axis, Lattice, Sides};

use super::common::thresholds;

/// The slot of beam `b`'s mirror image across x = y.
fn mirror_beam(lat: &Lattice, b: usize) -> usize {
    let (x, y, z, axis) = lat.beam_coords(b);
    let axis = match axis {
        Axis::X => Axis::Y,
        Axis::Y => Axis::X,
        Axis::Z => Axis::Z,
    };
    lat.beam(lat.node(y, x, z), axis)
        .expect("the mirror of a beam is a beam")
}

fn mirrored(t: &ThresholdSet) -> ThresholdSet {
    let lat = *t.lattice();
    let file = t.to_file();
    let mut m = file.clone();
    for b in (0..lat.slot_count()).filter(|&b| lat.beam_exists(b)) {
        let to = mirror_beam(&lat, b);
        m.t_a[to] = file.t_a[b];
        m.t_m[to] = file.t_m[b];
        if let (Some(v), Some(fv)) = (&mut m.t_v, &file.t_v) {
            v[to] = fv[b];
        }
        if let (Some(tt), Some(ft)) = (&mut m.t_t, &file.t_t) {
            tt[to] = ft[b];
        }
    }
    ThresholdSet::from_file(&m).unwrap()
}

fn run(t: &ThresholdSet, criterion: CriterionKind, sides: Sides) -> RunResult {
    let settings = RunSettings {
        solver: SolverSettings::Direct,
        sides,
        ..RunSettings::for_size(t.lattice().size())
    };
    criterion
        .simulation(t, settings)
        .unwrap()
        .run(&mut Silent)
        .unwrap()
}

fn assert_mirror_images(a: &RunResult, b: &RunResult, lat: &Lattice, what: &str) {
    assert_eq!(a.events.len(), b.events.len(), "{what}: number of breaks");
    for (ea, eb) in a.events.iter().zip(&b.events) {
        assert_eq!(
            mirror_beam(lat, ea.beam),
            eb.beam,
            "{what}: break {}",
            ea.step
        );
        let rel = (ea.lambda - eb.lambda).abs() / ea.lambda;
        assert!(
            rel < 1e-9,
            "{what}: λ at break {}: {} vs {}",
            ea.step,
            ea.lambda,
            eb.lambda
        );
    }
    let (ha, hb) = (a.heights.as_ref().unwrap(), b.heights.as_ref().unwrap());
    let l = lat.size();
    for x in 0..l {
        for y in 0..l {
            assert_eq!(ha.get(x, y), hb.get(y, x), "{what}: h({x}, {y})");
        }
    }
    let (ra, rb) = (a.roughness.unwrap(), b.roughness.unwrap());
    assert!(
        (ra.w_x - rb.w_y).abs() <= 1e-12 * ra.w_x.max(1.0),
        "{what}: W_x against W_y"
    );
    assert!(
        (ra.w_y - rb.w_x).abs() <= 1e-12 * ra.w_y.max(1.0),
        "{what}: W_y against W_x"
    );
    // the test means something only if the surface is not symmetric itself
    assert!(
        (ra.w_x - ra.w_y).abs() > 1e-6,
        "{what}: a symmetric crack tests nothing"
    );
}

#[test]
fn mirrored_thresholds_break_the_mirrored_beams() {
    for (l, d, seed) in [(5, 2.0, 3), (6, -4.0, 1), (6, 4.0, 2)] {
        let t = thresholds(l, d, seed);
        let (a, b) = (
            run(&t, CriterionKind::Hhr, Sides::Open),
            run(&mirrored(&t), CriterionKind::Hhr, Sides::Open),
        );
        assert_mirror_images(&a, &b, t.lattice(), &format!("L = {l}, D = {d}"));
    }
}

#[test]
fn mirror_symmetry_holds_for_every_criterion_and_periodic_sides() {
    let t = thresholds(5, 1.0, 4);
    for k in CriterionKind::ALL {
        let (a, b) = (run(&t, k, Sides::Open), run(&mirrored(&t), k, Sides::Open));
        assert_mirror_images(&a, &b, t.lattice(), k.name());
    }
    let periodic =
        ThresholdSet::generate(&Lattice::with_sides(5, Sides::Periodic).unwrap(), 2.0, 5).unwrap();
    let (a, b) = (
        run(&periodic, CriterionKind::Hhr, Sides::Periodic),
        run(&mirrored(&periodic), CriterionKind::Hhr, Sides::Periodic),
    );
    assert_mirror_images(&a, &b, periodic.lattice(), "periodic sides");
}
