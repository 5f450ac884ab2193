//! eom-core: the engine behind [`eom`](https://docs.rs/eom).
//!
//! Two halves, kept apart:
//! - the symbolic half, always built (also for the `#[lagrangian]` macro's host build):
//!   [`sym`] (canonical expressions), [`lagrange`] (energies → equations of motion);
//! - the numeric half, behind the default feature `numeric`: the [`LinearModel`] type and the
//!   solvers that work on it.

pub mod error;
pub mod lagrange;
pub mod lower;
pub mod sym;

#[cfg(feature = "numeric")]
mod backend;
#[cfg(feature = "numeric")]
pub mod complex_modes;
#[cfg(feature = "numeric")]
pub mod damping;
#[cfg(feature = "numeric")]
pub mod frf;
#[cfg(feature = "numeric")]
pub mod lagrangian;
#[cfg(feature = "numeric")]
pub mod linear;
#[cfg(feature = "numeric")]
pub mod modal;
#[cfg(feature = "numeric")]
pub mod nonlinear;
#[cfg(feature = "numeric")]
pub mod response;
#[cfg(feature = "numeric")]
pub mod rigid_body;
#[cfg(feature = "numeric")]
pub mod simulate;
#[cfg(feature = "numeric")]
pub mod state_space;
#[cfg(feature = "numeric")]
mod tridiagonal_eigen;

/// Items the generated code calls; not part of the public API.
#[cfg(feature = "numeric")]
#[doc(hidden)]
pub mod __private {
    pub use crate::lagrange::runtime::{check_equilibrium, check_parameters};
    pub use crate::nonlinear::{
        all_finite, assemble_operating_point, check_time, check_vector, newton_equilibrium,
        solve_mass, solve_mass_array,
    };
}

#[cfg(feature = "numeric")]
pub use complex_modes::ComplexModes;
#[cfg(feature = "numeric")]
pub use damping::{ModalDamping, RayleighDamping};
pub use error::Error;
#[cfg(feature = "numeric")]
pub use frf::{
    FrequencyResponse, FrfKind, frf_complex_modes, frf_direct, frf_modal, harmonic_response,
};
#[cfg(feature = "numeric")]
pub use lagrange::runtime::RuntimeModel;
#[cfg(feature = "numeric")]
pub use lagrangian::Lagrangian;
#[cfg(feature = "numeric")]
pub use linear::{LinearModel, LinearModelBuilder};
#[cfg(feature = "numeric")]
pub use modal::Modes;
#[cfg(feature = "numeric")]
pub use nonlinear::OperatingPoint;
#[cfg(feature = "numeric")]
pub use response::{
    DormandPrince, Hold, Load, ModalSuperposition, Newmark, NewmarkScheme, TimeResponse,
};
#[cfg(feature = "numeric")]
pub use rigid_body::RigidBodyReduction;
#[cfg(feature = "numeric")]
pub use simulate::{Simulation, simulate};
#[cfg(feature = "numeric")]
pub use state_space::{Output, StateSpace};
