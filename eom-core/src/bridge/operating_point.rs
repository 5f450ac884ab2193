//! The model linearized at an operating point that need not be an equilibrium.

use super::assemble::{Entry, Values, linear_model};
use crate::Error;
use crate::numeric::LinearModel;
use nalgebra::DVector;

/// The model linearized at an operating point `(q, q̇ = 0, u)` — not necessarily an
/// equilibrium — with the generalized force left there; from
/// [`Lagrangian::linearize_at`](crate::bridge::Lagrangian::linearize_at) or
/// [`NonlinearRuntime::linearize_at`](crate::bridge::NonlinearRuntime::linearize_at).
///
/// ```
/// # include!("doc_model.rs");
/// # fn main() -> Result<(), eom_core::Error> {
/// use eom_core::bridge::Lagrangian;
/// let point = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.linearize_at(&[0.25], &[2.0])?;
/// assert_eq!(point.configuration.as_slice(), [0.25]);
/// assert_eq!(point.inputs.as_slice(), [2.0]);
/// // f = u − k x = 2 − 8 · 0.25 = 0: this point is an equilibrium for u = 2.
/// assert_eq!(point.residual[0], 0.0);
/// assert_eq!(point.model.stiffness()[(0, 0)], 8.0);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The configuration q.
    pub configuration: DVector<f64>,
    /// The inputs u.
    pub inputs: DVector<f64>,
    /// `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu + r` about the point.
    pub model: LinearModel,
    /// The residual generalized force `r = f(q, 0, u, 0)` (zero at an equilibrium).
    pub residual: DVector<f64>,
    /// The size of the terms making up each residual.
    pub residual_scale: DVector<f64>,
}

/// The operating point `(q, 0, u)` from the values of its compiled linearization, laid out as
/// residuals (n), scales (n), then one value per entry of `entries` (see
/// `bridge::assemble`).
///
/// # Errors
/// Matrices that fail [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build).
pub fn assemble_operating_point(
    entries: &[Entry],
    values: &[f64],
    coordinates: &[&str],
    inputs: &[&str],
    q: &[f64],
    u: &[f64],
) -> Result<OperatingPoint, Error> {
    let values = Values::split(values, coordinates.len());
    Ok(OperatingPoint {
        configuration: DVector::from_column_slice(q),
        inputs: DVector::from_column_slice(u),
        model: linear_model(entries, values.entries, coordinates, inputs)?,
        residual: DVector::from_column_slice(values.residual),
        residual_scale: DVector::from_column_slice(values.residual_scale),
    })
}
