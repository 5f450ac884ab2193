//! Bodies, rotations and points: the kinematic keys derive the same equations as the energies
//! written by hand, and the typed expression language checks its types.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use eom_core::Error;
use eom_core::bridge::RuntimeModel;

/// The seed's double pendulum as energies: a rod of mass m and length l2 hanging from a
/// massless link l1, a horizontal force f at the rod's tip.
const DOUBLE_PENDULUM_ENERGIES: &str = "coordinates(theta1, theta2), inputs(f),
    kinetic = m / 2.0 * (l1.powi(2) * dot(theta1).powi(2)
        + l1 * l2 * dot(theta1) * dot(theta2) * (theta2 - theta1).cos()
        + l2.powi(2) / 3.0 * dot(theta2).powi(2)),
    potential = m * g * (l1 * (1.0 - theta1.cos()) + l2 / 2.0 * (1.0 - theta2.cos())),
    force(f, along = l1 * theta1.sin() + l2 * theta2.sin()),";

/// The same mechanism as a body: the rod's centre at the link's tip plus half the rod, its
/// central inertia m l2²/12, gravity downwards, and the horizontal force at the rod's tip.
/// The potential's constant (the energies' `1 − cos` datum) does not enter the equations.
const DOUBLE_PENDULUM_BODY: &str = "coordinates(theta1, theta2), inputs(f),
    define(
        tip = l1 * [theta1.sin(), -theta1.cos()],
        centre = tip + l2 / 2.0 * [theta2.sin(), -theta2.cos()],
        end = tip + l2 * [theta2.sin(), -theta2.cos()],
    ),
    body(mass = m, at = centre, angle = theta2, inertia = m * l2.powi(2) / 12.0),
    gravity = [0.0, -g],
    force([f, 0.0], at = end),";

#[test]
fn body_form_of_the_double_pendulum_derives_the_energy_forms_equations() {
    let parameters = ["m", "l1", "l2", "g"];
    let energies = RuntimeModel::new(DOUBLE_PENDULUM_ENERGIES, &parameters).unwrap();
    let body = RuntimeModel::new(DOUBLE_PENDULUM_BODY, &parameters).unwrap();
    let (e, b) = (energies.symbolic(), body.symbolic());
    assert_eq!(b.mass_matrix(), e.mass_matrix());
    assert_eq!(b.forcing(), e.forcing());
    assert_eq!(b.matrices(), e.matrices());
}

/// A symmetric disk spinning at the prescribed speed Ω (`rot_z(spin * t)`): T is free of the
/// spin angle once sin² + cos² = 1 is folded, and the gyroscopic matrix on the tilts is
/// `ip Ω [[0, 1], [−1, 0]]` (from the terms of T linear in the tilt rates, `ip Ω (ȧ b − ...)`).
#[test]
fn a_spinning_disk_has_the_gyroscopic_matrix_ip_omega() {
    let text = "coordinates(x, y, a, b),
        define(disk = rot_x(a) * rot_y(b) * rot_z(spin * t)),
        body(mass = m, at = [x, y, 0.0], rotation = disk, inertia = [id, id, ip]),
        spring(k, between = ([x, y, 0.0], [0.0, 0.0, 0.0])),
        potential = kt / 2.0 * (a.powi(2) + b.powi(2)),";
    let model = RuntimeModel::new(text, &["m", "ip", "id", "k", "kt", "spin"]).unwrap();
    let s = model.symbolic();
    assert_eq!(
        s.mass(),
        &[
            ["m", "0", "0", "0"],
            ["0", "m", "0", "0"],
            ["0", "0", "id", "0"],
            ["0", "0", "0", "id"]
        ]
    );
    assert_eq!(
        s.stiffness(),
        &[
            ["k", "0", "0", "0"],
            ["0", "k", "0", "0"],
            ["0", "0", "kt", "0"],
            ["0", "0", "0", "kt"]
        ]
    );
    let g = s.gyroscopic();
    assert_eq!(g[2][3], "ip*spin");
    assert_eq!(g[3][2], "-ip*spin");
    assert!(
        !s.forcing().iter().any(|f| f.contains("cos(spin*t)")),
        "{:?}",
        s.forcing()
    );
}

