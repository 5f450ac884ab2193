//! Bodies, rotations and points through `#[lagrangian]`: snapshots of the derived T, V and
//! matrices (read them: each was checked by hand against the closed forms in the comments),
//! the body form of the seed's double pendulum against its energy form, and the macro against
//! the runtime entry point.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod models;

use eom::{Lagrangian, RuntimeModel};

/// Declares a struct with `#[lagrangian($attr)]` and its attribute text as `$text`.
macro_rules! model {
    ($name:ident, $text:ident, [$($field:ident),*], $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        pub struct $name { $(pub $field: f64),* }
        pub const $text: &str = stringify!($($attr)*);
    };
}

model!(
    Furuta,
    FURUTA,
    [ja, m, jp, l, r, g],
    coordinates(theta, alpha),
    inputs(tau),
    define(
        arm = rot_z(theta),
        rod = arm * rot_x(alpha),
        tip = arm * [r, 0.0, 0.0],
        centre = tip + rod * [0.0, 0.0, l],
    ),
    kinetic = ja / 2.0 * dot(theta).powi(2),
    body(
        mass = m,
        at = centre,
        rotation = rod,
        inertia = [jp, jp, 0.0]
    ),
    gravity = [0.0, 0.0, -g],
    torque(tau, on = arm, axis = [0.0, 0.0, 1.0]),
    equilibrium(alpha = PI),
);

model!(
    DoublePendulum3d,
    DOUBLE_PENDULUM_3D,
    [m1, l1, j1x, j1y, j1z, m2, l2, j2x, j2y, j2z, g],
    coordinates(a1, b1, a2, b2),
    define(
        link1 = rot_x(a1) * rot_y(b1),
        link2 = link1 * rot_x(a2) * rot_y(b2),
        joint2 = link1 * [0.0, 0.0, -l1],
    ),
    body(
        mass = m1,
        at = link1 * [0.0, 0.0, -l1 / 2.0],
        rotation = link1,
        inertia = [j1x, j1y, j1z]
    ),
    body(
        mass = m2,
        at = joint2 + link2 * [0.0, 0.0, -l2 / 2.0],
        rotation = link2,
        inertia = [j2x, j2y, j2z]
    ),
    gravity = [0.0, 0.0, -g],
);

model!(
    DoublePendulumBodies,
    DOUBLE_PENDULUM_BODIES,
    [m, l1, l2, g],
    coordinates(theta1, theta2),
    inputs(f),
    define(
        tip = l1 * [theta1.sin(), -theta1.cos()],
        centre = tip + l2 / 2.0 * [theta2.sin(), -theta2.cos()],
        end = tip + l2 * [theta2.sin(), -theta2.cos()],
    ),
    body(
        mass = m,
        at = centre,
        angle = theta2,
        inertia = m * l2.powi(2) / 12.0
    ),
    gravity = [0.0, -g],
    force([f, 0.0], at = end),
);

#[test]
fn furuta_pendulum_symbolic() {
    // By hand, in the arm's frame the centre is [r, −l sin α, l cos α]: |ċ|² = θ̇²(l² sin²α + r²)
    // − 2 r l cos α θ̇ α̇ + l² α̇², Ω = [α̇, sin α θ̇, cos α θ̇] (rod axes), T = ja θ̇²/2 + m|ċ|²/2
    // + jp(α̇² + sin²α θ̇²)/2, V = m g l cos α. Hanging (α = π): M = [[ja + m r², m r l],
    // [m r l, jp + m l²]], K = diag(0, m g l), B = [1, 0]ᵀ, C = G = H = 0.
    insta::assert_snapshot!(Furuta::symbolic().to_string());
}

#[test]
fn double_pendulum_3d_symbolic() {
    // By hand, at rest (all angles 0) the x and y swings decouple into two planar compound
    // pendulums: M_x = [[j1x + j2x + m1 l1²/4 + m2 l1² + m2 l1 l2 + m2 l2²/4, j2x + m2 l1 l2/2
    // + m2 l2²/4], [·, j2x + m2 l2²/4]] (the same with jy for the b's), K_x = g[[l1(m1/2 + m2)
    // + m2 l2/2, m2 l2/2], [m2 l2/2, m2 l2/2]], and V = −g (m1 c1_z + m2 c2_z). M(q), f and T
    // (several kilobytes of trigonometric polynomials) are checked against SymPy by
    // scripts/compare_bodies.py, not read here.
    let text = DoublePendulum3d::symbolic();
    insta::assert_snapshot!(format!(
        "V = {}\n{}",
        text.potential_energy(),
        text.linear_matrices()
    ));
}

