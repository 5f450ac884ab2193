//! Time response of linear models and time integration of any right-hand side.
//!
//! - [`dopri`]: adaptive Dormand–Prince 5(4) with dense output and events, for any
//!   `ẏ = f(t, y)` ([`DormandPrince`]) and for a [`LinearModel`](crate::LinearModel)
//!   ([`simulate_dormand_prince`]);
//! - [`expm`](mod@expm): the matrix exponential `e^{A}` (scaling and squaring, Padé 13);
//! - [`exact`]: exact discretization `x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}` of the state space
//!   with zero- or first-order-hold inputs, dense or in modal coordinates;
//! - [`modal`]: closed-form modal superposition for undamped and proportionally damped models;
//! - [`newmark`]: Newmark average acceleration and HHT-α;
//! - [`types`]: [`TimeResponse`], serializable and writable as CSV.

pub(crate) mod dopri;
pub(crate) mod exact;
pub(crate) mod expm;
pub(crate) mod linear_ode;
pub(crate) mod modal;
pub(crate) mod newmark;
pub(crate) mod types;

pub use dopri::{Direction, DormandPrince, ErrorNorm, Event, EventHit, OdeSolution, OdeStats};
pub use exact::{Discretization, Hold, ModalStepper, discretize, simulate_exact, state_space};
pub use expm::expm;
pub use linear_ode::simulate_dormand_prince;
pub use modal::{Load, LoadShape, LoadTarget, ModalSuperposition, PROPORTIONAL_TOLERANCE};
pub use newmark::{Newmark, NewmarkScheme};
pub use types::{ModalContributions, TimeResponse};
