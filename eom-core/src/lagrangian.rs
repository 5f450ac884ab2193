//! The trait `#[lagrangian]` implements.

use crate::lagrange::SymbolicText;
use crate::{Error, LinearModel};
use nalgebra::DVector;

/// A mechanical model derived from its energies by `#[lagrangian(...)]`.
///
/// The generated code is straight-line arithmetic: no symbolic work happens at run time.
pub trait Lagrangian {
    /// The generalized coordinates, in order.
    const COORDINATES: &'static [&'static str];
    /// The inputs, in order.
    const INPUTS: &'static [&'static str];
    /// The parameters (the struct's fields), in order.
    const PARAMETERS: &'static [&'static str];
    /// The number of degrees of freedom.
    const DOF: usize;

    /// The parameters' values, in the order of [`Lagrangian::PARAMETERS`].
    fn parameter_values(&self) -> Vec<f64>;

    /// The equilibrium `q_e` the model is linearized about.
    fn equilibrium(&self) -> Result<DVector<f64>, Error>;

    /// The linearized model `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` about the equilibrium,
    /// after checking that `f(q_e, 0, 0, 0)` vanishes (relative tolerance
    /// [`EQUILIBRIUM_TOLERANCE`](crate::lagrange::runtime::EQUILIBRIUM_TOLERANCE)); the error
    /// names the coordinate and the residual otherwise.
    fn linearize(&self) -> Result<LinearModel, Error>;

    /// The derived equations and matrices as canonical text.
    fn symbolic() -> SymbolicText;
}
