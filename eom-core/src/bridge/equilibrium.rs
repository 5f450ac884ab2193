//! Newton's method for `equilibrium(solve(...))`.

use super::OperatingPoint;
use crate::Error;
use nalgebra::DVector;

/// Iterations Newton's method may take.
pub const NEWTON_MAX_ITERATIONS: usize = 100;
/// Newton's method stops at q when either test holds for every coordinate i:
///
/// - the residual is small against the terms it is made of, `|f_i(q)| ≤ NEWTON_TOLERANCE · s_i(q)`
///   (s_i the size of the terms of f_i there, as for
///   [`EQUILIBRIUM_TOLERANCE`](crate::bridge::EQUILIBRIUM_TOLERANCE));
/// - or the full Newton step δ, accepted by the line search, is small against the size of the
///   coordinates, `|δ_i| ≤ NEWTON_TOLERANCE · max(‖q‖∞, ‖q₀‖∞)` (q₀ the guess, which sets
///   the length scale the parameters give the problem).
///
/// The second test decides where f and its scale vanish together, as at a degenerate
/// equilibrium: `V = k x⁴` has `f = −4k x³` and `s = 4k |x|³`, so the first test never holds
/// for x ≠ 0, while Newton's steps `δ = −x/3` shrink to the rounding level of the guess.
pub const NEWTON_TOLERANCE: f64 = 1e-12;

/// Newton's method with a backtracking line search for the static equilibrium
/// `f(q, 0, 0, 0) = 0`: each step solves `(K + H)(q) δ = f(q)` (the Jacobian is `−(K + H)`),
/// then halves δ until `‖f‖` decreases. `point(q)` evaluates the residual, its scale and the
/// matrices at q. It stops by either test of [`NEWTON_TOLERANCE`].
///
/// At a root of multiplicity m (`f ∝ (q − q_e)^m`, a degenerate equilibrium) Newton's steps
/// shrink only by the constant ratio `ρ = (m − 1)/m`; when two successive full steps show the
/// same ratio, the next step is first tried m = 1/(1 − ρ) times longer (the modified Newton
/// step for a multiple root), and kept only if it lowers ‖f‖ like any other step.
///
/// # Errors
/// [`Error::NoConvergence`] when the stiffness is singular, the line search fails or the
/// iterations run out; the first error of `point`.
pub fn newton_equilibrium(
    guess: &[f64],
    mut point: impl FnMut(&[f64]) -> Result<OperatingPoint, Error>,
) -> Result<DVector<f64>, Error> {
    let mut q = DVector::from_column_slice(guess);
    let guess_size = q.amax();
    let mut p = point(q.as_slice())?;
    let mut steps = StepRatios::default();
    for iteration in 0..NEWTON_MAX_ITERATIONS {
        if residual_converged(&p) {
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
        let size = step.amax();
        let extrapolated = steps.multiplicity(size);
        let mut alpha = extrapolated.unwrap_or(1.0);
        // Whether `alpha` is still the plain Newton step (1), not an extrapolated or halved one.
        let mut plain = extrapolated.is_none();
        loop {
            let trial = &q + &step * alpha;
            match point(trial.as_slice()) {
                Ok(tp)
                    if tp.residual.iter().all(|v| v.is_finite()) && tp.residual.norm() < norm =>
                {
                    let length = q.amax().max(trial.amax()).max(guess_size);
                    let settled = alpha >= 1.0 && alpha * size <= NEWTON_TOLERANCE * length;
                    steps.accepted(plain);
                    q = trial;
                    p = tp;
                    if settled {
                        return Ok(q);
                    }
                    break;
                }
                // An extrapolated step that does not help: the plain Newton step.
                _ if alpha > 1.0 => {
                    alpha = 1.0;
                    plain = true;
                }
                _ if alpha > 1e-10 => {
                    alpha *= 0.5;
                    plain = false;
                }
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
    if residual_converged(&p) {
        return Ok(q);
    }
    Err(Error::NoConvergence {
        method: "Newton's method for the equilibrium",
        iterations: NEWTON_MAX_ITERATIONS,
        residual: p.residual.norm(),
    })
}

/// The first test of [`NEWTON_TOLERANCE`]: `|f_i| ≤ NEWTON_TOLERANCE · s_i` for every i.
fn residual_converged(p: &OperatingPoint) -> bool {
    p.residual
        .iter()
        .zip(p.residual_scale.iter())
        .all(|(r, s)| r.abs() <= NEWTON_TOLERANCE * s.max(f64::MIN_POSITIVE))
}

/// The sizes of the last full Newton steps, to recognise the linear convergence of Newton's
/// method at a multiple root.
#[derive(Default)]
struct StepRatios {
    /// `‖δ‖∞` of the last step, if it was a full one.
    last: Option<f64>,
    /// The ratio of the last two full steps' sizes.
    ratio: Option<f64>,
    /// `‖δ‖∞` of the step being tried.
    current: f64,
}

impl StepRatios {
    /// The step length to try first for a Newton step of size `size`: the multiplicity
    /// `1/(1 − ρ)` when the last two ratios of full steps agree on ρ (to 1 %), otherwise
    /// `None` (the plain step).
    fn multiplicity(&mut self, size: f64) -> Option<f64> {
        self.current = size;
        let ratio = self.last.map(|last| size / last);
        let m = match (ratio, self.ratio) {
            (Some(r), Some(r0)) if (0.4..0.95).contains(&r) && (r - r0).abs() <= 0.01 * r => {
                Some((1.0 / (1.0 - r)).round())
            }
            _ => None,
        };
        self.ratio = ratio;
        m
    }

    /// Records the accepted step: only plain full steps continue the sequence of ratios.
    fn accepted(&mut self, plain: bool) {
        if plain {
            self.last = Some(self.current);
        } else {
            *self = StepRatios::default();
        }
    }
}
