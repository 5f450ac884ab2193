//! Holonomic constraints end to end: `constraints(...)` and `independent(...)` through the
//! macro and the runtime, the reduced linear model against closed forms and against an
//! independent elimination, the augmented nonlinear equations against the angle formulations,
//! the simulation on the constraint manifold, and every error of a constrained model.
#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::needless_range_loop)]
// A stiffness that is exactly zero (the full K of a Cartesian pendulum) is compared exactly.
#![allow(clippy::float_cmp)]

use eom::{DormandPrince, Error, Lagrangian, RuntimeModel, lagrangian, simulate};
use std::f64::consts::PI;

/// A pendulum written in Cartesian coordinates, y up: a point mass m on a rod of length l.
#[allow(missing_docs)]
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

/// The point-mass double pendulum in Cartesian coordinates: 4 coordinates, 2 constraints.
#[allow(missing_docs)]
#[lagrangian(
    coordinates(x1, y1, x2, y2),
    kinetic = m1 / 2.0 * (dot(x1).powi(2) + dot(y1).powi(2))
        + m2 / 2.0 * (dot(x2).powi(2) + dot(y2).powi(2)),
    potential = g * (m1 * y1 + m2 * y2),
    constraints(
        x1.powi(2) + y1.powi(2) - l1.powi(2),
        (x2 - x1).powi(2) + (y2 - y1).powi(2) - l2.powi(2),
    ),
    independent(x1, x2),
    equilibrium(y1 = -l1, y2 = -l1 - l2),
)]
pub struct CartesianDoublePendulum {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub g: f64,
}

/// The same double pendulum in its angles from the downward vertical.
#[allow(missing_docs)]
#[lagrangian(
    coordinates(theta1, theta2),
    kinetic = (m1 + m2) / 2.0 * l1.powi(2) * dot(theta1).powi(2)
        + m2 * l1 * l2 * dot(theta1) * dot(theta2) * (theta1 - theta2).cos()
        + m2 / 2.0 * l2.powi(2) * dot(theta2).powi(2),
    potential = -(m1 + m2) * g * l1 * theta1.cos() - m2 * g * l2 * theta2.cos(),
)]
pub struct AngleDoublePendulum {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub g: f64,
}

const DOUBLE: [f64; 5] = [1.5, 0.8, 0.7, 0.45, 9.81];

fn cartesian_double() -> CartesianDoublePendulum {
    let [m1, m2, l1, l2, g] = DOUBLE;
    CartesianDoublePendulum { m1, m2, l1, l2, g }
}

fn angle_double() -> AngleDoublePendulum {
    let [m1, m2, l1, l2, g] = DOUBLE;
    AngleDoublePendulum { m1, m2, l1, l2, g }
}

#[test]
fn cartesian_double_pendulum_frequencies_equal_the_angle_form() {
    let cartesian = cartesian_double().linearize().unwrap();
    assert_eq!(cartesian.coordinates(), ["x1", "x2"]);
    let angles = angle_double().linearize().unwrap();
    let a = cartesian.modes().unwrap();
    let b = angles.modes().unwrap();
    for (wa, wb) in a
        .natural_frequencies()
        .iter()
        .zip(b.natural_frequencies().iter())
    {
        assert!((wa - wb).abs() <= 1e-12 * wb, "{wa} vs {wb}");
    }
}