/// The Furuta pendulum hanging: M = [[ja + m r², m r l], [m r l, jp + m l²]], K = diag(0, m g l),
/// and the torque on the arm enters the arm's equation: B = [1, 0]ᵀ.
#[test]
fn the_furuta_pendulum_hangs_with_the_hand_derived_matrices() {
    let text = "coordinates(theta, alpha), inputs(tau),
        define(arm = rot_z(theta), rod = arm * rot_x(alpha), tip = arm * [r, 0.0, 0.0],
               centre = tip + rod * [0.0, 0.0, l]),
        kinetic = ja / 2.0 * dot(theta).powi(2),
        body(mass = m, at = centre, rotation = rod, inertia = [jp, jp, 0.0]),
        gravity = [0.0, 0.0, -g],
        torque(tau, on = arm, axis = [0.0, 0.0, 1.0]),
        equilibrium(alpha = PI),";
    let model = RuntimeModel::new(text, &["ja", "m", "jp", "l", "r", "g"]).unwrap();
    let s = model.symbolic();
    assert_eq!(
        s.mass(),
        &[["ja + m*r^2", "l*m*r"], ["l*m*r", "jp + l^2*m"]]
    );
    assert_eq!(s.stiffness(), &[["0", "0"], ["0", "g*l*m"]]);
    assert_eq!(s.input_matrix(), &[["1"], ["0"]]);
    assert_eq!(s.potential_energy(), "g*l*m*cos(alpha)");
}

/// Springs, dampers, particles and vector forces in the plane against their energies by hand.
#[test]
fn planar_elements_derive_their_energies() {
    let parameters = ["m", "k", "c", "l0", "g"];
    let body = RuntimeModel::new(
        "coordinates(r, theta), inputs(f),
         define(bob = r * [theta.sin(), -theta.cos()]),
         particle(mass = m, at = bob),
         gravity = [0.0, -g],
         spring(k, between = ([0.0, 0.0], bob), rest = l0),
         damper(c, between = (bob, [0.0, 0.0])),
         force([f, 0.0], at = bob),
         equilibrium(r = l0 + m * g / k),",
        &parameters,
    )
    .unwrap();
    let energies = RuntimeModel::new(
        "coordinates(r, theta), inputs(f),
         kinetic = m / 2.0 * (dot(r).powi(2) + r.powi(2) * dot(theta).powi(2)),
         potential = -m * g * r * theta.cos() + k / 2.0 * (r - l0).powi(2),
         dissipation = c / 2.0 * dot(r).powi(2),
         force(f, along = r * theta.sin()),
         equilibrium(r = l0 + m * g / k),",
        &parameters,
    )
    .unwrap();
    let values = [1.5, 200.0, 0.7, 0.8, 9.81];
    let (a, b) = (
        body.linearize(&values).unwrap(),
        energies.linearize(&values).unwrap(),
    );
    for (x, y) in [
        (a.mass(), b.mass()),
        (a.damping(), b.damping()),
        (a.stiffness(), b.stiffness()),
        (a.input_matrix(), b.input_matrix()),
    ] {
        assert!((x - y).norm() <= 1e-12 * (1.0 + y.norm()), "{x} vs {y}");
    }
    let q = [1.1, 0.4];
    let dq = [0.3, -0.2];
    let (body, energies) = (
        body.nonlinear(&values).unwrap(),
        energies.nonlinear(&values).unwrap(),
    );
    let (fa, fb) = (
        body.accelerations(0.0, &q, &dq, &[0.5]).unwrap(),
        energies.accelerations(0.0, &q, &dq, &[0.5]).unwrap(),
    );
    for (x, y) in fa.iter().zip(fb.iter()) {
        assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
    }
}

/// Type errors name both types at the operator; a value in error adds no further error.
#[test]
fn type_errors_name_the_types_that_met() {
    for (text, expected) in [
        (
            "coordinates(x), kinetic = m * dot(x).powi(2), potential = inner([x, 0.0] * [1.0, 0.0], [1.0, 0.0])",
            "`*` of a 2-vector and a 2-vector: use `inner` or `cross`",
        ),
        (
            "coordinates(x), kinetic = [1.0, 2.0]",
            "The kinetic energy is a scalar, but this is a 2-vector",
        ),
        (
            "coordinates(x), particle(mass = m, at = rot(x) * [1.0, 0.0, 0.0])",
            "`*` of a planar rotation and a 3-vector: their dimensions differ",
        ),
        (
            "coordinates(x), particle(mass = m, at = [x, 0.0]), gravity = [0.0, 0.0, -m]",
            "`gravity` is a 3-vector, but the masses' positions are 2-vectors",
        ),
    ] {
        let error = RuntimeModel::new(text, &["m"]).unwrap_err().to_string();
        assert!(error.contains(expected), "{text}: {error}");
        assert_eq!(error.matches("error").count().max(1), 1, "{error}");
    }
}

