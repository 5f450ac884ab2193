//! The numeric part: [`LinearModel`] and everything that solves it — undamped modes
//! ([`Modes`]), the rigid-body reduction ([`RigidBodyReduction`]), damping ([`ModalDamping`],
//! [`RayleighDamping`], [`LinearModel::with_damping`]), state space and complex modes
//! ([`StateSpace`], [`ComplexModes`]), time response ([`ModalSuperposition`] with [`Load`]s on the
//! inputs, [`simulate_exact`], [`DormandPrince`], [`Newmark`]) and frequency response
//! ([`frf_direct`], [`frf_modal`], [`frf_complex_modes`], one signature) — with its
//! linear-algebra layer (faer inside, nalgebra at the API; every factorization goes through it).
//! Fed matrices; never depends on the symbolic part.
//!
//! ```
//! use eom_core::numeric::{FrfKind, LinearModel, Load, ModalSuperposition, frf_direct};
//! use nalgebra::dmatrix;
//! // Two unit masses, springs 2 (to ground) and 1 (between), a force on mass 2.
//! let model = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![3.0, -1.0; -1.0, 1.0])
//!     .input_matrix(dmatrix![0.0; 1.0])
//!     .inputs(["F"])
//!     .build()?
//!     .with_modal_damping(&nalgebra::dvector![0.02, 0.02])?;
//! let modes = model.modes()?;
//! println!("{modes}");
//! let step = ModalSuperposition::new(&model)?.response(&[0.0; 2], &[0.0; 2], &[Load::step([1.0])], &[5.0])?;
//! let frf = frf_direct(&model, &modes.natural_frequencies().as_slice(), FrfKind::Receptance)?;
//! assert_eq!((step.len(), frf.frequencies.len()), (1, 2));
//! # Ok::<(), eom_core::Error>(())
//! ```
//!
//! Each concept is one private file; its items are re-exported here, so each has one path.

mod brent;
mod campbell;
mod complex_modes;
mod constraints;
mod continuation;
mod damping;
mod display;
mod frf;
mod linalg;
mod linear;
mod modal;
mod nearest_modes;
mod response;
mod rigid_body;
mod state_space;
mod stored_matrix;
mod sweep;
mod tracking;
mod with_entries;
mod with_matrix;

pub use campbell::{
    Campbell, CampbellBranch, CampbellBuilder, CriticalSpeed, REFINEMENT_MAC, STABILITY_TOLERANCE,
    StabilityThreshold, WHIRL_TOLERANCE, Whirl, campbell,
};
pub use complex_modes::{CLUSTER_TOLERANCE, CONDITION_LIMIT, ComplexModes};
pub use constraints::{
    CONSTRAINT_RANK_TOLERANCE, ConstrainedAccelerations, ConstraintBasis, EquilibriumMultipliers,
    PROJECTION_MAX_ITERATIONS, constrained_accelerations, constraint_basis,
    equilibrium_multipliers, project_position, project_velocity, reduce_linear_model,
};
pub use damping::{ModalDamping, PROPORTIONAL_DAMPING_TOLERANCE, RayleighDamping};
pub use frf::{
    Extremum, FRF_CONDITION_LIMIT, FRF_REDUCTION_MIN_FREQUENCIES, FRF_REDUCTION_TOLERANCE,
    FrequencyResponse, FrfKind, FrfRoute, dynamic_stiffness, frf_complex_modes, frf_direct,
    frf_modal, harmonic_response,
};
pub use linear::{LinearModel, LinearModelBuilder, SYMMETRY_TOLERANCE};
pub use modal::{
    Modes, REPEATED_FREQUENCY_TOLERANCE, RIGID_BODY_TOLERANCE, SIGN_TOLERANCE, flexibility,
};
pub use nearest_modes::{NearestModes, PARTIAL_TOLERANCE};
pub use response::{
    Direction, Discretization, DormandPrince, ErrorNorm, Event, EventHit, Hold, Load, LoadShape,
    LoadTarget, ModalContributions, ModalStepper, ModalSuperposition, Newmark, NewmarkScheme,
    OdeSolution, OdeStats, PROPORTIONAL_TOLERANCE, TimeResponse, discretize, expm,
    simulate_dormand_prince, simulate_exact, state_space,
};
pub use rigid_body::RigidBodyReduction;
pub use state_space::{Output, StateSpace};
pub use sweep::{
    ComplexModeSweep, Eigensolver, MAX_WARM_START_RUN, ModeSet, ModeSweep,
    REAL_EIGENVALUE_TOLERANCE, Sweep, sweep_complex_modes, sweep_modes,
};
pub use tracking::{REPEATED_EIGENVALUE_TOLERANCE, Tracking, mac, mac_matrix};
