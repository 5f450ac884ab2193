//! Newton's method for `equilibrium(solve(...))`.

use super::OperatingPoint;
use crate::Error;
use nalgebra::DVector;

/// Iterations Newton's method may take.
pub const NEWTON_MAX_ITERATIONS: usize = 100;
/// Newton converges when `|f_i| ≤ NEWTON_TOLERANCE · s_i` for every coordinate (s_i the size
/// of the terms of f_i there).
pub const NEWTON_TOLERANCE: f64 = 1e-12;

/// Newton's method with a backtracking line search for the static equilibrium
/// `f(q, 0, 0, 0) = 0`: each step solves `(K + H)(q) δ = f(q)` (the Jacobian is `−(K + H)`),
/// then halves δ until `‖f‖` decreases. `point(q)` evaluates the residual, its scale and the
/// matrices at q.
///
/// # Errors
/// [`Error::NoConvergence`] when the stiffness is singular, the line search fails or the
/// iterations run out; the first error of `point`.
pub fn newton_equilibrium(
    guess: &[f64],
    mut point: impl FnMut(&[f64]) -> Result<OperatingPoint, Error>,
) -> Result<DVector<f64>, Error> {
    let mut q = DVector::from_column_slice(guess);
    let mut p = point(q.as_slice())?;
    let converged = |p: &OperatingPoint| {
        p.residual
            .iter()
            .zip(p.residual_scale.iter())
            .all(|(r, s)| r.abs() <= NEWTON_TOLERANCE * s.max(f64::MIN_POSITIVE))
    };
    for iteration in 0..NEWTON_MAX_ITERATIONS {
        if converged(&p) {
            return Ok(q);
        }
        let jacobian = p.model.displacement_matrix();
        let Some(step) = jacobian.clone().lu().solve(&p.residual) else {
            return Err(Error::NoConvergence {
                method: "Newton's method for the equilibrium (singular stiffness)",
                iterations: iteration,
                residual: p.residual.norm(),
            });
        };
        let norm = p.residual.norm();
        let mut alpha = 1.0;
        loop {
            let trial = &q + &step * alpha;
            match point(trial.as_slice()) {
                Ok(tp)
                    if tp.residual.iter().all(|v| v.is_finite()) && tp.residual.norm() < norm =>
                {
                    q = trial;
                    p = tp;
                    break;
                }
                _ if alpha > 1e-10 => alpha *= 0.5,
                _ => {
                    if step.norm() <= 1e-14 * (1.0 + q.norm()) {
                        return Ok(q);
                    }
                    return Err(Error::NoConvergence {
                        method: "Newton's method for the equilibrium (line search failed)",
                        iterations: iteration + 1,
                        residual: norm,
                    });
                }
            }
        }
    }
    if converged(&p) {
        return Ok(q);
    }
    Err(Error::NoConvergence {
        method: "Newton's method for the equilibrium",
        iterations: NEWTON_MAX_ITERATIONS,
        residual: p.residual.norm(),
    })
}
