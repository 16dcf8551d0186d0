//! Integration tests of the lattice crate: indexing per SPEC and connectivity against a
//! brute-force search.

use lattice::{Axis, BreakOutcome, Connectivity, IntactBeams, Lattice, floating_nodes, lower_part};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn indexing_follows_spec() {
    let lat = Lattice::new(4).unwrap();
    assert_eq!(lat.node(1, 2, 3), 1 + 4 * (2 + 4 * 3));
    assert_eq!(lat.coords(lat.node(3, 0, 2)), (3, 0, 2));
    assert_eq!(lat.slot_count(), 3 * 64);
    assert_eq!(lat.beam_count(), 3 * 16 * 3);
    assert_eq!(lat.beams().count(), lat.beam_count());
    assert_eq!(lat.dof(5, 4), 34);
    // beam b = 3n + axis, lower end n
    let n = lat.node(1, 1, 1);
    assert_eq!(lat.beam(n, Axis::Y), Some(3 * n + 1));
    assert_eq!(lat.beam_coords(3 * n + 2), (1, 1, 1, Axis::Z));
    assert_eq!(lat.beam_ends(3 * n), (n, lat.node(2, 1, 1)));
    // slots leaving the cube hold no beam
    assert_eq!(lat.beam(lat.node(3, 0, 0), Axis::X), None);
    assert!(!lat.beam_exists(3 * lat.node(0, 3, 0) + 1));
    assert!(!lat.beam_exists(3 * lat.node(0, 0, 3) + 2));
    assert!(Lattice::new(1).is_err());
}

#[test]
fn incident_beams_are_the_six_neighbours() {
    let lat = Lattice::new(3).unwrap();
    let centre = lat.node(1, 1, 1);
    let mut others: Vec<_> = lat.incident_beams(centre).map(|(_, m)| m).collect();
    others.sort();
    let mut expect = vec![
        lat.node(0, 1, 1),
        lat.node(2, 1, 1),
        lat.node(1, 0, 1),
        lat.node(1, 2, 1),
        lat.node(1, 1, 0),
        lat.node(1, 1, 2),
    ];
    expect.sort();
    assert_eq!(others, expect);
    for (b, m) in lat.incident_beams(centre) {
        let (lo, hi) = lat.beam_ends(b);
        assert!((lo, hi) == (centre, m) || (lo, hi) == (m, centre));
    }
    assert_eq!(lat.incident_beams(lat.node(0, 0, 0)).count(), 3);
}

#[test]
fn intact_beams_removal_errors() {
    let lat = Lattice::new(3).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let b = lat.beam(0, Axis::X).unwrap();
    intact.remove(b).unwrap();
    assert_eq!(intact.count(), lat.beam_count() - 1);
    assert!(intact.remove(b).is_err());
    assert!(intact.remove(3 * lat.node(2, 0, 0)).is_err());
    assert!(intact.remove(10_000).is_err());
}

#[test]
fn isolated_node_floats() {
    let lat = Lattice::new(3).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let mut conn = Connectivity::new(&lat);
    let centre = lat.node(1, 1, 1);
    let beams: Vec<_> = lat.incident_beams(centre).map(|(b, _)| b).collect();
    for (i, &b) in beams.iter().enumerate() {
        intact.remove(b).unwrap();
        let out = conn.after_break(&lat, &intact, b);
        if i + 1 < beams.len() {
            assert_eq!(out, BreakOutcome::Connected);
        } else {
            assert_eq!(out, BreakOutcome::Floating(vec![centre]));
        }
    }
    assert!(conn.is_floating(centre));
    assert_eq!(conn.floating_count(), 1);
}

#[test]
fn cutting_a_layer_splits() {
    let lat = Lattice::new(4).unwrap();
    let mut intact = IntactBeams::all(&lat);
    let mut conn = Connectivity::new(&lat);
    let layer: Vec<_> = lat
        .plane(1)
        .map(|n| lat.beam(n, Axis::Z).unwrap())
        .collect();
    for (i, &b) in layer.iter().enumerate() {
        intact.remove(b).unwrap();
        let out = conn.after_break(&lat, &intact, b);
        assert_eq!(
            out == BreakOutcome::Split,
            i + 1 == layer.len(),
            "break {i}: {out:?}"
        );
    }
    let lower = lower_part(&lat, &intact);
    for n in 0..lat.node_count() {
        assert_eq!(lower[n], lat.coords(n).2 <= 1);
    }
}

/// Brute force: components over all intact beams, each plane merged into one vertex.
fn brute_classes(lat: &Lattice, intact: &IntactBeams) -> (Vec<bool>, bool) {
    let n = lat.node_count();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let join = |p: &mut Vec<usize>, a: usize, b: usize| {
        let (ra, rb) = (find(p, a), find(p, b));
        p[ra] = rb;
    };
    let l = lat.size();
    for n in lat.plane(0).chain(lat.plane(l - 1)) {
        let first = if lat.coords(n).2 == 0 {
            0
        } else {
            lat.node(0, 0, l - 1)
        };
        join(&mut parent, n, first);
    }
    for b in intact.iter() {
        let (lo, hi) = lat.beam_ends(b);
        join(&mut parent, lo, hi);
    }
    let bottom = find(&mut parent, 0);
    let top = find(&mut parent, lat.node(0, 0, l - 1));
    let floating = (0..n)
        .map(|v| {
            let r = find(&mut parent, v);
            r != bottom && r != top
        })
        .collect();
    (floating, bottom != top)
}

#[test]
fn incremental_connectivity_matches_brute_force() {
    for seed in 0..12u64 {
        let l = 3 + (seed as usize % 3);
        let lat = Lattice::new(l).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut intact = IntactBeams::all(&lat);
        let mut conn = Connectivity::new(&lat);
        let mut order: Vec<_> = lat
            .beams()
            .filter(|&b| !lat.in_fixed_plane_beam(b))
            .collect();
        // Fisher-Yates
        for i in (1..order.len()).rev() {
            let j = rng.random_range(0..=i);
            order.swap(i, j);
        }
        for &b in &order {
            let (lo, hi) = lat.beam_ends(b);
            if conn.is_floating(lo) || conn.is_floating(hi) {
                continue; // unloaded beams are never broken
            }
            intact.remove(b).unwrap();
            let out = conn.after_break(&lat, &intact, b);
            let (floating, split) = brute_classes(&lat, &intact);
            if split {
                assert_eq!(out, BreakOutcome::Split, "seed {seed}");
                break;
            }
            assert_eq!(
                conn.floating(),
                &floating[..],
                "seed {seed}, beam {b}: {out:?}"
            );
            assert_eq!(floating_nodes(&lat, &intact), floating, "full search");
        }
    }
}
