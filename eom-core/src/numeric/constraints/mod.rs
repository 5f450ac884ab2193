//! Holonomic constraints `φ(q) = 0`, numerically: which coordinates stay independent, the
//! reduced linear model, the multipliers at an equilibrium, the accelerations of the augmented
//! system, and the projection of a state back onto the constraint manifold.
//!
//! The sign convention throughout: the constraint forces enter as `M q̈ = f + Φ_qᵀ λ` with
//! `Φ_q = ∂φ/∂q` (m × n, one row per constraint). Everything here works on numbers — the
//! symbolic side supplies φ, Φ_q and the Hessians `∂²φ_k/∂q²` at a point — and never forms an
//! inverse or a null space symbolically.
//!
//! | step | entry point | equation |
//! |---|---|---|
//! | independent coordinates | [`constraint_basis`] | `Φ_q N = 0`, N's independent rows = I |
//! | multipliers at equilibrium | [`equilibrium_multipliers`] | `min ‖f + Φ_qᵀ λ‖` |
//! | reduced linear model | [`reduce_linear_model`] | `M_r = Nᵀ M N`, `K_r = Nᵀ (K − Σ λ_k ∂²φ_k/∂q²) N`, … |
//! | accelerations | [`constrained_accelerations`] | `[M −Φ_qᵀ; Φ_q 0] [q̈; λ] = [f; −γ]` |
//! | projection | [`project_position`], [`project_velocity`] | `φ(q) = 0`, `Φ_q q̇ = 0` |

mod augmented;
mod basis;
mod multipliers;
mod projection;
mod reduction;

pub use augmented::{ConstrainedAccelerations, constrained_accelerations};
pub use basis::{CONSTRAINT_RANK_TOLERANCE, ConstraintBasis, constraint_basis};
pub use multipliers::{EquilibriumMultipliers, equilibrium_multipliers};
pub use projection::{PROJECTION_MAX_ITERATIONS, project_position, project_velocity};
pub use reduction::reduce_linear_model;

use nalgebra::{DMatrix, DVector};

use crate::Error;
use crate::numeric::linalg::PivotedQr;

/// The column-pivoted QR of `Φ_qᵀ`, after checking that `Φ_q` has full row rank m (see
/// [`CONSTRAINT_RANK_TOLERANCE`]); otherwise [`Error::SingularConfiguration`] naming the
/// constraints past the rank in the pivot order (those that depend on the others here).
fn full_rank(jacobian: &DMatrix<f64>, constraints: &[String]) -> Result<PivotedQr, Error> {
    let qr = PivotedQr::factor(&jacobian.transpose());
    let rank = qr.rank(CONSTRAINT_RANK_TOLERANCE);
    if rank < jacobian.nrows() {
        let mut dependent = qr.order()[rank..].to_vec();
        dependent.sort_unstable();
        return Err(Error::SingularConfiguration {
            constraints: dependent.iter().map(|&k| constraints[k].clone()).collect(),
            rank,
        });
    }
    Ok(qr)
}

/// Checks that `a` is n × n with finite entries.
fn check_square(name: &'static str, a: &DMatrix<f64>, n: usize) -> Result<(), Error> {
    if a.shape() != (n, n) {
        return Err(Error::DimensionMismatch {
            matrix: name,
            expected: (n, n),
            found: a.shape(),
        });
    }
    check_finite_matrix(name, a)
}

/// Checks that the Jacobian `Φ_q` is m × n with finite entries.
fn check_jacobian(jacobian: &DMatrix<f64>, m: usize, n: usize) -> Result<(), Error> {
    if jacobian.shape() != (m, n) {
        return Err(Error::DimensionMismatch {
            matrix: "constraint Jacobian",
            expected: (m, n),
            found: jacobian.shape(),
        });
    }
    check_finite_matrix("constraint Jacobian", jacobian)
}

fn check_finite_matrix(name: &'static str, a: &DMatrix<f64>) -> Result<(), Error> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let value = a[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    matrix: name,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn check_vector(name: &'static str, v: &DVector<f64>, n: usize) -> Result<(), Error> {
    if v.len() != n {
        return Err(Error::DimensionMismatch {
            matrix: name,
            expected: (n, 1),
            found: (v.len(), 1),
        });
    }
    for (i, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(Error::NonFinite {
                matrix: name,
                row: i,
                col: 0,
                value,
            });
        }
    }
    Ok(())
}
