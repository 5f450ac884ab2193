//! Nonlinear simulation: a [`Lagrangian`] model integrated by [`DormandPrince`] on the state
//! `x = [q; q̇]`, `ẋ = [q̇; M(q)⁻¹ f(t, q, q̇, u(t))]`, with the energy `T + V` and Jacobi's
//! integral `h = Σ q̇ᵢ ∂T/∂q̇ᵢ − T + V = T₂ − T₀ + V` recorded at every output time.
//!
//! The monitored quantity is h, not T + V: h is what Lagrange's equations conserve when T and
//! V do not depend on time explicitly and there is neither dissipation nor a generalized force
//! (inputs at zero). The two are equal when T is quadratic in the velocities; with
//! velocity-linear (gyroscopic) terms or velocity-free terms T₀ in T — a mass in a rotating
//! frame — T + V changes along the exact motion while h stays constant, so only h's drift
//! measures the integration error.

use super::checks::check_vector;
use crate::Error;
use crate::bridge::Lagrangian;
use crate::numeric::{DormandPrince, OdeSolution, OdeStats};
use nalgebra::DVector;
use std::cell::RefCell;

/// A nonlinear time response, sampled at the requested times only.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The output times.
    pub times: Vec<f64>,
    /// `q(t)` at each output time.
    pub coordinates: Vec<DVector<f64>>,
    /// `q̇(t)` at each output time.
    pub velocities: Vec<DVector<f64>>,
    /// `T + V` (inputs at zero) at each output time.
    pub energy: Vec<f64>,
    /// Jacobi's integral `h = T₂ − T₀ + V` (inputs at zero) at each output time: the
    /// conserved quantity ([`Lagrangian::jacobi_integral`]).
    pub jacobi_integral: Vec<f64>,
    /// The integrator's work.
    pub stats: OdeStats,
}

impl Simulation {
    /// The largest `|h(t) − h(t₀)|` of Jacobi's integral over the output times: the drift of
    /// the conserved energy, which measures the integration error of an unforced, undamped
    /// model (see [`simulate`]'s example). h is `T + V` when T is quadratic in the velocities;
    /// for gyroscopic or rotating-frame models it is `T₂ − T₀ + V`, because `T + V` is not
    /// conserved there.
    pub fn energy_drift(&self) -> f64 {
        let h0 = self.jacobi_integral.first().copied().unwrap_or(0.0);
        self.jacobi_integral
            .iter()
            .map(|h| (h - h0).abs())
            .fold(0.0, f64::max)
    }
}

/// Integrates `model` from `(q0, dq0)` at `t = times[0]` to the last of `times` (ascending),
/// with the inputs `inputs(t, u)` writing `u(t)` (length `M::INPUTS.len()`), recording `T + V`
/// and the monitored Jacobi integral h at each output time (see the module documentation for
/// when h is conserved).
///
/// # Errors
/// Sizes and finiteness of `q0`, `dq0` (named); the first error the model returns during the run
/// (a singular mass matrix names its coordinate and configuration); every integrator error
/// (step underflow, budget, non-finite state).
///
/// ```
/// # include!("doc_model.rs");
/// # fn main() -> Result<(), eom_core::Error> {
/// use eom_core::bridge::simulate;
/// use eom_core::numeric::DormandPrince;
/// // Undamped (c = 0) and unforced: the energy stays k x0²/2 = 1.
/// let model = SpringMass { m: 2.0, c: 0.0, k: 8.0 };
/// let times = [0.0, 0.5, 1.0];
/// let run = simulate(&model, &DormandPrince::new().rtol(1e-10).atol(1e-12), &[0.5], &[0.0], &times, |_t, u| u[0] = 0.0)?;
/// // x(t) = x0 cos(ωt), ω = √(k/m) = 2.
/// assert!((run.coordinates[2][0] - 0.5 * 2.0f64.cos()).abs() < 1e-8);
/// assert!(run.energy_drift() < 1e-8);
/// # Ok(())
/// # }
/// ```
pub fn simulate<M: Lagrangian>(
    model: &M,
    integrator: &DormandPrince,
    q0: &[f64],
    dq0: &[f64],
    times: &[f64],
    mut inputs: impl FnMut(f64, &mut [f64]),
) -> Result<Simulation, Error> {
    let n = M::DOF;
    check_vector("coordinate", M::COORDINATES, q0)?;
    check_vector("velocity", M::COORDINATES, dq0)?;
    if !M::CONSTRAINTS.is_empty() {
        return super::constrained::simulate_constrained(model, integrator, q0, dq0, times, inputs);
    }
    let (Some(&t0), Some(&t_end)) = (times.first(), times.last()) else {
        return Err(Error::DimensionMismatch {
            matrix: "output times",
            expected: (2, 1),
            found: (times.len(), 1),
        });
    };
    let mut y0 = q0.to_vec();
    y0.extend_from_slice(dq0);
    let mut u = vec![0.0; M::INPUTS.len()];
    let solution = integrate(
        model,
        integrator,
        &mut inputs,
        &mut u,
        t0,
        &y0,
        t_end,
        times,
    )?;
    let mut sim = Simulation {
        times: solution.times.clone(),
        coordinates: Vec::with_capacity(solution.states.len()),
        velocities: Vec::with_capacity(solution.states.len()),
        energy: Vec::with_capacity(solution.states.len()),
        jacobi_integral: Vec::with_capacity(solution.states.len()),
        stats: solution.stats,
    };
    for y in &solution.states {
        let (q, dq) = y.split_at(n);
        sim.energy.push(model.energy(q, dq)?);
        sim.jacobi_integral.push(model.jacobi_integral(q, dq)?);
        sim.coordinates.push(DVector::from_column_slice(q));
        sim.velocities.push(DVector::from_column_slice(dq));
    }
    Ok(sim)
}

/// Integrates `M q̈ = f(t, q, q̇, u)` as the first-order system `y = (q, q̇)` from `(t0, y0)` to
/// `t_end`, with output at `times` and `u(t)` written by `inputs` into `u`: the one right-hand
/// side of the plain and the constrained simulations.
///
/// # Errors
/// The first error the model returns during the run (it wins over the integrator's, which only
/// sees the NaN written in its place), else the integrator's.
#[allow(clippy::too_many_arguments)]
pub(super) fn integrate<M: Lagrangian>(
    model: &M,
    integrator: &DormandPrince,
    inputs: &mut impl FnMut(f64, &mut [f64]),
    u: &mut [f64],
    t0: f64,
    y0: &[f64],
    t_end: f64,
    times: &[f64],
) -> Result<OdeSolution, Error> {
    let n = M::DOF;
    let failure: RefCell<Option<Error>> = RefCell::new(None);
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        let (q, dq) = y.split_at(n);
        dy[..n].copy_from_slice(dq);
        inputs(t, u);
        match model.accelerations(t, q, dq, u) {
            Ok(a) => dy[n..].copy_from_slice(a.as_slice()),
            Err(e) => {
                failure.borrow_mut().get_or_insert(e);
                dy[n..].fill(f64::NAN);
            }
        }
    };
    let solution = integrator.solve(rhs, t0, y0, t_end, times);
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    solution
}