#[test]
fn cartesian_double_pendulum_trajectory_equals_the_angle_form_over_5_s() {
    let [_, _, l1, l2, _] = DOUBLE;
    let (theta, omega) = ([0.6f64, -0.4f64], [0.3f64, 0.9f64]);
    let x1 = l1 * theta[0].sin();
    let y1 = -l1 * theta[0].cos();
    let q0 = [x1, y1, x1 + l2 * theta[1].sin(), y1 - l2 * theta[1].cos()];
    let (vx1, vy1) = (
        l1 * theta[0].cos() * omega[0],
        l1 * theta[0].sin() * omega[0],
    );
    let dq0 = [
        vx1,
        vy1,
        vx1 + l2 * theta[1].cos() * omega[1],
        vy1 + l2 * theta[1].sin() * omega[1],
    ];
    let times: Vec<f64> = (0..=100).map(|k| 0.05 * f64::from(k)).collect();
    let integrator = DormandPrince::new().rtol(1e-13).atol(1e-15);
    let cartesian = cartesian_double();
    let (q0, dq0) = cartesian.consistent_initial_conditions(&q0, &dq0).unwrap();
    let c = simulate(
        &cartesian,
        &integrator,
        q0.as_slice(),
        dq0.as_slice(),
        &times,
        |_, _| {},
    )
    .unwrap();
    let a = simulate(
        &angle_double(),
        &integrator,
        &theta,
        &omega,
        &times,
        |_, _| {},
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for (qc, qa) in c.coordinates.iter().zip(&a.coordinates) {
        let x1 = l1 * qa[0].sin();
        let y1 = -l1 * qa[0].cos();
        let expected = [x1, y1, x1 + l2 * qa[1].sin(), y1 - l2 * qa[1].cos()];
        for i in 0..4 {
            worst = worst.max((qc[i] - expected[i]).abs());
        }
    }
    assert!(worst <= 1e-8, "largest difference {worst:e}");
}

/// A four-bar linkage: crank a (θ1) pinned at the origin, coupler b (θ2), rocker c (θ3)
/// pinned at (d, 0); uniform bars, gravity −y, a torsional spring k on the crank about θ0.
pub const FOUR_BAR: &str = "coordinates(theta1, theta2, theta3),
    define(
        crank = a * [theta1.cos(), theta1.sin()],
        coupler = crank + b / 2.0 * [theta2.cos(), theta2.sin()],
        rocker = [d, 0.0] + c / 2.0 * [theta3.cos(), theta3.sin()],
    ),
    body(mass = m1, at = 0.5 * crank, angle = theta1, inertia = m1 * a.powi(2) / 12.0),
    body(mass = m2, at = coupler, angle = theta2, inertia = m2 * b.powi(2) / 12.0),
    body(mass = m3, at = rocker, angle = theta3, inertia = m3 * c.powi(2) / 12.0),
    gravity = [0.0, -g],
    potential = k / 2.0 * (theta1 - theta0).powi(2),
    constraints(
        a * theta1.cos() + b * theta2.cos() - c * theta3.cos() - d,
        a * theta1.sin() + b * theta2.sin() - c * theta3.sin(),
    ),
    independent(theta1),
    equilibrium(solve(theta1 = 0.5, theta2 = 0.52, theta3 = 1.13))";

/// [`FOUR_BAR`] through the macro.
#[allow(missing_docs)]
#[lagrangian(
    coordinates(theta1, theta2, theta3),
    define(
        crank = a * [theta1.cos(), theta1.sin()],
        coupler = crank + b / 2.0 * [theta2.cos(), theta2.sin()],
        rocker = [d, 0.0] + c / 2.0 * [theta3.cos(), theta3.sin()],
    ),
    body(mass = m1, at = 0.5 * crank, angle = theta1, inertia = m1 * a.powi(2) / 12.0),
    body(mass = m2, at = coupler, angle = theta2, inertia = m2 * b.powi(2) / 12.0),
    body(mass = m3, at = rocker, angle = theta3, inertia = m3 * c.powi(2) / 12.0),
    gravity = [0.0, -g],
    potential = k / 2.0 * (theta1 - theta0).powi(2),
    constraints(
        a * theta1.cos() + b * theta2.cos() - c * theta3.cos() - d,
        a * theta1.sin() + b * theta2.sin() - c * theta3.sin(),
    ),
    independent(theta1),
    equilibrium(solve(theta1 = 0.5, theta2 = 0.52, theta3 = 1.13)),
)]
pub struct FourBar {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub m1: f64,
    pub m2: f64,
    pub m3: f64,
    pub g: f64,
    pub k: f64,
    pub theta0: f64,
}

