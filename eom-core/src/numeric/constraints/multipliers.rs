//! The multipliers λ that balance the generalized forces at a constrained equilibrium.

use nalgebra::{DMatrix, DVector};

use super::{check_jacobian, check_vector, full_rank};
use crate::Error;

/// The least-squares multipliers at a point and what they leave unbalanced.
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumMultipliers {
    /// λ (one per constraint, in the constraints' order): the constraint forces `Φ_qᵀ λ`.
    pub multipliers: DVector<f64>,
    /// `f + Φ_qᵀ λ` (one per coordinate): zero at an equilibrium; the caller judges it against
    /// the size of the terms of f.
    pub residual: DVector<f64>,
}

/// Solves `min_λ ‖f + Φ_qᵀ λ‖₂` by column-pivoted QR of `Φ_qᵀ` (n × m, full column rank), for
/// `forcing` = f(q_e, 0, 0, t) and `jacobian` = Φ_q(q_e).
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for malformed inputs, and
/// [`Error::SingularConfiguration`] when `Φ_q` has rank below m (the multipliers are then not
/// unique).
pub fn equilibrium_multipliers(
    jacobian: &DMatrix<f64>,
    forcing: &DVector<f64>,
    constraints: &[String],
) -> Result<EquilibriumMultipliers, Error> {
    let (m, n) = (constraints.len(), forcing.len());
    check_jacobian(jacobian, m, n)?;
    check_vector("generalized force", forcing, n)?;
    let qr = full_rank(jacobian, constraints)?;
    let multipliers = qr.least_squares(&(-forcing));
    let residual = forcing + jacobian.transpose() * &multipliers;
    Ok(EquilibriumMultipliers {
        multipliers,
        residual,
    })
}
