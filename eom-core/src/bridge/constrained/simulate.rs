//! Simulation of a constrained model on its constraint manifold.

use super::{Generated, Holonomic, consistent_state};
use crate::Error;
use crate::bridge::simulate::integrate;
use crate::bridge::{Lagrangian, Simulation};
use crate::numeric::{DormandPrince, OdeStats};
use nalgebra::DVector;

/// How far from the constraints a simulation may start (`|φ_k(q₀)| ≤ START_TOLERANCE · s_k`
/// and `|(Φ_q q̇₀)_k| ≤ START_TOLERANCE · Σ_j |Φ_kj q̇₀_j|`): a start within rounding of
/// the manifold is projected onto it; one further away is an error, so that a simulation never
/// starts silently from another state than the one given.
pub const START_TOLERANCE: f64 = 1e-8;

/// [`simulate`](crate::bridge::simulate) for a model with constraints: the augmented
/// accelerations integrated from one output time to the next, the state projected back onto
/// `φ(q) = 0` and `Φ_q q̇ = 0` (in the metric M(q), see `consistent_state`) at each output
/// time, the integration restarted from there.
pub(crate) fn simulate_constrained<M: Lagrangian>(
    model: &M,
    integrator: &DormandPrince,
    q0: &[f64],
    dq0: &[f64],
    times: &[f64],
    mut inputs: impl FnMut(f64, &mut [f64]),
) -> Result<Simulation, Error> {
    let system = Generated(model);
    let n = M::DOF;
    check_start(&system, q0, dq0)?;
    let (q, dq) = consistent_state(&system, q0, dq0)?;
    let mut sim = Simulation {
        times: Vec::with_capacity(times.len()),
        coordinates: Vec::with_capacity(times.len()),
        velocities: Vec::with_capacity(times.len()),
        energy: Vec::with_capacity(times.len()),
        jacobi_integral: Vec::with_capacity(times.len()),
        stats: OdeStats::default(),
    };
    let record = |sim: &mut Simulation, t: f64, q: DVector<f64>, dq: DVector<f64>| {
        sim.times.push(t);
        sim.energy.push(model.energy(q.as_slice(), dq.as_slice())?);
        sim.jacobi_integral
            .push(model.jacobi_integral(q.as_slice(), dq.as_slice())?);
        sim.coordinates.push(q);
        sim.velocities.push(dq);
        Ok::<(), Error>(())
    };
    let Some((&t0, rest)) = times.split_first() else {
        return Err(Error::DimensionMismatch {
            matrix: "output times",
            expected: (2, 1),
            found: (0, 1),
        });
    };
    record(&mut sim, t0, q.clone(), dq.clone())?;
    let mut y: Vec<f64> = q.iter().chain(dq.iter()).copied().collect();
    let mut t = t0;
    let mut u = vec![0.0; M::INPUTS.len()];
    for &next in rest {
        let solution = integrate(model, integrator, &mut inputs, &mut u, t, &y, next, &[next])?;
        sim.stats.accepted_steps += solution.stats.accepted_steps;
        sim.stats.rejected_steps += solution.stats.rejected_steps;
        sim.stats.rhs_evaluations += solution.stats.rhs_evaluations;
        let (q, dq) = solution.final_state.split_at(n);
        let (q, dq) = consistent_state(&system, q, dq)?;
        y.clear();
        y.extend(q.iter().chain(dq.iter()));
        t = next;
        record(&mut sim, t, q, dq)?;
    }
    Ok(sim)
}

/// A start within [`START_TOLERANCE`] of the constraints, or
/// [`Error::InconsistentInitialConditions`] naming those it violates.
fn check_start(system: &impl Holonomic, q: &[f64], dq: &[f64]) -> Result<(), Error> {
    let c = system.constraint_values(q)?;
    let names = system.constraint_names();
    let rates = &c.jacobian * DVector::from_column_slice(dq);
    let mut violated = Vec::new();
    let mut worst: f64 = 0.0;
    for (k, name) in names.iter().enumerate() {
        let rate_scale: f64 = (0..dq.len())
            .map(|j| (c.jacobian[(k, j)] * dq[j]).abs())
            .sum();
        let position = c.values[k].abs() > START_TOLERANCE * c.scale[k];
        let velocity = rates[k].abs() > START_TOLERANCE * rate_scale;
        if position || velocity {
            violated.push(name.clone());
            worst = worst.max(c.values[k].abs()).max(rates[k].abs());
        }
    }
    if violated.is_empty() {
        return Ok(());
    }
    Err(Error::InconsistentInitialConditions {
        constraints: violated,
        residual: worst,
        reason: "a constrained simulation starts on the constraints: make the initial conditions consistent first with `consistent_initial_conditions`".to_string(),
    })
}
