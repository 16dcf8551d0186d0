//! Smoothed-aggregation algebraic multigrid on 3D Timoshenko beam lattices.

#[path = "amg_lattice.rs"]
mod lattice;

#[path = "amg_basic.rs"]
mod basic;
#[path = "amg_determinism.rs"]
mod determinism;
#[path = "amg_errors.rs"]
mod errors;
#[path = "amg_fine.rs"]
mod fine;
#[path = "amg_f32.rs"]
mod fine_f32;
#[path = "amg_iterations.rs"]
mod iterations;
#[path = "amg_update.rs"]
mod update;
