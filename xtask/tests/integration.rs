//! End-to-end tests of `cargo xtask campaign`, `report`, `slurm`, `variants` and `bench`'s
//! argument checks: they run the built binary on tiny campaigns in temporary directories.

mod integration {
    mod bench;
    mod campaign;
    pub mod common;
    mod report;
    mod slurm;
    mod variants;
}
