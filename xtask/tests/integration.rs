//! End-to-end tests of `cargo xtask campaign` (signals included), `report`, `slurm` (its
//! array script run by bash, too), `variants` and `bench`'s argument checks: they run the
//! built binary on tiny campaigns in temporary directories; and the repository's documents
//! (their links resolve).

mod integration {
    mod bench;
    mod campaign;
    pub mod common;
    mod docs;
    mod report;
    mod signals;
    mod slurm;
    mod torsion;
    mod variants;
}
