//! Workspace-level tests of beamfrac live in `tests/integration.rs`: insta snapshots of small
//! crack surfaces and rounded summaries, one per disorder type, so that any change of physics
//! or numbering shows as a reviewable diff. This library is empty.
