//! Integration tests of the `roughness` crate, one submodule per topic.

#[path = "integration/common.rs"]
mod common;

#[path = "integration/ensemble.rs"]
mod ensemble;
#[path = "integration/fit.rs"]
mod fit;
#[path = "integration/io.rs"]
mod io;
#[path = "integration/known_answers.rs"]
mod known_answers;
#[path = "integration/occupancy.rs"]
mod occupancy;
#[path = "integration/self_affine.rs"]
mod self_affine;
