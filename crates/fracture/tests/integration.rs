//! Integration tests of the fracture crate.

mod integration {
    pub mod common;
    mod criterion;
    mod disorder;
    mod breaking_loop;
}
