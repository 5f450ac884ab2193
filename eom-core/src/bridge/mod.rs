//! The bridge: what joins the symbolic and the numeric parts at run time — the [`Lagrangian`]
//! trait the generated code implements, the runtime entry point [`RuntimeModel`], operating
//! points ([`OperatingPoint`]), the nonlinear evaluation and [`simulate`], and the support
//! module the generated code calls.

mod assemble;
mod checks;
mod equilibrium;
mod lagrangian;
mod mass_solve;
mod operating_point;
mod runtime;
mod simulate;
mod worker;

pub use checks::EQUILIBRIUM_TOLERANCE;
pub use equilibrium::{NEWTON_MAX_ITERATIONS, NEWTON_TOLERANCE};
pub use lagrangian::Lagrangian;
pub use mass_solve::SINGULAR_PIVOT;
pub use operating_point::OperatingPoint;
pub use runtime::{NonlinearRuntime, RuntimeModel};
pub use simulate::{Simulation, simulate};

/// Items the generated code calls; not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use super::assemble::linearize_at_equilibrium;
    pub use super::checks::{
        all_finite, check_equilibrium, check_parameters, check_time, check_vector,
    };
    pub use super::equilibrium::newton_equilibrium;
    pub use super::mass_solve::{solve_mass, solve_mass_array};
    pub use super::operating_point::assemble_operating_point;
    pub use super::runtime::derive_general;
}
