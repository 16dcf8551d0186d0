//! End-to-end tests of `cargo xtask campaign`, `report` and `slurm`: they run the built
//! binary on tiny campaigns in temporary directories.

mod integration {
    mod campaign;
    pub mod common;
    mod report;
    mod slurm;
    mod variants;
}
