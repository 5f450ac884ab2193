//! eom-core: the engine behind [`eom`](https://docs.rs/eom), in three parts with arrows one way
//! only:
//!
//! - [`symbolic`] — the expression engine and the model pipeline: the attribute text becomes one
//!   model tree, is lowered into expressions, derived with Lagrange's equations and emitted as
//!   Rust. Never depends on nalgebra or on the other parts; always built (the `#[lagrangian]`
//!   macro's host build needs only this part).
//! - [`numeric`] — `LinearModel` and everything that solves it (modes, damping, state space,
//!   complex modes, time and frequency response) with its linear-algebra layer. Fed matrices;
//!   never depends on the symbolic part.
//! - [`bridge`] — what joins them at run time: the `Lagrangian` trait the generated code
//!   implements, `RuntimeModel`, operating points, nonlinear evaluation, simulation, and the
//!   support module the generated code calls.
//!
//! The numeric part and the bridge sit behind the default feature `numeric`. [`Error`] and
//! [`MatrixKind`] are shared vocabulary, importing none of the parts. `tests/architecture.rs`
//! reads the sources and fails on an import across a forbidden edge.

mod error;
mod matrices;
pub mod symbolic;

#[cfg(feature = "numeric")]
pub mod bridge;
#[cfg(feature = "numeric")]
pub mod numeric;

pub use error::Error;
pub use matrices::{Matrices, MatrixKind};
