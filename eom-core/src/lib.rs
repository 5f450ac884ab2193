//! eom-core: the engine behind [`eom`](https://docs.rs/eom).
//!
//! Two halves, kept apart:
//! - the symbolic half, always built (also for the `#[lagrangian]` macro's host build):
//!   [`sym`] (canonical expressions), [`lagrange`] (energies → equations of motion);
//! - the numeric half, behind the default feature `numeric`: the [`LinearModel`] type and the
//!   solvers that work on it.

pub mod error;
pub mod lagrange;
pub mod sym;

#[cfg(feature = "numeric")]
pub mod frf;
#[cfg(feature = "numeric")]
pub mod linear;
#[cfg(feature = "numeric")]
pub mod response;

pub use error::Error;
#[cfg(feature = "numeric")]
pub use frf::{FrequencyResponse, FrfKind, frf_direct, frf_modal, harmonic_response};
#[cfg(feature = "numeric")]
pub use linear::{LinearModel, LinearModelBuilder};
#[cfg(feature = "numeric")]
pub use response::{
    DormandPrince, Hold, Load, ModalSuperposition, Newmark, NewmarkScheme, TimeResponse,
};
