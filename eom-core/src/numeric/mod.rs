//! The numeric part: [`LinearModel`] and everything that solves it — undamped modes
//! ([`Modes`]), the rigid-body reduction ([`RigidBodyReduction`]), damping ([`ModalDamping`],
//! [`RayleighDamping`]), state space and complex modes ([`StateSpace`], [`ComplexModes`]), time
//! response ([`ModalSuperposition`], [`simulate_exact`], [`DormandPrince`], [`Newmark`]) and
//! frequency response ([`frf_direct`], [`frf_modal`]) — with its linear-algebra layer (faer
//! inside, nalgebra at the API). Fed matrices; never depends on the symbolic part.
//!
//! Each concept is one private file; its items are re-exported here, so each has one path.

mod brent;
mod campbell;
mod complex_modes;
mod damping;
mod frf;
mod linalg;
mod linear;
mod modal;
mod nearest_modes;
mod response;
mod rigid_body;
mod state_space;
mod sweep;
mod tracking;
mod with_matrix;

pub use campbell::{
    Campbell, CampbellBranch, CampbellBuilder, CriticalSpeed, STABILITY_TOLERANCE,
    StabilityThreshold, WHIRL_TOLERANCE, Whirl, campbell,
};
pub use complex_modes::{CLUSTER_TOLERANCE, CONDITION_LIMIT, ComplexModes};
pub use damping::{ModalDamping, PROPORTIONAL_DAMPING_TOLERANCE, RayleighDamping};
pub use frf::{
    Extremum, FrequencyResponse, FrfKind, dynamic_stiffness, frf_complex_modes, frf_direct,
    frf_modal, harmonic_response,
};
pub use linear::{LinearModel, LinearModelBuilder, SYMMETRY_TOLERANCE};
pub use modal::{Modes, REPEATED_FREQUENCY_TOLERANCE, RIGID_BODY_TOLERANCE, SIGN_TOLERANCE};
pub use nearest_modes::{NearestModes, PARTIAL_TOLERANCE};
pub use response::{
    Direction, Discretization, DormandPrince, ErrorNorm, Event, EventHit, Hold, Load, LoadShape,
    ModalContributions, ModalStepper, ModalSuperposition, Newmark, NewmarkScheme, OdeSolution,
    OdeStats, PROPORTIONAL_TOLERANCE, TimeResponse, discretize, expm, simulate_dormand_prince,
    simulate_exact, state_space,
};
pub use rigid_body::RigidBodyReduction;
pub use state_space::{Output, StateSpace};
pub use sweep::{
    ComplexModeSweep, Eigensolver, MAX_WARM_START_RUN, ModeSet, ModeSweep,
    REAL_EIGENVALUE_TOLERANCE, Sweep, sweep_complex_modes, sweep_modes,
};
pub use tracking::{REPEATED_EIGENVALUE_TOLERANCE, Tracking, mac, mac_matrix};