#[test]
fn body_form_and_energy_form_of_the_double_pendulum_derive_identical_text() {
    let (energies, bodies) = (
        models::DoublePendulum::symbolic(),
        DoublePendulumBodies::symbolic(),
    );
    assert_eq!(bodies.mass_matrix(), energies.mass_matrix());
    assert_eq!(bodies.forcing(), energies.forcing());
    assert_eq!(bodies.matrices(), energies.matrices());
}

#[test]
fn the_runtime_derives_what_the_macro_derives() {
    for (text, parameters, macro_text) in [
        (
            FURUTA,
            &["ja", "m", "jp", "l", "r", "g"][..],
            Furuta::symbolic(),
        ),
        (
            DOUBLE_PENDULUM_3D,
            &[
                "m1", "l1", "j1x", "j1y", "j1z", "m2", "l2", "j2x", "j2y", "j2z", "g",
            ][..],
            DoublePendulum3d::symbolic(),
        ),
    ] {
        let runtime = RuntimeModel::new(text, parameters).unwrap();
        assert_eq!(runtime.symbolic(), macro_text);
    }
}

#[test]
fn the_hanging_furuta_pendulum_has_the_hand_derived_matrices() {
    let p = Furuta {
        ja: 0.2,
        m: 0.3,
        jp: 0.01,
        l: 0.4,
        r: 0.5,
        g: 9.81,
    };
    let model = p.linearize().unwrap();
    let (m, k) = (model.mass(), model.stiffness());
    let expected_m = [
        [p.ja + p.m * p.r * p.r, p.m * p.r * p.l],
        [p.m * p.r * p.l, p.jp + p.m * p.l * p.l],
    ];
    for i in 0..2 {
        for j in 0..2 {
            assert!((m[(i, j)] - expected_m[i][j]).abs() < 1e-12);
        }
    }
    assert!(k[(0, 0)].abs() < 1e-12 && (k[(1, 1)] - p.m * p.g * p.l).abs() < 1e-12);
}

model!(
    SidewaysShakenPendulum,
    SIDEWAYS_SHAKEN_PENDULUM,
    [m, l, g, a, w],
    coordinates(theta),
    define(support = [a * (w * t).sin(), 0.0]),
    particle(mass = m, at = support + rot(theta) * [0.0, -l]),
    gravity = [0.0, -g],
);

model!(
    VerticallyShakenPendulum,
    VERTICALLY_SHAKEN_PENDULUM,
    [m, l, g, a, w],
    coordinates(theta),
    define(support = [0.0, a * (w * t).cos()]),
    particle(mass = m, at = support + rot(theta) * [0.0, -l]),
    gravity = [0.0, -g],
);

/// Prescribed motion through the macro: a support shaken sideways leaves the linearized
/// matrices free of t (M = m l², K = m g l, by hand) and linearizes; shaken vertically, K
/// depends on t and the generated `linearize` returns the run-time error naming K[0][0] (not
/// a compile error: the model's nonlinear functions are valid, and simulation needs them).
/// The runtime text gives the same numbers and the same error.
#[test]
fn prescribed_motion_linearizes_when_the_matrices_are_free_of_time() {
    let (m, l, g, a, w) = (0.5, 0.8, 9.81, 0.05, 7.0);
    let names = ["m", "l", "g", "a", "w"];
    let sideways = SidewaysShakenPendulum { m, l, g, a, w };
    let linear = sideways.linearize().unwrap();
    assert!((linear.mass()[(0, 0)] - m * l * l).abs() <= 1e-14 * m * l * l);
    assert!((linear.stiffness()[(0, 0)] - m * g * l).abs() <= 1e-14 * m * g * l);
    let runtime = RuntimeModel::new(SIDEWAYS_SHAKEN_PENDULUM, &names).unwrap();
    let nonlinear = runtime.nonlinear(&[m, l, g, a, w]).unwrap();
    for t in [0.0, 0.4, 1.3] {
        assert_eq!(
            sideways.accelerations(t, &[0.3], &[1.1], &[]).unwrap(),
            nonlinear.accelerations(t, &[0.3], &[1.1], &[]).unwrap()
        );
    }
    let vertical = VerticallyShakenPendulum { m, l, g, a, w };
    let error = vertical.linearize().unwrap_err();
    assert!(
        error.to_string().starts_with("K[0][0] depends on t: "),
        "{error}"
    );
    let runtime = RuntimeModel::new(VERTICALLY_SHAKEN_PENDULUM, &names).unwrap();
    assert_eq!(
        runtime.linearize(&[m, l, g, a, w]).unwrap_err().to_string(),
        error.to_string()
    );
    assert!(vertical.accelerations(0.2, &[0.3], &[0.0], &[]).is_ok());
}
