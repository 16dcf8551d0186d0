//! Campaigns of beamfrac samples: many fracture samples over disorders `D` and sizes `L`,
//! described by a TOML file, stored one file per sample, resumable, shardable over processes
//! and hosts, and bit-reproducible.
//!
//! # Which tool for which job
//! | job | use |
//! |---|---|
//! | parse and check a campaign | [`Campaign::parse`] (TOML text), [`Campaign::load`] (a file) |
//! | the samples and their seeds | [`Campaign::samples`], [`sample_seed`] |
//! | which samples a process runs | [`Selection`] (a [`Shard`] and a range of sizes) |
//! | whether two results are comparable | [`Compat`], [`Campaign::hash`] |
//! | the fit window of a disorder (sizes) | [`SizeWindow`] |
//! | the results directory | [`store`]: layout, sample records, manifest, atomic writes, what is finished |
//! | saved states of samples in progress | [`store::state`] |
//! | no two processes on one sample | [`store::claim`] |
//! | run samples | [`run::Runner`], reporting to a [`run::Progress`] of the caller |
//! | progress line, status table | [`Tally`], [`status::status`] (text) |
//! | Slurm job-array scripts | [`slurm::scripts`] (text; the caller writes the files) |
//!
//! # Files and terminal
//! Only [`store`] and its submodules read and write files (the runner writes through them),
//! and [`clock`] reads the thread's CPU time from procfs; every other item takes and returns
//! plain data. Nothing here prints: the runner reports through the [`run::Progress`] trait,
//! and texts such as the status table are returned as strings.
//!
//! # Invariants
//! - **Seeds depend on `(base_seed, D, L, index)` only** ([`sample_seed`]), so a campaign can
//!   grow (more samples, sizes, disorders) and keep every result it has.
//! - **The hash covers the physics only** ([`Compat::hash`]): results of different hashes
//!   are never mixed in one directory, and options at their defaults leave the hash as it was.
//! - **Old files stay readable**: fields added to the records are optional.
//!
//! # Reference
//! The measurement a campaign makes is the paper's (B. Skjetne, T. Helle & A. Hansen,
//! *Frontiers in Physics* 2:68 (2014), Sec. 3 and Figs. 3–5): many samples of each disorder
//! and size, W averaged per size, and ζ the slope of ln W against ln L over a window of sizes
//! that leaves the smallest out (the paper's fits start at L = 10, or 16 for D = 1). The
//! project's rules for seeds, the hash, the fit window written before the data and the
//! results layout are in `docs/model.md`, "Campaigns and seeds".
//!
//! # Example
//! ```
//! let text = r#"
//! name = "demo"
//! disorders = [2.0, -4.0]
//! sizes = [4, 6]
//! samples = 2
//! base_seed = 1
//! fit = { min_l = 4, max_l = 6 }
//! "#;
//! let demo = campaign::Campaign::parse(text, String::new())?;
//! let samples = demo.samples();
//! assert_eq!(samples.len(), 2 * 2 * 2); // disorders × sizes × samples
//! for s in &samples {
//!     assert_eq!(s.seed, campaign::sample_seed(1, s.d, s.l, s.index));
//! }
//! // shard 1 of 3 owns positions 1, 4, 7 of the list
//! let shard = campaign::Shard { index: 1, count: 3 }.select(&samples);
//! assert_eq!(shard, vec![samples[1], samples[4], samples[7]]);
//! // a hash of the physics: other sizes or more samples keep it
//! let grown = campaign::Campaign::parse(&text.replace("samples = 2", "samples = 9"), String::new())?;
//! assert_eq!(grown.hash(), demo.hash());
//! # Ok::<(), campaign::CampaignError>(())
//! ```

#![warn(missing_docs)]

pub mod clock;
mod error;
mod fields;
pub mod run;
pub mod slurm;
pub mod spec;
pub mod status;
pub mod store;
mod tally;

pub use error::{CampaignError, Result};
pub use fields::is_zero;
pub use spec::{Campaign, Compat, SampleId, Selection, Shard, SizeWindow, sample_seed};
pub use tally::{Tally, duration, nearest_scaled};
