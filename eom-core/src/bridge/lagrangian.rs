//! The trait `#[lagrangian]` implements.

use crate::Error;
use crate::bridge::OperatingPoint;
use crate::numeric::LinearModel;
use crate::symbolic::SymbolicText;
use nalgebra::{DMatrix, DVector};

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

    /// The equilibrium `q_e` the model is linearized about: the declared expressions, or for
    /// `equilibrium(solve(...))` Newton's method with a line search from the guess.
    fn equilibrium(&self) -> Result<DVector<f64>, Error>;

    /// The linearized model `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` about the equilibrium,
    /// after checking that `f(q_e, 0, 0, 0)` vanishes (relative tolerance
    /// [`EQUILIBRIUM_TOLERANCE`](crate::bridge::EQUILIBRIUM_TOLERANCE)); the error
    /// names the coordinate and the residual otherwise.
    fn linearize(&self) -> Result<LinearModel, Error>;

    /// The model linearized at any operating point `(q, q̇ = 0, u)`, with the residual
    /// generalized force `f(q, 0, u, 0)` there (no equilibrium check).
    fn linearize_at(&self, q: &[f64], u: &[f64]) -> Result<OperatingPoint, Error>;

    /// The mass matrix `M(q) = ∂²T/∂q̇∂q̇` at a configuration.
    fn mass_matrix_at(&self, q: &[f64]) -> Result<DMatrix<f64>, Error>;

    /// `f(q, q̇, u, t) = Q − ∂V/∂q − ∂D/∂q̇ + ∂T/∂q − (∂²T/∂q̇∂q) q̇`, the right-hand side of
    /// `M(q) q̈ = f`.
    fn forcing_at(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<DVector<f64>, Error>;

    /// The generalized forces Q(q, q̇, u, t) of every `force` and `generalized_force`.
    fn generalized_forces(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error>;

    /// The accelerations q̈ solving `M(q) q̈ = f(q, q̇, u, t)` numerically (Cholesky, falling back
    /// to LU; never a symbolic inverse). A singular M(q) is an error naming the coordinate.
    fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error>;

    /// The energy `T + V` at `(q, q̇)` with the inputs at zero.
    fn energy(&self, q: &[f64], dq: &[f64]) -> Result<f64, Error>;

    /// The derived equations and matrices as canonical text.
    fn symbolic() -> SymbolicText;
}
