//! Nonlinear simulation: a [`Lagrangian`] model integrated by [`DormandPrince`] on the state
//! `x = [q; q̇]`, `ẋ = [q̇; M(q)⁻¹ f(t, q, q̇, u(t))]`, with the energy `T + V` monitored at every
//! output time.

use super::checks::check_vector;
use crate::Error;
use crate::bridge::Lagrangian;
use crate::numeric::{DormandPrince, OdeStats};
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
    /// The integrator's work.
    pub stats: OdeStats,
}

impl Simulation {
    /// The largest `|E(t) − E(t₀)|` over the output times (meaningful for unforced,
    /// undamped models, where it measures the integration error; see [`simulate`]'s example).
    pub fn energy_drift(&self) -> f64 {
        let e0 = self.energy.first().copied().unwrap_or(0.0);
        self.energy
            .iter()
            .map(|e| (e - e0).abs())
            .fold(0.0, f64::max)
    }
}

/// Integrates `model` from `(q0, dq0)` at `t = times[0]` to the last of `times` (ascending),
/// with the inputs `inputs(t, u)` writing `u(t)` (length `M::INPUTS.len()`).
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
    let (Some(&t0), Some(&t_end)) = (times.first(), times.last()) else {
        return Err(Error::DimensionMismatch {
            matrix: "output times",
            expected: (2, 1),
            found: (times.len(), 1),
        });
    };
    let mut y0 = q0.to_vec();
    y0.extend_from_slice(dq0);
    let failure: RefCell<Option<Error>> = RefCell::new(None);
    let mut u = vec![0.0; M::INPUTS.len()];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        let (q, dq) = y.split_at(n);
        dy[..n].copy_from_slice(dq);
        inputs(t, &mut u);
        match model.accelerations(t, q, dq, &u) {
            Ok(a) => dy[n..].copy_from_slice(a.as_slice()),
            Err(e) => {
                failure.borrow_mut().get_or_insert(e);
                dy[n..].fill(f64::NAN);
            }
        }
    };
    let solution = integrator.solve(rhs, t0, &y0, t_end, times);
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    let solution = solution?;
    let mut sim = Simulation {
        times: solution.times.clone(),
        coordinates: Vec::with_capacity(solution.states.len()),
        velocities: Vec::with_capacity(solution.states.len()),
        energy: Vec::with_capacity(solution.states.len()),
        stats: solution.stats,
    };
    for y in &solution.states {
        let (q, dq) = y.split_at(n);
        sim.energy.push(model.energy(q, dq)?);
        sim.coordinates.push(DVector::from_column_slice(q));
        sim.velocities.push(DVector::from_column_slice(dq));
    }
    Ok(sim)
}