const FOUR_BAR_VALUES: [f64; 10] = [0.3, 0.8, 0.6, 0.7, 1.0, 2.0, 1.5, 9.81, 5.0, 1.2];
const FOUR_BAR_NAMES: [&str; 10] = ["a", "b", "c", "d", "m1", "m2", "m3", "g", "k", "theta0"];

fn four_bar() -> FourBar {
    let [a, b, c, d, m1, m2, m3, g, k, theta0] = FOUR_BAR_VALUES;
    FourBar {
        a,
        b,
        c,
        d,
        m1,
        m2,
        m3,
        g,
        k,
        theta0,
    }
}

/// The independent elimination of the test: θ2, θ3 solved from the loop closure for a given
/// θ1 by Newton's method, written here from the geometry alone.
fn closure(theta1: f64) -> [f64; 3] {
    let [a, b, c, d, ..] = FOUR_BAR_VALUES;
    let (mut t2, mut t3): (f64, f64) = (0.52, 1.13);
    for _ in 0..100 {
        let f1 = a * theta1.cos() + b * t2.cos() - c * t3.cos() - d;
        let f2 = a * theta1.sin() + b * t2.sin() - c * t3.sin();
        let (j11, j12, j21, j22) = (-b * t2.sin(), c * t3.sin(), b * t2.cos(), -c * t3.cos());
        let det = j11 * j22 - j12 * j21;
        let d2 = (f1 * j22 - f2 * j12) / det;
        let d3 = (j11 * f2 - j21 * f1) / det;
        t2 -= d2;
        t3 -= d3;
        if d2.abs().max(d3.abs()) < 1e-16 {
            break;
        }
    }
    [theta1, t2, t3]
}

/// Centres of mass (x, y) of the three bars and their angles, for a given crank angle.
fn bar_states(theta1: f64) -> [[f64; 3]; 3] {
    let [a, b, c, d, ..] = FOUR_BAR_VALUES;
    let [t1, t2, t3] = closure(theta1);
    let crank = [a * t1.cos(), a * t1.sin()];
    [
        [crank[0] / 2.0, crank[1] / 2.0, t1],
        [
            crank[0] + b / 2.0 * t2.cos(),
            crank[1] + b / 2.0 * t2.sin(),
            t2,
        ],
        [d + c / 2.0 * t3.cos(), c / 2.0 * t3.sin(), t3],
    ]
}

fn reduced_potential(theta1: f64) -> f64 {
    let [_, _, _, _, m1, m2, m3, g, k, theta0] = FOUR_BAR_VALUES;
    let s = bar_states(theta1);
    g * (m1 * s[0][1] + m2 * s[1][1] + m3 * s[2][1]) + k / 2.0 * (theta1 - theta0).powi(2)
}

fn reduced_mass(theta1: f64) -> f64 {
    let [a, b, c, _, m1, m2, m3, ..] = FOUR_BAR_VALUES;
    let h = 1e-5;
    let (plus, minus) = (bar_states(theta1 + h), bar_states(theta1 - h));
    let masses = [m1, m2, m3];
    let inertias = [m1 * a * a / 12.0, m2 * b * b / 12.0, m3 * c * c / 12.0];
    (0..3)
        .map(|i| {
            let d: Vec<f64> = (0..3)
                .map(|j| (plus[i][j] - minus[i][j]) / (2.0 * h))
                .collect();
            masses[i] * (d[0] * d[0] + d[1] * d[1]) + inertias[i] * d[2] * d[2]
        })
        .sum()
}

/// `V_r''` by central differences, Richardson-extrapolated.
fn reduced_stiffness(theta1: f64) -> f64 {
    let second = |h: f64| {
        (reduced_potential(theta1 + h) - 2.0 * reduced_potential(theta1)
            + reduced_potential(theta1 - h))
            / (h * h)
    };
    let h = 2e-3;
    (4.0 * second(h / 2.0) - second(h)) / 3.0
}

