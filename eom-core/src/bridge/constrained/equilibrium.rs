//! Newton's method for the equilibrium of a constrained model, q and λ together.

use super::{CONSISTENCY_TOLERANCE, Generated, Holonomic, combine};
use crate::Error;
use crate::bridge::Lagrangian;
use crate::bridge::{NEWTON_MAX_ITERATIONS, NEWTON_TOLERANCE};
use crate::numeric::{equilibrium_multipliers, project_position};
use nalgebra::{DMatrix, DVector};

/// The residual of the augmented equilibrium equations and the size of their terms.
struct Residual {
    /// `[f + Φ_qᵀ λ; φ]` (n + m).
    value: DVector<f64>,
    /// The size of the terms of each (`s_i + Σ_k |Φ_ki λ_k|`, and φ's own).
    scale: DVector<f64>,
    /// `[−(K + H) + Σ λ_k ∂²φ_k/∂q², Φ_qᵀ; Φ_q, 0]`.
    jacobian: DMatrix<f64>,
}

fn residual(
    system: &impl Holonomic,
    q: &DVector<f64>,
    lambda: &DVector<f64>,
) -> Result<Residual, Error> {
    let n = q.len();
    let m = lambda.len();
    let point = system.operating_point(q.as_slice())?;
    let c = system.constraint_values(q.as_slice())?;
    let stiffness = combine(&system.constraint_hessians(q.as_slice())?, lambda, n);
    let phi = &c.jacobian;
    let mut value = DVector::zeros(n + m);
    let mut scale = DVector::zeros(n + m);
    let forces = &point.residual + phi.transpose() * lambda;
    for i in 0..n {
        value[i] = forces[i];
        scale[i] =
            point.residual_scale[i] + (0..m).map(|k| (phi[(k, i)] * lambda[k]).abs()).sum::<f64>();
    }
    for k in 0..m {
        value[n + k] = c.values[k];
        scale[n + k] = c.scale[k];
    }
    let mut jacobian = DMatrix::zeros(n + m, n + m);
    let tangent = stiffness - point.model.displacement_matrix();
    jacobian.view_mut((0, 0), (n, n)).copy_from(&tangent);
    for k in 0..m {
        for j in 0..n {
            jacobian[(j, n + k)] = phi[(k, j)];
            jacobian[(n + k, j)] = phi[(k, j)];
        }
    }
    Ok(Residual {
        value,
        scale,
        jacobian,
    })
}

fn converged(r: &Residual) -> bool {
    r.value
        .iter()
        .zip(r.scale.iter())
        .all(|(v, s)| v.abs() <= NEWTON_TOLERANCE * s.max(f64::MIN_POSITIVE))
}

/// Solves the equilibrium of a constrained model, `f(q, 0, 0, 0) + Φ_qᵀ λ = 0` and
/// `φ(q) = 0`, for q and λ together, from `guess` (q only): the guess is first projected onto
/// `φ = 0` (smallest Euclidean change), λ started by least squares, then Newton's method on
/// the augmented system
///
/// `[−(K + H) + Σ λ_k ∂²φ_k/∂q²,  Φ_qᵀ; Φ_q, 0] [δq; δλ] = −[f + Φ_qᵀ λ; φ]`
///
/// with a backtracking line search on the residual's norm. It stops when every residual is
/// small against its terms (`NEWTON_TOLERANCE`), or when the full step is below
/// `NEWTON_TOLERANCE` times the size of q.
///
/// # Errors
/// [`Error::NoConvergence`] when the augmented matrix is singular, the line search fails or
/// the iterations run out; [`Error::SingularConfiguration`] when the constraints are dependent
/// on the way; the errors of the model's functions.
pub(crate) fn solve_equilibrium(
    system: &impl Holonomic,
    guess: &[f64],
) -> Result<(DVector<f64>, DVector<f64>), Error> {
    let names = system.constraint_names();
    let start = system.constraint_values(guess)?;
    let scale = start.scale.iter().fold(f64::MIN_POSITIVE, |a, &s| a.max(s));
    let mut q = project_position(
        &DVector::from_column_slice(guess),
        None,
        CONSISTENCY_TOLERANCE * scale,
        &names,
        |q| {
            let c = system.constraint_values(q.as_slice())?;
            Ok((c.values, c.jacobian))
        },
    )?;
    let guess_size = q.amax();
    let n = q.len();
    let point = system.operating_point(q.as_slice())?;
    let c = system.constraint_values(q.as_slice())?;
    let mut lambda = equilibrium_multipliers(&c.jacobian, &point.residual, &names)?.multipliers;
    let mut r = residual(system, &q, &lambda)?;
    for iteration in 0..NEWTON_MAX_ITERATIONS {
        if converged(&r) {
            return Ok((q, lambda));
        }
        let step = r.jacobian.clone().lu().solve(&(-&r.value));
        let Some(step) = step.filter(|s| s.iter().all(|v| v.is_finite())) else {
            return Err(Error::NoConvergence {
                method: "Newton's method for the constrained equilibrium (singular augmented matrix)",
                iterations: iteration,
                residual: r.value.norm(),
            });
        };
        let norm = r.value.norm();
        let mut alpha = 1.0;
        loop {
            let trial_q = &q + step.rows(0, n) * alpha;
            let trial_lambda = &lambda + step.rows(n, lambda.len()) * alpha;
            match residual(system, &trial_q, &trial_lambda) {
                Ok(trial)
                    if trial.value.iter().all(|v| v.is_finite()) && trial.value.norm() < norm =>
                {
                    let size = step.rows(0, n).amax() * alpha;
                    let length = q.amax().max(trial_q.amax()).max(guess_size);
                    q = trial_q;
                    lambda = trial_lambda;
                    r = trial;
                    if alpha >= 1.0 && size <= NEWTON_TOLERANCE * length {
                        return Ok((q, lambda));
                    }
                    break;
                }
                _ if alpha > 1e-10 => alpha *= 0.5,
                _ => {
                    return Err(Error::NoConvergence {
                        method: "Newton's method for the constrained equilibrium (line search failed)",
                        iterations: iteration + 1,
                        residual: norm,
                    });
                }
            }
        }
    }
    if converged(&r) {
        return Ok((q, lambda));
    }
    Err(Error::NoConvergence {
        method: "Newton's method for the constrained equilibrium",
        iterations: NEWTON_MAX_ITERATIONS,
        residual: r.value.norm(),
    })
}

/// The equilibrium of a generated constrained model from the guess of
/// `equilibrium(solve(...))` (see `solve_equilibrium`): every coordinate, dependent ones
/// included.
///
/// # Errors
/// As Newton's method on q and λ: [`Error::NoConvergence`], [`Error::SingularConfiguration`],
/// and the model's own errors.
pub fn constrained_equilibrium<M: Lagrangian>(
    model: &M,
    guess: &[f64],
) -> Result<DVector<f64>, Error> {
    solve_equilibrium(&Generated(model), guess).map(|(q, _)| q)
}
