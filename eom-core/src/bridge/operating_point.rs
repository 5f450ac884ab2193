//! The model linearized at an operating point that need not be an equilibrium.

use super::assemble::{Entry, Values, linear_model};
use crate::Error;
use crate::numeric::LinearModel;
use nalgebra::DVector;

/// The model linearized at an operating point `(q, q̇ = 0, u)` — not necessarily an
/// equilibrium — with the generalized force left there.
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
/// [`assemble`](super::assemble)).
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
