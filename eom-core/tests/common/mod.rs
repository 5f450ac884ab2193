//! Helpers shared by eom-core's integration tests: the one set of comparisons
//! ([`close.rs`](close)) and the rotor models of the sweep tests ([`rotors.rs`](rotors)). The
//! facade's tests include the same `close.rs` from `tests/common/mod.rs`.
#![allow(dead_code, unused_imports)]

mod close;
pub mod rotors;

pub use close::*;
