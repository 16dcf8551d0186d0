//! Periodic sides (docs/model.md "Model variants"): counts, wrap ends and searches that follow the
//! wrap beams, each against a formula written out here independently of the crate.

use lattice::{
    Axis, BreakOutcome, Connectivity, HangingPieces, IntactBeams, Lattice, LatticeError, Sides,
};

/// The upper end of slot `(x, y, z, axis)` on a periodic lattice, by modular arithmetic.
fn wrapped_end(
    l: usize,
    (x, y, z): (usize, usize, usize),
    axis: Axis,
) -> Option<(usize, usize, usize)> {
    match axis {
        Axis::X => Some(((x + 1) % l, y, z)),
        Axis::Y => Some((x, (y + 1) % l, z)),
        Axis::Z => (z + 1 < l).then_some((x, y, z + 1)),
    }
}

#[test]
fn every_x_and_y_slot_holds_a_beam_and_wrap_beams_join_the_far_face() {
    for l in 3..=6 {
        let lat = Lattice::with_sides(l, Sides::Periodic).unwrap();
        assert_eq!(lat.sides(), Sides::Periodic);
        assert_eq!(lat.beam_count(), 2 * l * l * l + l * l * (l - 1), "L = {l}");
        assert_eq!(lat.beams().count(), lat.beam_count(), "L = {l}");
        assert_eq!(IntactBeams::all(&lat).count(), lat.beam_count());
        let mut wraps = 0;
        for b in 0..lat.slot_count() {
            let (x, y, z, axis) = lat.beam_coords(b);
            let end = wrapped_end(l, (x, y, z), axis);
            assert_eq!(lat.beam_exists(b), end.is_some(), "L = {l}, slot {b}");
            let Some((ex, ey, ez)) = end else { continue };
            assert_eq!(lat.beam_ends(b), (lat.node(x, y, z), lat.node(ex, ey, ez)));
            let wrap = [x, y, z][axis.index()] + 1 == l;
            assert_eq!(lat.is_wrap_beam(b), wrap, "L = {l}, slot {b}");
            wraps += usize::from(wrap);
        }
        assert_eq!(
            wraps,
            2 * l * l,
            "L = {l}: one wrap beam per X row and per Y row"
        );
        // the open lattice of the same size has no wrap beam and the paper's count
        let open = Lattice::new(l).unwrap();
        assert_eq!(open.beam_count(), 3 * l * l * (l - 1));
        assert!((0..open.slot_count()).all(|b| !open.is_wrap_beam(b)));
    }
}

#[test]
fn every_node_has_four_lateral_neighbours_and_each_beam_is_seen_from_both_ends() {
    let l = 4;
    let lat = Lattice::with_sides(l, Sides::Periodic).unwrap();
    let mut seen = vec![0; lat.slot_count()];
    for n in 0..lat.node_count() {
        let (x, y, z) = lat.coords(n);
        let mut others: Vec<usize> = lat.incident_beams(n).map(|(_, m)| m).collect();
        let mut expect = vec![
            lat.node((x + 1) % l, y, z),
            lat.node((x + l - 1) % l, y, z),
            lat.node(x, (y + 1) % l, z),
            lat.node(x, (y + l - 1) % l, z),
        ];
        expect.extend((z + 1 < l).then(|| lat.node(x, y, z + 1)));
        expect.extend((z > 0).then(|| lat.node(x, y, z - 1)));
        others.sort_unstable();
        expect.sort_unstable();
        assert_eq!(others, expect, "node {n}");
        for (b, m) in lat.incident_beams(n) {
            let (lo, hi) = lat.beam_ends(b);
            assert!(
                (lo, hi) == (n, m) || (lo, hi) == (m, n),
                "node {n}, beam {b}"
            );
            seen[b] += 1;
        }
    }
    for b in 0..lat.slot_count() {
        assert_eq!(seen[b], if lat.beam_exists(b) { 2 } else { 0 }, "slot {b}");
    }
}

#[test]
fn periodic_sides_need_three_nodes_and_names_parse() {
    assert_eq!(
        Lattice::with_sides(2, Sides::Periodic),
        Err(LatticeError::PeriodicTooSmall(2))
    );
    assert!(Lattice::with_sides(2, Sides::Open).is_ok());
    assert_eq!(Lattice::with_sides(3, Sides::Open), Lattice::new(3));
    assert_eq!("periodic".parse::<Sides>(), Ok(Sides::Periodic));
    assert_eq!("open".parse::<Sides>(), Ok(Sides::Open));
    let e = "wrapped".parse::<Sides>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown sides `wrapped`: valid names are open, periodic"
    );
    assert_eq!(Sides::default(), Sides::Open);
}

/// A node at x = 0 keeps a sixth beam across the wrap: five breaks leave it held there,
/// and it floats only with the sixth.
#[test]
fn a_node_on_the_face_floats_only_once_its_wrap_beam_is_gone() {
    let lat = Lattice::with_sides(4, Sides::Periodic).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let mut conn = Connectivity::new(&lat);
    let n = lat.node(0, 2, 1);
    let wrap = lat.beam(lat.node(3, 2, 1), Axis::X).unwrap();
    let others: Vec<usize> = lat
        .incident_beams(n)
        .map(|(b, _)| b)
        .filter(|&b| b != wrap)
        .collect();
    assert_eq!(others.len(), 5);
    for &b in &others {
        intact.remove(b).unwrap();
        assert_eq!(conn.after_break(&lat, &intact, b), BreakOutcome::Connected);
    }
    // held by the wrap beam alone: it hangs from it
    let mut pieces = HangingPieces::new(&lat);
    let new = pieces.update(&lat, &intact);
    assert_eq!(new.nodes, vec![n]);
    assert_eq!(new.bridges, vec![wrap]);
    intact.remove(wrap).unwrap();
    assert_eq!(
        conn.after_break(&lat, &intact, wrap),
        BreakOutcome::Floating(vec![n])
    );
}