/// Prescribed motion that leaves the linearized matrices depending on time (an asymmetric
/// body spinning: M = ia cos²(spin t) + ib sin²(spin t)) makes `linearize` an error naming the
/// entry, not a linear model taken silently at t = 0; the nonlinear equations still work.
#[test]
fn a_spinning_asymmetric_body_cannot_be_linearized_and_the_error_names_the_entry() {
    let text = "coordinates(a),
        body(mass = m, at = [0.0, 0.0, 0.0], rotation = rot_x(a) * rot_z(spin * t), inertia = [ia, ib, ic]),";
    let model = RuntimeModel::new(text, &["m", "ia", "ib", "ic", "spin"]).unwrap();
    let values = [1.0, 2.0, 3.0, 0.5, 4.0];
    let error = model.linearize(&values).unwrap_err();
    assert!(
        matches!(&error, Error::TimeDependentMatrix { entry, .. } if entry == "M[0][0]"),
        "{error}"
    );
    assert!(
        error.to_string().starts_with("M[0][0] depends on t: "),
        "{error}"
    );
    // M(q, t) = ia cos²(spin t) + ib sin²(spin t) (Ω = (ȧ cos spin t, −ȧ sin spin t, spin)).
    let nonlinear = model.nonlinear(&values).unwrap();
    let (t, q, dq) = (0.3, [0.2], [0.7]);
    let (c, s) = ((4.0f64 * t).cos(), (4.0f64 * t).sin());
    let m = 2.0 * c * c + 3.0 * s * s;
    // T = ½ M ȧ² + ½ ic spin², so d/dt(M ȧ) = 0 without forces: M ä = −Ṁ ȧ,
    // Ṁ = 2 (ib − ia) spin c s.
    let expected = -(2.0 * (3.0 - 2.0) * 4.0 * c * s) * dq[0] / m;
    let got = nonlinear.accelerations(t, &q, &dq, &[]).unwrap()[0];
    assert!(
        (got - expected).abs() <= 1e-12 * expected.abs().max(1.0),
        "{got} vs {expected}"
    );
}

/// A pendulum whose support is shaken sideways, x_s = A sin(w t): T depends on t, but the
/// linearized matrices do not (M = m l², K = m g l), so it linearizes; the support's motion
/// is an excitation of f, `f = −m g l sin θ + m l A w² sin(w t) cos θ`.
#[test]
fn a_pendulum_on_a_support_shaken_sideways_linearizes() {
    let text = "coordinates(theta),
        define(support = [a * (w * t).sin(), 0.0]),
        particle(mass = m, at = support + rot(theta) * [0.0, -l]),
        gravity = [0.0, -g],";
    let model = RuntimeModel::new(text, &["m", "l", "g", "a", "w"]).unwrap();
    let (m, l, g, a, w) = (0.5, 0.8, 9.81, 0.05, 7.0);
    let values = [m, l, g, a, w];
    let linear = model.linearize(&values).unwrap();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * y.abs();
    assert!(close(linear.mass()[(0, 0)], m * l * l));
    assert!(close(linear.stiffness()[(0, 0)], m * g * l));
    assert!(linear.damping()[(0, 0)].abs() <= f64::MIN_POSITIVE);
    let nonlinear = model.nonlinear(&values).unwrap();
    let (t, theta) = (0.4, 0.3f64);
    let expected =
        (-m * g * l * theta.sin() + m * l * a * w * w * (w * t).sin() * theta.cos()) / (m * l * l);
    let got = nonlinear.accelerations(t, &[theta], &[1.1], &[]).unwrap()[0];
    assert!(
        (got - expected).abs() <= 1e-12 * expected.abs(),
        "{got} vs {expected}"
    );
}

/// Shaken vertically, y_s = A cos(w t), the same pendulum's stiffness is
/// `m l (g − A w² cos(w t))` (the parametric excitation of Kapitza's pendulum): no
/// time-invariant linear model, and the error names K[0][0].
#[test]
fn a_pendulum_on_a_support_shaken_vertically_names_the_time_dependent_stiffness() {
    let text = "coordinates(theta),
        define(support = [0.0, a * (w * t).cos()]),
        particle(mass = m, at = support + rot(theta) * [0.0, -l]),
        gravity = [0.0, -g],";
    let model = RuntimeModel::new(text, &["m", "l", "g", "a", "w"]).unwrap();
    let error = model.linearize(&[0.5, 0.8, 9.81, 0.05, 7.0]).unwrap_err();
    assert!(
        matches!(&error, Error::TimeDependentMatrix { entry, expression } if entry == "K[0][0]" && expression.contains('t')),
        "{error}"
    );
}
