//! Bad input to the AMG hierarchy gives errors, never panics or wrong results.

use nalgebra_sparse::{CooMatrix, CsrMatrix};
use solver::{Amg, AmgSettings, NOT_AGGREGATED, Preconditioner, SolverError, rigid_body_modes_3d};

use super::lattice::{B, Lattice};

/// Lattice, matrix, mask, aggregates and rigid-body modes.
type Setup = (Lattice, CsrMatrix<f64>, Vec<bool>, Vec<u32>, Vec<Vec<f64>>);

fn setup() -> Setup {
    let lat = Lattice::new(7);
    let a = lat.assemble();
    let free = lat.mask();
    let agg = lat.aggregates();
    let modes = rigid_body_modes_3d(&lat.coordinates());
    (lat, a, free, agg, modes)
}

fn build(
    a: &CsrMatrix<f64>,
    free: &[bool],
    block: usize,
    agg: &[u32],
    modes: &[Vec<f64>],
) -> Result<Amg, SolverError> {
    Amg::new(a, free, block, agg, modes, AmgSettings::default())
}

#[test]
fn wrong_lengths_and_ids_are_rejected() {
    let (_, a, free, agg, modes) = setup();
    let n = a.nrows();
    assert!(build(&a, &free, B, &agg, &modes).is_ok());
    assert_eq!(
        build(&a, &free[1..], B, &agg, &modes).unwrap_err(),
        SolverError::DimensionMismatch {
            expected: n,
            found: n - 1
        }
    );
    assert_eq!(
        build(&a, &free, B, &agg[1..], &modes).unwrap_err(),
        SolverError::DimensionMismatch {
            expected: n / B,
            found: n / B - 1
        }
    );
    let mut bad = agg.clone();
    bad[5] = (n / B) as u32;
    assert_eq!(
        build(&a, &free, B, &bad, &modes).unwrap_err(),
        SolverError::AggregateOutOfRange {
            block: 5,
            aggregate: (n / B) as u32,
            limit: n / B
        }
    );
    let mut unaggregated = agg.clone();
    unaggregated[..49].fill(NOT_AGGREGATED); // the clamped bottom plane
    assert!(build(&a, &free, B, &unaggregated, &modes).is_ok());
    assert!(matches!(
        build(&a, &free, B, &agg, &[]).unwrap_err(),
        SolverError::InvalidNearNullSpace { .. }
    ));
    let mut short = modes.clone();
    short[2].pop();
    assert!(matches!(
        build(&a, &free, B, &agg, &short).unwrap_err(),
        SolverError::DimensionMismatch { .. }
    ));
    let mut nan = modes.clone();
    nan[4][10] = f64::NAN;
    assert!(matches!(
        build(&a, &free, B, &agg, &nan).unwrap_err(),
        SolverError::InvalidNearNullSpace { .. }
    ));
    assert_eq!(
        build(&a, &free, 0, &agg, &modes).unwrap_err(),
        SolverError::InvalidBlockSize { dim: n, block: 0 }
    );
    assert_eq!(
        build(&a, &free, 5, &agg, &modes).unwrap_err(),
        SolverError::InvalidBlockSize { dim: n, block: 5 }
    );
    let rect = CsrMatrix::<f64>::zeros(6, 12);
    assert!(matches!(
        build(&rect, &[true; 6], B, &[0], &[vec![1.0; 6]]).unwrap_err(),
        SolverError::DimensionMismatch { .. }
    ));
    let mut inf = a.clone();
    inf.values_mut()[3] = f64::INFINITY;
    assert_eq!(
        build(&inf, &free, B, &agg, &modes).unwrap_err(),
        SolverError::NonFinite { iterations: 0 }
    );
}

#[test]
fn invalid_settings_are_rejected() {
    let (_, a, free, agg, modes) = setup();
    let bad = [
        AmgSettings {
            max_levels: 0,
            ..AmgSettings::default()
        },
        AmgSettings {
            smoother_degree: 0,
            ..AmgSettings::default()
        },
        AmgSettings {
            chebyshev_ratio: 1.0,
            ..AmgSettings::default()
        },
        AmgSettings {
            eigen_safety: f64::NAN,
            ..AmgSettings::default()
        },
        AmgSettings {
            prolongator_damping: 2.5,
            ..AmgSettings::default()
        },
        AmgSettings {
            drop_tolerance: 0.0,
            ..AmgSettings::default()
        },
    ];
    for settings in bad {
        assert!(matches!(
            Amg::new(&a, &free, B, &agg, &modes, settings).unwrap_err(),
            SolverError::InvalidSettings { .. }
        ));
    }
}

