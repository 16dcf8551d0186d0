//! Integration tests of the `scaling` crate, one submodule per topic.

#[path = "integration/common.rs"]
mod common;

#[path = "integration/morphology.rs"]
mod morphology;
#[path = "integration/report.rs"]
mod report;
#[path = "integration/seeds.rs"]
mod seeds;
#[path = "integration/variants.rs"]
mod variants;
