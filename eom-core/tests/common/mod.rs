//! Helpers shared by eom-core's integration tests: the one set of comparisons
//! ([`close.rs`](close)). The facade's tests include the same file from `tests/common/mod.rs`.
#![allow(dead_code)]

mod close;

pub use close::*;