#[test]
fn bad_updates_are_rejected() {
    let (lat, a, free, agg, modes) = setup();
    let mut amg = build(&a, &free, B, &agg, &modes).expect("build");
    let nblocks = lat.nodes();
    assert_eq!(
        amg.update_rows(&a, &free, &[nblocks]).unwrap_err(),
        SolverError::DimensionMismatch {
            expected: nblocks,
            found: nblocks + 1
        }
    );
    assert!(matches!(
        amg.update_rows(&a, &free[1..], &[0]).unwrap_err(),
        SolverError::DimensionMismatch { .. }
    ));
    // A matrix without the explicit zeros of the fixed pattern.
    let mut lat2 = lat.clone();
    lat2.intact[0] = false;
    let a2 = lat2.assemble();
    let mut coo2 = CooMatrix::new(a.nrows(), a.ncols());
    for (i, j, v) in a2.triplet_iter() {
        if *v != 0.0 {
            coo2.push(i, j, *v);
        }
    }
    let pruned = CsrMatrix::from(&coo2);
    let (lo, hi, _) = lat2.beams[0];
    assert!(matches!(
        amg.update_rows(&pruned, &free, &[lo, hi]).unwrap_err(),
        SolverError::InvalidPattern { .. }
    ));
    // Refreshing from a bare operator is not possible.
    assert!(matches!(
        amg.refresh(&a).unwrap_err(),
        SolverError::InvalidSettings { .. }
    ));
    // A correct update still works after the rejected ones (they changed nothing).
    amg.update_rows(&a2, &lat2.mask(), &[lo, hi])
        .expect("valid update");
}

#[test]
fn singular_systems_are_reported() {
    // Nothing constrained: the rigid-body modes make the operator singular.
    let (_, a, _, agg, modes) = setup();
    let all_free = vec![true; a.nrows()];
    let err = build(&a, &all_free, B, &agg, &modes).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::NotPositiveDefinite { .. } | SolverError::BlockNotPositiveDefinite { .. }
        ),
        "{err:?}"
    );
    // An indefinite block.
    let mut neg = a.clone();
    for (i, j, v) in neg.triplet_iter_mut() {
        if i == j && i == 6 * 100 {
            *v = -1.0;
        }
    }
    let (_, _, free, _, _) = setup();
    assert!(matches!(
        build(&neg, &free, B, &agg, &modes).unwrap_err(),
        SolverError::BlockNotPositiveDefinite { block: 100, .. }
    ));
}

#[test]
fn empty_system_is_harmless() {
    let a = CsrMatrix::<f64>::zeros(0, 0);
    let mut amg = Amg::new(&a, &[], B, &[], &[vec![]], AmgSettings::default()).expect("empty");
    let mut z: [f64; 0] = [];
    amg.apply(&[], &mut z);
    amg.update_rows(&a, &[], &[]).expect("empty update");
    assert_eq!(amg.num_levels(), 1);
}

#[test]
fn failed_rebuild_leaves_the_identity_until_a_rebuild_succeeds() {
    // A rebuild frees the old hierarchy first (one hierarchy in memory, not two); when the
    // new build fails the preconditioner is the identity and refuses updates.
    let (_, a, free, agg, modes) = setup();
    let mut amg = build(&a, &free, B, &agg, &modes).expect("valid build");
    let all_free = vec![true; a.nrows()];
    assert!(matches!(
        amg.rebuild_from_stored(&a, &all_free).unwrap_err(),
        SolverError::NotPositiveDefinite { .. } | SolverError::BlockNotPositiveDefinite { .. }
    ));
    let r: Vec<f64> = (0..a.nrows()).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut z = vec![0.0; a.nrows()];
    amg.apply(&r, &mut z);
    assert_eq!(z, r, "identity after a failed rebuild");
    assert!(matches!(
        amg.update_rows(&a, &free, &[3]).unwrap_err(),
        SolverError::NoHierarchy
    ));
    assert!(matches!(
        amg.recompute_operators(&a, &free).unwrap_err(),
        SolverError::NoHierarchy
    ));
    // Bad input to a rebuild is caught before anything is freed.
    let fresh = build(&a, &free, B, &agg, &modes).expect("valid build");
    let mut kept = fresh.clone();
    assert!(kept.rebuild_from_stored(&a, &free[1..]).is_err());
    let (mut z1, mut z2) = (vec![0.0; a.nrows()], vec![0.0; a.nrows()]);
    kept.apply(&r, &mut z1);
    fresh.apply(&r, &mut z2);
    assert_eq!(z1, z2, "a rejected rebuild keeps the hierarchy");
    // A successful rebuild restores the preconditioner exactly.
    amg.rebuild_from_stored(&a, &free).expect("rebuild");
    amg.apply(&r, &mut z1);
    assert_eq!(z1, z2);
}