#[test]
fn four_bar_reduced_matrices_equal_an_independent_elimination() {
    let lin = four_bar().constrained_linearization().unwrap();
    let theta1 = lin.equilibrium[0];
    // The equilibrium closes the loop and balances the reduced potential.
    let closed = closure(theta1);
    for i in 1..3 {
        assert!((lin.equilibrium[i] - closed[i]).abs() < 1e-12);
    }
    let h = 1e-5;
    let slope = (reduced_potential(theta1 + h) - reduced_potential(theta1 - h)) / (2.0 * h);
    assert!(slope.abs() < 1e-7, "V_r' = {slope:e} at the equilibrium");
    let (m, k) = (reduced_mass(theta1), reduced_stiffness(theta1));
    assert!(
        close(lin.model.mass()[(0, 0)], m, 1e-7),
        "{} vs {m}",
        lin.model.mass()[(0, 0)]
    );
    assert!(
        close(lin.model.stiffness()[(0, 0)], k, 1e-7),
        "{} vs {k}",
        lin.model.stiffness()[(0, 0)]
    );
    // The same numbers from the runtime.
    let runtime = RuntimeModel::new(FOUR_BAR, &FOUR_BAR_NAMES).unwrap();
    assert_eq!(runtime.linearize(&FOUR_BAR_VALUES).unwrap(), lin.model);
}

