//! What the crates' integration tests share, so that each reader's tests say only what that
//! reader must do. A dev-dependency of the library crates and the CLI, never a dependency of
//! their code.
//!
//! - [`damage`]: the damage the readers' property tests deal a valid file (cut short, a bit
//!   flipped, a value of the wrong type), with one fixed proptest set-up.
//! - [`full_disk`]: a filesystem that fills up (a small tmpfs, or a file size limit where
//!   mounting is not allowed), for the tests that a full disk loses no result.
//!
//! ```
//! use test_support::damage::{cut_at, flip_bit};
//!
//! let mut bytes = b"{\"L\": 8}".to_vec();
//! assert_eq!(cut_at(bytes.len(), 1.0), bytes.len() - 1); // never the whole file
//! flip_bit(&mut bytes, 0.0, 1);
//! assert_eq!(bytes[0], b'{' ^ 2);
//! ```

#![warn(missing_docs)]

pub mod damage;
pub mod full_disk;
