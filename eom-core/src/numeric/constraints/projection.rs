//! Bringing a state back onto the constraint manifold: `φ(q) = 0` and `Φ_q(q) q̇ = 0`.

use nalgebra::{DMatrix, DVector};

use super::{check_jacobian, check_square, check_vector, full_rank};
use crate::Error;
use crate::numeric::linalg::Cholesky;

/// The Gauss–Newton iterations [`project_position`] makes at most.
pub const PROJECTION_MAX_ITERATIONS: usize = 50;

/// The smallest correction in the metric W (M, or the identity):
/// `Δ = −W⁻¹ Φᵀ (Φ W⁻¹ Φᵀ)⁻¹ r`, which minimizes `½ Δᵀ W Δ` subject to `Φ Δ = −r`.
fn correction(
    metric: Option<&Cholesky>,
    jacobian: &DMatrix<f64>,
    residual: &DVector<f64>,
    constraints: &[String],
) -> Result<DVector<f64>, Error> {
    let m = jacobian.nrows();
    full_rank(jacobian, constraints)?;
    let mut w_inv_jt = jacobian.transpose();
    if let Some(w) = metric {
        w.solve_in_place(&mut w_inv_jt);
    }
    let gram = jacobian * &w_inv_jt;
    let singular = || Error::SingularConfiguration {
        constraints: Vec::new(),
        rank: jacobian.nrows(),
    };
    let factor = Cholesky::factor(&gram).map_err(|_| singular())?;
    let mut y = DMatrix::from_column_slice(m, 1, (-residual).as_slice());
    factor.solve_in_place(&mut y);
    let delta = w_inv_jt * y.column(0);
    if delta.iter().all(|v| v.is_finite()) {
        Ok(delta)
    } else {
        Err(singular())
    }
}

fn metric_factor(mass: Option<&DMatrix<f64>>, n: usize) -> Result<Option<Cholesky>, Error> {
    let Some(mass) = mass else {
        return Ok(None);
    };
    check_square("mass", mass, n)?;
    Cholesky::factor(mass)
        .map(Some)
        .map_err(|p| Error::NotPositiveDefinite {
            matrix: "mass",
            coordinate: format!("#{}", p.index),
            pivot: p.pivot,
        })
}

/// Moves `q` onto `φ(q) = 0` by Gauss–Newton steps of the smallest correction in the metric
/// `mass` (M(q₀), or the identity when `None`): `q ← q − W⁻¹ Φᵀ (Φ W⁻¹ Φᵀ)⁻¹ φ(q)`, until
/// `max_k |φ_k| ≤ tolerance`. `constraints(q)` returns `(φ(q), Φ_q(q))`; `names` names the
/// constraints for errors.
///
/// # Errors
/// [`Error::NoConvergence`] after [`PROJECTION_MAX_ITERATIONS`] steps (the guess is too far
/// from the manifold, or there is no point on it nearby), [`Error::SingularConfiguration`]
/// when `Φ_q` loses rank on the way, [`Error::NotPositiveDefinite`] for a metric that is not,
/// and the errors of `constraints` itself.
pub fn project_position(
    q: &DVector<f64>,
    mass: Option<&DMatrix<f64>>,
    tolerance: f64,
    names: &[String],
    mut constraints: impl FnMut(&DVector<f64>) -> Result<(DVector<f64>, DMatrix<f64>), Error>,
) -> Result<DVector<f64>, Error> {
    let n = q.len();
    let m = names.len();
    check_vector("coordinates", q, n)?;
    let metric = metric_factor(mass, n)?;
    let mut q = q.clone();
    let mut residual = f64::INFINITY;
    for _ in 0..=PROJECTION_MAX_ITERATIONS {
        let (phi, jacobian) = constraints(&q)?;
        check_vector("constraint values", &phi, m)?;
        check_jacobian(&jacobian, m, n)?;
        residual = phi.amax();
        if residual <= tolerance {
            return Ok(q);
        }
        q += correction(metric.as_ref(), &jacobian, &phi, names)?;
    }
    Err(Error::NoConvergence {
        method: "constraint projection",
        iterations: PROJECTION_MAX_ITERATIONS,
        residual,
    })
}

/// Removes the velocity component that violates `Φ_q q̇ = 0`, by the smallest change in the
/// metric `mass` (the kinetic-energy norm for M; Euclidean for `None`):
/// `q̇ ← q̇ − W⁻¹ Φᵀ (Φ W⁻¹ Φᵀ)⁻¹ Φ q̇`. The constraints being linear in q̇, one step is exact.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for malformed inputs,
/// [`Error::SingularConfiguration`] when `Φ_q` has rank below m, and
/// [`Error::NotPositiveDefinite`] for a metric that is not.
pub fn project_velocity(
    velocity: &DVector<f64>,
    jacobian: &DMatrix<f64>,
    mass: Option<&DMatrix<f64>>,
    names: &[String],
) -> Result<DVector<f64>, Error> {
    let n = velocity.len();
    check_vector("velocities", velocity, n)?;
    check_jacobian(jacobian, names.len(), n)?;
    let metric = metric_factor(mass, n)?;
    let drift = jacobian * velocity;
    Ok(velocity + correction(metric.as_ref(), jacobian, &drift, names)?)
}
