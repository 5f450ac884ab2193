//! Helpers shared by the facade's integration tests. The comparisons are eom-core's test set,
//! included from its one source file so that both test trees use the same definitions.
#![allow(dead_code)]

#[path = "../../eom-core/tests/common/close.rs"]
mod close;

pub use close::*;

#[path = "../../eom-core/tests/common/shifted.rs"]
pub mod shifted;