#[test]
fn four_bar_simulation_stays_on_the_constraints_and_conserves_energy_over_10_s() {
    let p = four_bar();
    let qe = p.equilibrium().unwrap();
    let guess = [qe[0] + 0.4, qe[1], qe[2]];
    let (q0, dq0) = p
        .consistent_initial_conditions(&guess, &[1.5, 0.0, 0.0])
        .unwrap();
    let times: Vec<f64> = (0..=1000).map(|k| 0.01 * f64::from(k)).collect();
    let integrator = DormandPrince::new().rtol(1e-12).atol(1e-14);
    let run = simulate(
        &p,
        &integrator,
        q0.as_slice(),
        dq0.as_slice(),
        &times,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(run.times.len(), times.len());
    for (q, dq) in run.coordinates.iter().zip(&run.velocities) {
        let c = p.constraints_at(q.as_slice()).unwrap();
        assert!(c.residual() <= 1e-10, "|φ| = {:e}", c.residual());
        let rate = (&c.jacobian * dq).amax();
        assert!(rate <= 1e-10, "|Φ_q q̇| = {rate:e}");
    }
    // It moves: the crank swings through more than 0.3 rad.
    let swing = run
        .coordinates
        .iter()
        .map(|q| (q[0] - qe[0]).abs())
        .fold(0.0, f64::max);
    assert!(swing > 0.3, "{swing}");
    assert!(run.energy_drift() <= 1e-9, "drift {:e}", run.energy_drift());
}

// ── Errors ─────────────────────────────────────────────────────────────────────────────────

const POINT: &str = "kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2) + dot(z).powi(2) + dot(w).powi(2)), potential = m * g * y";

#[test]
fn redundant_constraints_are_named() {
    let text = format!(
        "coordinates(x, y, z, w), {POINT}, constraints(x.powi(2) + y.powi(2) - l.powi(2), z, 2.0 * z), equilibrium(y = -l)"
    );
    let model = RuntimeModel::new(&text, &["m", "g", "l"]).unwrap();
    match model.linearize(&[1.0, 9.81, 1.0]) {
        Err(Error::SingularConfiguration { constraints, rank }) => {
            assert_eq!(rank, 2);
            assert_eq!(constraints.len(), 1);
            assert!(
                constraints[0] == "φ2" || constraints[0] == "φ3",
                "{constraints:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn conflicting_constraints_are_named() {
    let text = format!(
        "coordinates(x, y, z, w), {POINT}, constraints(x - 1.0, x - 2.0), equilibrium(solve(x = 1.5))"
    );
    let model = RuntimeModel::new(&text, &["m", "g"]).unwrap();
    let err = model.linearize(&[1.0, 9.81]).unwrap_err();
    assert!(
        matches!(&err, Error::SingularConfiguration { constraints, rank: 1 } if constraints.len() == 1),
        "{err:?}"
    );
    assert!(err.to_string().contains("redundant constraints"), "{err}");
}

/// A four-bar with pure inertia (no force), its equilibrium declared through parameters.
fn still_four_bar(independent: &str) -> String {
    format!(
        "coordinates(theta1, theta2, theta3),
        kinetic = j / 2.0 * (dot(theta1).powi(2) + dot(theta2).powi(2) + dot(theta3).powi(2)),
        constraints(
            a * theta1.cos() + b * theta2.cos() - c * theta3.cos() - d,
            a * theta1.sin() + b * theta2.sin() - c * theta3.sin(),
        ),
        {independent}
        equilibrium(theta1 = q1, theta2 = q2, theta3 = q3)"
    )
}

#[test]
fn a_parallelogram_folded_flat_is_a_singular_configuration() {
    // a = c, b = d, every bar on the x-axis: the constraint Jacobian loses a rank.
    let model = RuntimeModel::new(
        &still_four_bar(""),
        &["j", "a", "b", "c", "d", "q1", "q2", "q3"],
    )
    .unwrap();
    let err = model
        .linearize(&[1.0, 0.3, 0.8, 0.3, 0.8, 0.0, 0.0, 0.0])
        .unwrap_err();
    match &err {
        Error::SingularConfiguration { constraints, rank } => {
            assert_eq!(
                (constraints.as_slice(), *rank),
                (&["φ1".to_string()][..], 1)
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("lock-up"), "{err}");
}

#[test]
fn the_rocker_cannot_be_independent_at_its_dead_centre() {
    let (a, b, c, d): (f64, f64, f64, f64) = (0.3, 0.8, 0.6, 0.7);
    // Crank and coupler in line: the rocker is at a dead centre and cannot drive the linkage.
    let alpha = (((a + b) * (a + b) + d * d - c * c) / (2.0 * (a + b) * d)).acos();
    let tip = [(a + b) * alpha.cos(), (a + b) * alpha.sin()];
    let beta = tip[1].atan2(tip[0] - d);
    let names = ["j", "a", "b", "c", "d", "q1", "q2", "q3"];
    let values = [1.0, a, b, c, d, alpha, alpha, beta];
    let model = RuntimeModel::new(&still_four_bar("independent(theta3),"), &names).unwrap();
    match model.linearize(&values) {
        Err(Error::NotIndependent { coordinates, .. }) => assert_eq!(coordinates, ["theta3"]),
        other => panic!("{other:?}"),
    }
    // The crank can.
    let model = RuntimeModel::new(&still_four_bar("independent(theta1),"), &names).unwrap();
    assert_eq!(model.linearize(&values).unwrap().coordinates(), ["theta1"]);
}

#[test]
fn a_declared_equilibrium_off_the_constraints_names_the_constraint() {
    let text = CARTESIAN_PENDULUM.replace("equilibrium(y = -l)", "equilibrium(y = -0.9 * l)");
    let model = RuntimeModel::new(&text, &["m", "g", "l"]).unwrap();
    match model.linearize(&[2.0, 9.81, 0.5]) {
        Err(Error::ConstraintViolated { constraint, .. }) => assert_eq!(constraint, "φ1"),
        other => panic!("{other:?}"),
    }
    // On the constraint but not balanced: the rod cannot hold the mass sideways.
    let text = CARTESIAN_PENDULUM.replace("equilibrium(y = -l)", "equilibrium(x = l)");
    let model = RuntimeModel::new(&text, &["m", "g", "l"]).unwrap();
    match model.linearize(&[2.0, 9.81, 0.5]) {
        Err(Error::NotAnEquilibrium { coordinate, .. }) => assert_eq!(coordinate, "y"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn initial_conditions_that_cannot_be_projected_are_an_error() {
    // x² + y² + l² = 0 has no real point: the projection cannot converge.
    let text = "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), potential = m * g * y, constraints(x.powi(2) + y.powi(2) + l.powi(2))";
    let model = RuntimeModel::new(text, &["m", "g", "l"]).unwrap();
    let nonlinear = model.nonlinear(&[1.0, 9.81, 0.5]).unwrap();
    match nonlinear.consistent_initial_conditions(&[0.3, -0.4], &[0.0, 0.0]) {
        Err(Error::InconsistentInitialConditions { constraints, .. }) => {
            assert_eq!(constraints, ["φ1"]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_simulation_does_not_start_silently_from_another_state() {
    let p = CartesianPendulum {
        m: 2.0,
        g: 9.81,
        l: 0.5,
    };
    let times = [0.0, 0.1];
    let err = simulate(
        &p,
        &DormandPrince::new(),
        &[0.1, -0.3],
        &[0.0, 0.0],
        &times,
        |_, _| {},
    )
    .unwrap_err();
    assert!(
        matches!(&err, Error::InconsistentInitialConditions { constraints, .. } if constraints == &["φ1"]),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("consistent_initial_conditions"),
        "{err}"
    );
    // Made consistent first, it runs, and the rod keeps its length.
    let (q, dq) = p
        .consistent_initial_conditions(&[0.1, -0.3], &[1.0, 0.0])
        .unwrap();
    assert!((q.norm() - 0.5).abs() < 1e-13);
    assert!(q.dot(&dq).abs() < 1e-13);
    let run = simulate(
        &p,
        &DormandPrince::new(),
        q.as_slice(),
        dq.as_slice(),
        &times,
        |_, _| {},
    )
    .unwrap();
    assert!((run.coordinates[1].norm() - 0.5).abs() < 1e-12);
}

#[test]
fn a_circle_has_its_period() {
    // Small oscillations of the Cartesian pendulum: the period 2π √(l/g).
    let p = CartesianPendulum {
        m: 1.0,
        g: 9.81,
        l: 1.0,
    };
    let period = 2.0 * PI * (1.0f64 / 9.81).sqrt();
    let amplitude = 1e-3f64;
    let (q, dq) = p
        .consistent_initial_conditions(&[amplitude.sin(), -amplitude.cos()], &[0.0, 0.0])
        .unwrap();
    let run = simulate(
        &p,
        &DormandPrince::new().rtol(1e-12).atol(1e-14),
        q.as_slice(),
        dq.as_slice(),
        &[0.0, period],
        |_, _| {},
    )
    .unwrap();
    assert!((run.coordinates[1][0] - q[0]).abs() < 1e-9 * 1e3 * amplitude);
}

#[test]
fn both_readers_build_the_same_constrained_derivation() {
    use eom::__private::derive_general;
    use eom_core::symbolic::text_parser;
    for (text, names) in [
        (CARTESIAN_PENDULUM, &["m", "g", "l"][..]),
        (FOUR_BAR, &FOUR_BAR_NAMES[..]),
    ] {
        let names: Vec<String> = names.iter().map(|s| (*s).to_string()).collect();
        let fast = text_parser::derive(text, &names).expect("the direct reader reads it");
        let general = derive_general(text, &names).unwrap();
        assert_eq!(fast, general, "{text}");
        assert_eq!(
            fast.constraints().names().len(),
            general.constraints().names().len()
        );
    }
}

/// Each model problem the macro reports at compile time (`tests/ui/constraints/`), from the
/// runtime text: an `Error::Derivation` quoting the same sentence.
#[test]
fn the_runtime_reports_every_constraint_problem_the_macro_does() {
    let kinetic = "kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2))";
    let cases = [
        (
            "constraints(x * dot(y) - l)",
            "`dot(y)` cannot appear in a holonomic constraint",
        ),
        (
            "constraints(x.powi(2) + y.powi(2) - l.powi(2)), independent(z)",
            "`z` is not a coordinate",
        ),
        (
            "constraints(x - l, y - l)",
            "there must be fewer constraints than coordinates",
        ),
        (
            "constraints(x.powi(2) + y.powi(2) - l.powi(2)), independent(x, y)",
            "leave 1 independent one(s)",
        ),
        ("constraints([x, y])", "is a scalar, but this is a 2-vector"),
        (
            "constraints(x - l * t.sin())",
            "time `t` cannot appear in a holonomic constraint",
        ),
        ("independent(x)", "there is no `constraints(...)`"),
        ("constraints(l - 1.0)", "depends on no coordinate"),
    ];
    for (keys, expected) in cases {
        let text = format!("coordinates(x, y), {kinetic}, {keys}");
        match RuntimeModel::new(&text, &["m", "l"]) {
            Err(Error::Derivation { message }) => {
                assert!(message.contains(expected), "{keys}: {message}");
            }
            other => panic!("{keys}: {other:?}"),
        }
    }
    let text = format!(
        "coordinates(x, y), inputs(u), {kinetic}, force(u, along = x), constraints(x - l * u)"
    );
    match RuntimeModel::new(&text, &["m", "l"]) {
        Err(Error::Derivation { message }) => {
            assert!(message.contains("the input `u`"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// At any angle and rate, the Cartesian pendulum's augmented accelerations and tension
        /// are the angle form's, and its linearization about the bottom is m, m g / l.
        #[test]
        fn cartesian_pendulum_is_the_angle_pendulum(
            m in 0.1f64..10.0, g in 1.0f64..20.0, l in 0.05f64..5.0,
            theta in -3.0f64..3.0, w in -5.0f64..5.0,
        ) {
            let p = CartesianPendulum { m, g, l };
            let q = [l * theta.sin(), -l * theta.cos()];
            let dq = [l * theta.cos() * w, l * theta.sin() * w];
            let a = p.accelerations_and_multipliers(0.0, &q, &dq, &[]).unwrap();
            let alpha = -g / l * theta.sin();
            let scale = l * (g / l + w * w);
            let ax = l * (theta.cos() * alpha - theta.sin() * w * w);
            let ay = l * (theta.sin() * alpha + theta.cos() * w * w);
            prop_assert!((a.accelerations[0] - ax).abs() <= 1e-12 * scale);
            prop_assert!((a.accelerations[1] - ay).abs() <= 1e-12 * scale);
            let tension = m * (g * theta.cos() + l * w * w);
            prop_assert!((a.multipliers[0] + tension / (2.0 * l)).abs() <= 1e-12 * m * scale / l);
            let lin = p.linearize().unwrap();
            prop_assert!((lin.mass()[(0, 0)] - m).abs() <= 1e-13 * m);
            prop_assert!((lin.stiffness()[(0, 0)] - m * g / l).abs() <= 1e-13 * m * g / l);
        }

        /// Any guess near the circle projects onto it, with a tangent velocity.
        #[test]
        fn projection_lands_on_the_constraints(
            theta in -3.0f64..3.0, r in 0.5f64..1.5, vx in -2.0f64..2.0, vy in -2.0f64..2.0,
        ) {
            let p = CartesianPendulum { m: 1.3, g: 9.81, l: 0.7 };
            let guess = [0.7 * r * theta.sin(), -0.7 * r * theta.cos()];
            let (q, dq) = p.consistent_initial_conditions(&guess, &[vx, vy]).unwrap();
            prop_assert!((q.norm() - 0.7).abs() <= 1e-13);
            prop_assert!(q.dot(&dq).abs() <= 1e-13 * (1.0 + dq.norm()));
            // Radial projection: the nearest point of the circle.
            prop_assert!((q[0].atan2(-q[1]) - theta).abs() <= 1e-9);
        }
    }
}
