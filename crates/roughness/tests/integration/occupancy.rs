//! Overhang removal through `HeightMap::from_occupancy`.

use roughness::{HeightMap, Roughness, RoughnessError};

#[test]
fn solid_block_gives_its_top_surface() {
    let map = HeightMap::from_occupancy(4, 3, 10, |_, _, z| z <= 3).unwrap();
    assert_eq!((map.lx(), map.ly()), (4, 3));
    assert!(map.values().iter().all(|&h| h == 3.0));
    let full = HeightMap::from_occupancy(2, 2, 5, |_, _, _| true).unwrap();
    assert!(full.values().iter().all(|&h| h == 4.0));
    let bottom = HeightMap::from_occupancy(2, 2, 5, |_, _, z| z == 0).unwrap();
    assert!(bottom.values().iter().all(|&h| h == 0.0));
}

/// A terrace of height 2 with a mushroom: at x = 2..4 the lower part has
/// material at z = 0..=2 and again at z = 5..=6 above an empty gap
/// (an overhang seen from the side). The top-most occupied site wins.
#[test]
fn overhang_gives_the_top_most_height() {
    let (lx, ly, lz) = (8, 3, 10);
    let occupied = |x: usize, _y: usize, z: usize| {
        let base = z <= 2;
        let cap = (2..4).contains(&x) && (5..=6).contains(&z);
        base || cap
    };
    let map = HeightMap::from_occupancy(lx, ly, lz, occupied).unwrap();
    for x in 0..lx {
        for y in 0..ly {
            let expected = if (2..4).contains(&x) { 6.0 } else { 2.0 };
            assert_eq!(map.get(x, y), expected, "column ({x}, {y})");
        }
    }
    // The widths are those of the single-valued top surface.
    let explicit =
        HeightMap::from_fn(lx, ly, |x, _| if (2..4).contains(&x) { 6.0 } else { 2.0 }).unwrap();
    assert_eq!(Roughness::of(&map), Roughness::of(&explicit));
    assert!(Roughness::of(&map).w_x > 0.0);
}

#[test]
fn floating_island_above_a_column_counts_as_its_top() {
    // Column (1, 1) has its solid part at z ≤ 1 and one isolated site at z = 7.
    let map =
        HeightMap::from_occupancy(3, 3, 8, |x, y, z| z <= 1 || (x, y, z) == (1, 1, 7)).unwrap();
    assert_eq!(map.get(1, 1), 7.0);
    assert_eq!(map.get(0, 1), 1.0);
    assert_eq!(map.get(1, 2), 1.0);
}

#[test]
fn heights_follow_each_column() {
    // Random-looking but deterministic column tops, with junk far below.
    let top = |x: usize, y: usize| (3 * x + 5 * y) % 7;
    let map = HeightMap::from_occupancy(6, 4, 7, |x, y, z| z == top(x, y) || z == 0).unwrap();
    for x in 0..6 {
        for y in 0..4 {
            assert_eq!(map.get(x, y), top(x, y) as f64);
        }
    }
}

#[test]
fn empty_column_is_an_error() {
    let err = HeightMap::from_occupancy(3, 4, 5, |x, y, z| (x, y) != (2, 1) && z < 2).unwrap_err();
    assert_eq!(err, RoughnessError::EmptyColumn { x: 2, y: 1 });
    assert!(err.to_string().contains("x = 2, y = 1"), "{err}");
}

#[test]
fn empty_grid_is_an_error() {
    for (lx, ly, lz) in [(0, 2, 2), (2, 0, 2), (2, 2, 0)] {
        assert_eq!(
            HeightMap::from_occupancy(lx, ly, lz, |_, _, _| true),
            Err(RoughnessError::EmptyGrid { lx, ly, lz })
        );
    }
}
