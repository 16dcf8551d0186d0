//! Integration tests of the `solver` crate: CG against the direct reference, masking,
//! warm starts, error reporting and bit-for-bit determinism across thread counts.

mod integration {
    mod common;

    mod amg;
    mod cg_vs_direct;
    mod determinism;
    mod direct;
    mod errors;
    mod masked;
    mod preconditioners;
    mod solve_spd;
    mod warm_start;
}
