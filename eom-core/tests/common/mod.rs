//! Helpers shared by eom-core's integration tests: the one set of comparisons
//! ([`close.rs`](close)) the rotor models of the sweep tests ([`rotors.rs`](rotors)) and the shifted potentials with a
//! double-double reference of the evaluation fuzz tests ([`shifted.rs`](shifted)). The
//! facade's tests include the same `close.rs` from `tests/common/mod.rs`.
#![allow(dead_code, unused_imports)]

mod close;
pub mod rotors;
pub mod shifted;

pub use close::*;
