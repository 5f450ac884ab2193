//! Accelerations and constraint forces of a constrained system, from the augmented equations.

use nalgebra::{DMatrix, DVector};

use super::{check_jacobian, check_square, check_vector, full_rank};
use crate::Error;
use crate::numeric::linalg::Lu;

/// `q̈` and the multipliers λ at a state.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedAccelerations {
    /// `q̈`, one per coordinate.
    pub accelerations: DVector<f64>,
    /// λ, one per constraint (the constraint forces on the coordinates are `Φ_qᵀ λ`).
    pub multipliers: DVector<f64>,
}

/// Solves the augmented system
///
/// `[M −Φ_qᵀ; Φ_q 0] [q̈; λ] = [f; −γ]`, with `γ_k = q̇ᵀ (∂²φ_k/∂q²) q̇`,
///
/// i.e. `M q̈ = f + Φ_qᵀ λ` and the second time derivative of the constraints,
/// `Φ_q q̈ + γ = 0`. `mass` is M(q) (n × n), `forcing` f(q, q̇, u, t), `jacobian` Φ_q(q)
/// (m × n), `curvature` γ (m); `constraints` names them for errors. The matrix is factored by LU with partial pivoting, which
/// needs neither M nor the matrix to be definite.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for malformed inputs;
/// [`Error::SingularConfiguration`] when `Φ_q` has rank below m here (naming the constraints
/// that depend on the others), or when the augmented matrix is singular although `Φ_q` is not
/// (M singular on the constraints' tangent space: no constraint named, `rank` = m).
pub fn constrained_accelerations(
    mass: &DMatrix<f64>,
    forcing: &DVector<f64>,
    jacobian: &DMatrix<f64>,
    curvature: &DVector<f64>,
    constraints: &[String],
) -> Result<ConstrainedAccelerations, Error> {
    let n = forcing.len();
    let m = constraints.len();
    check_square("mass", mass, n)?;
    check_vector("generalized force", forcing, n)?;
    check_jacobian(jacobian, m, n)?;
    check_vector("constraint curvature", curvature, m)?;
    full_rank(jacobian, constraints)?;
    let size = n + m;
    let mut a = DMatrix::zeros(size, size);
    a.view_mut((0, 0), (n, n)).copy_from(mass);
    for k in 0..m {
        for j in 0..n {
            a[(n + k, j)] = jacobian[(k, j)];
            a[(j, n + k)] = -jacobian[(k, j)];
        }
    }
    let mut b = DVector::zeros(size);
    b.rows_mut(0, n).copy_from(forcing);
    for k in 0..m {
        b[n + k] = -curvature[k];
    }
    let x = Lu::factor(&a).solve_vector(&b);
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::SingularConfiguration {
            constraints: Vec::new(),
            rank: m,
        });
    }
    Ok(ConstrainedAccelerations {
        accelerations: x.rows(0, n).into_owned(),
        multipliers: x.rows(n, m).into_owned(),
    })
}
