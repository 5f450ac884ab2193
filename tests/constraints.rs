//! Holonomic constraints end to end: `constraints(...)` and `independent(...)` through the
//! macro and the runtime, the reduced linear model against closed forms and against an
//! independent elimination, the augmented nonlinear equations against the angle formulations,
//! the simulation on the constraint manifold, and every error of a constrained model.
#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::needless_range_loop)]

use eom::{DormandPrince, Error, Lagrangian, RuntimeModel, lagrangian, simulate};
use std::f64::consts::PI;

/// A pendulum written in Cartesian coordinates, y up: a point mass m on a rod of length l.
#[lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = m * g * y,
    constraints(x.powi(2) + y.powi(2) - l.powi(2)),
    equilibrium(y = -l),
)]
pub struct CartesianPendulum {
    pub m: f64,
    pub g: f64,
    pub l: f64,
}

const CARTESIAN_PENDULUM: &str = "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), potential = m * g * y, constraints(x.powi(2) + y.powi(2) - l.powi(2)), equilibrium(y = -l)";

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn cartesian_pendulum_reduces_to_m_and_m_g_over_l_all_from_the_constraint_force() {
    let p = CartesianPendulum {
        m: 2.0,
        g: 9.81,
        l: 0.5,
    };
    let lin = p.constrained_linearization().unwrap();
    assert_eq!(lin.model.coordinates(), ["x"]);
    assert_eq!(lin.basis.dependent(), [1]);
    assert!(close(lin.model.mass()[(0, 0)], 2.0, 1e-14));
    assert!(close(
        lin.model.stiffness()[(0, 0)],
        2.0 * 9.81 / 0.5,
        1e-14
    ));
    // The full K is zero: every bit of the stiffness is the λ term (dropping it gives 0).
    assert_eq!(lin.full.model.stiffness().amax(), 0.0);
    // λ from f + Φ_qᵀ λ = 0 at (0, −l): −m g + 2 y λ = 0.
    assert!(close(lin.multipliers[0], -2.0 * 9.81 / (2.0 * 0.5), 1e-14));
    assert!(close(
        lin.constraint_stiffness[(0, 0)],
        -2.0 * 9.81 / 0.5,
        1e-14
    ));
    // `linearize` returns the reduced model.
    assert_eq!(p.linearize().unwrap(), lin.model);
    let modes = lin.model.modes().unwrap();
    assert!(close(
        modes.natural_frequencies()[0],
        (9.81f64 / 0.5).sqrt(),
        1e-14
    ));
}

#[test]
fn the_runtime_gives_the_generated_numbers_bit_for_bit() {
    let runtime = RuntimeModel::new(CARTESIAN_PENDULUM, &["m", "g", "l"]).unwrap();
    let parameters = [2.0, 9.81, 0.5];
    let p = CartesianPendulum {
        m: 2.0,
        g: 9.81,
        l: 0.5,
    };
    assert_eq!(
        runtime.linearize(&parameters).unwrap(),
        p.linearize().unwrap()
    );
    let nonlinear = runtime.nonlinear(&parameters).unwrap();
    assert_eq!(nonlinear.constraints(), CartesianPendulum::CONSTRAINTS);
    let (q, dq) = ([0.3, -0.4], [0.8, 0.6]);
    let a = p.accelerations_and_multipliers(0.0, &q, &dq, &[]).unwrap();
    let b = nonlinear
        .accelerations_and_multipliers(0.0, &q, &dq, &[])
        .unwrap();
    for i in 0..2 {
        assert_eq!(a.accelerations[i].to_bits(), b.accelerations[i].to_bits());
    }
    assert_eq!(a.multipliers[0].to_bits(), b.multipliers[0].to_bits());
    assert_eq!(
        p.constraints_at(&q).unwrap(),
        nonlinear.constraints_at(&q).unwrap()
    );
    assert_eq!(
        p.constraint_curvature(&q, &dq).unwrap(),
        nonlinear.constraint_curvature(&q, &dq).unwrap()
    );
    assert_eq!(
        p.constraint_hessians(&q).unwrap(),
        nonlinear.constraint_hessians(&q).unwrap()
    );
}

#[test]
fn cartesian_pendulum_accelerations_and_tension_match_the_angle_form() {
    let (m, g, l) = (2.0, 9.81, 0.5);
    let p = CartesianPendulum { m, g, l };
    // θ from the downward vertical, x = l sin θ, y = −l cos θ, θ̇ = w.
    let (theta, w) = (0.7f64, 1.3f64);
    let q = [l * theta.sin(), -l * theta.cos()];
    let dq = [l * theta.cos() * w, l * theta.sin() * w];
    let a = p.accelerations_and_multipliers(0.0, &q, &dq, &[]).unwrap();
    let alpha = -g / l * theta.sin();
    let ax = l * (theta.cos() * alpha - theta.sin() * w * w);
    let ay = l * (theta.sin() * alpha + theta.cos() * w * w);
    assert!(close(a.accelerations[0], ax, 1e-13), "{a:?}");
    assert!(close(a.accelerations[1], ay, 1e-13), "{a:?}");
    // Rod tension N = m (g cos θ + l w²) pulls the mass towards the pivot: Φ_qᵀ λ = 2 λ q
    // = −N q / l, so λ = −N / (2 l).
    let tension = m * (g * theta.cos() + l * w * w);
    assert!(close(a.multipliers[0], -tension / (2.0 * l), 1e-13));
    assert!(close(
        p.accelerations(0.0, &q, &dq, &[]).unwrap()[0],
        ax,
        1e-13
    ));
}
