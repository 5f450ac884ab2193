//! The nonlinear equations from the same declarations (reference case MEIR-DP-LAGRANGE): generated
//! accelerations against a hand-coded version, equilibria by Newton, operating points, errors.

mod models;

use eom::{Error, Lagrangian};
use models::*;

/// The double pendulum's equations exactly as printed in the reference cases, solved by Cramer's rule.
fn hand_coded_accelerations(p: &DoublePendulum, th: [f64; 2], w: [f64; 2], f: f64) -> [f64; 2] {
    let DoublePendulum { m, l1, l2, g } = *p;
    let (s, c) = (th[1] - th[0]).sin_cos();
    let a11 = m * l1 * l1;
    let a12 = m * l1 * l2 / 2.0 * c;
    let a22 = m * l2 * l2 / 3.0;
    let b1 = f * l1 * th[0].cos() - m * g * l1 * th[0].sin() + m * l1 * l2 / 2.0 * w[1] * w[1] * s;
    let b2 =
        f * l2 * th[1].cos() - m * g * l2 / 2.0 * th[1].sin() - m * l2 * l1 / 2.0 * w[0] * w[0] * s;
    let det = a11 * a22 - a12 * a12;
    [(b1 * a22 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det]
}

#[test]
fn accelerations_match_the_hand_coded_equations() {
    let p = DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    };
    // The reference case acceleration check point, then pseudo-random states (a fixed LCG).
    let mut states = vec![([0.3, -0.5], [0.7, -1.1], 2.0)];
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
    };
    for _ in 0..200 {
        states.push(([next(), next()], [next(), next()], next()));
    }
    for (th, w, f) in states {
        let got = p
            .accelerations(0.0, &th, &w, &[f])
            .unwrap_or_else(|e| panic!("{e}"));
        let expected = hand_coded_accelerations(&p, th, w, f);
        for i in 0..2 {
            let tol = 1e-12 * (1.0 + expected[i].abs());
            assert!(
                (got[i] - expected[i]).abs() <= tol,
                "θ = {th:?}, θ' = {w:?}, F = {f}: {got} vs {expected:?}"
            );
        }
    }
}

#[test]
fn runtime_entry_point_gives_the_same_accelerations() {
    let p = DoublePendulum {
        m: 1.3,
        l1: 0.7,
        l2: 1.1,
        g: 9.81,
    };
    let runtime = runtime::<DoublePendulum>(DOUBLE_PENDULUM)
        .nonlinear(&p.parameter_values())
        .unwrap_or_else(|e| panic!("{e}"));
    let (q, dq, u) = ([0.3, -0.5], [0.7, -1.1], [2.0]);
    assert_eq!(
        runtime
            .accelerations(0.0, &q, &dq, &u)
            .unwrap_or_else(|e| panic!("{e}")),
        p.accelerations(0.0, &q, &dq, &u)
            .unwrap_or_else(|e| panic!("{e}"))
    );
    assert_eq!(runtime.energy(&q, &dq).ok(), p.energy(&q, &dq).ok());
}

#[test]
fn mass_matrix_forcing_and_energy_at_a_state() {
    let p = DoublePendulum {
        m: 2.0,
        l1: 0.5,
        l2: 1.2,
        g: 9.81,
    };
    let (q, dq) = ([0.4, -0.2], [0.3, 0.9]);
    let m = p.mass_matrix_at(&q).unwrap_or_else(|e| panic!("{e}"));
    let c = (q[1] - q[0]).cos();
    assert!((m[(0, 1)] - 2.0 * 0.5 * 1.2 / 2.0 * c).abs() < 1e-15);
    assert_eq!(
        m[(0, 1)].to_bits(),
        m[(1, 0)].to_bits(),
        "M(q) is exactly symmetric"
    );
    let t = 0.5 * (dq.transpose_view(&m));
    let v = 2.0 * 9.81 * (0.5 * (1.0 - q[0].cos()) + 0.6 * (1.0 - q[1].cos()));
    let e = p.energy(&q, &dq).unwrap_or_else(|e| panic!("{e}"));
    assert!((e - (t + v)).abs() < 1e-13, "{e} vs {}", t + v);
    // Q of the tip force: F [l1 cos θ1, l2 cos θ2].
    let force = p
        .generalized_forces(0.0, &q, &dq, &[3.0])
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (force[0] - 3.0 * 0.5 * q[0].cos()).abs() < 1e-15
            && (force[1] - 3.0 * 1.2 * q[1].cos()).abs() < 1e-15
    );
}

trait Quadratic {
    fn transpose_view(&self, m: &eom::nalgebra::DMatrix<f64>) -> f64;
}
impl Quadratic for [f64; 2] {
    fn transpose_view(&self, m: &eom::nalgebra::DMatrix<f64>) -> f64 {
        let v = eom::nalgebra::DVector::from_column_slice(self);
        (v.transpose() * m * v)[(0, 0)]
    }
}

#[test]
fn elastic_pendulum_equilibrium_is_found_from_a_poor_guess() {
    let p = ElasticPendulum {
        m: 2.0,
        k: 40.0,
        l0: 1.5,
        g: 9.81,
    };
    let q = p.equilibrium().unwrap_or_else(|e| panic!("{e}"));
    let expected = 1.5 + 2.0 * 9.81 / 40.0;
    assert!((q[0] - expected).abs() < 1e-12 * expected, "{q}");
    // The hanging position, up to whole turns (Newton may land on θ = 2πk from a poor guess).
    assert!(q[1].sin().abs() < 1e-12 && q[1].cos() > 0.0, "{q}");
    // Linearized there: K = diag(k, m g r_e), M = diag(m, m r_e²).
    let lin = p.linearize().unwrap_or_else(|e| panic!("{e}"));
    assert!((lin.stiffness()[(0, 0)] - 40.0).abs() < 1e-9);
    assert!((lin.stiffness()[(1, 1)] - 2.0 * 9.81 * expected).abs() < 1e-9);
    assert!((lin.mass()[(1, 1)] - 2.0 * expected * expected).abs() < 1e-9);
}

#[test]
fn cart_pole_upright_has_exactly_one_unstable_mode() {
    let p = CartPole {
        mc: 1.0,
        mp: 0.3,
        l: 0.5,
        g: 9.81,
    };
    let lin = p.linearize().unwrap_or_else(|e| panic!("{e}"));
    let modes = lin.modes().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(modes.unstable_modes(), 1);
    // One rigid-body mode (the cart rolls freely) and one divergent mode with
    // ω² = −(mc + mp) g / (mc l).
    let expected = -(1.3 * 9.81) / (1.0 * 0.5);
    let min = modes
        .eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert!(
        (min - expected).abs() < 1e-9 * expected.abs(),
        "{}",
        modes.eigenvalues()
    );
    assert!((lin.input_matrix()[(0, 0)] - 1.0).abs() < 1e-15);
}

#[test]
fn operating_point_away_from_equilibrium_reports_the_residual() {
    let p = DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    };
    let point = p
        .linearize_at(&[0.2, 0.0], &[0.0])
        .unwrap_or_else(|e| panic!("{e}"));
    // f1 = −m g l1 sin θ1 at rest.
    assert!(
        (point.residual[0] + 9.81 * 0.2f64.sin()).abs() < 1e-14,
        "{}",
        point.residual
    );
    assert!(point.residual[1].abs() < 1e-15);
    assert!((point.model.stiffness()[(0, 0)] - 9.81 * 0.2f64.cos()).abs() < 1e-14);
    // At the equilibrium it reproduces linearize().
    let at_rest = p
        .linearize_at(&[0.0, 0.0], &[0.0])
        .unwrap_or_else(|e| panic!("{e}"));
    let lin = p.linearize().unwrap_or_else(|e| panic!("{e}"));
    assert!((at_rest.model.mass() - lin.mass()).amax() < 1e-15);
    assert!((at_rest.model.stiffness() - lin.stiffness()).amax() < 1e-15);
}

#[test]
fn singular_mass_matrix_names_the_coordinate() {
    let p = DegenerateMass {
        m: 1.0,
        j: 0.1,
        k: 1.0,
    };
    let q = [0.0, std::f64::consts::FRAC_PI_2];
    let err = p.accelerations(0.0, &q, &[0.1, 0.0], &[]);
    assert!(
        matches!(&err, Err(Error::SingularMassMatrix { coordinate, .. }) if coordinate == "x"),
        "{err:?}"
    );
    // Away from θ = π/2 it is fine.
    assert!(p.accelerations(0.0, &[0.0, 0.3], &[0.1, 0.0], &[]).is_ok());
}

#[test]
fn newton_that_cannot_converge_is_an_error() {
    let err = NoEquilibrium { m: 1.0, g: 9.81 }.equilibrium();
    assert!(matches!(err, Err(Error::NoConvergence { .. })), "{err:?}");
    let err = NoEquilibrium { m: 1.0, g: 9.81 }.linearize();
    assert!(matches!(err, Err(Error::NoConvergence { .. })), "{err:?}");
}

#[test]
fn non_finite_states_and_wrong_sizes_are_named() {
    let p = DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    };
    let err = p.accelerations(0.0, &[f64::NAN, 0.0], &[0.0, 0.0], &[0.0]);
    assert!(
        matches!(&err, Err(Error::NonFiniteValue { name, .. }) if name == "coordinate `theta1`"),
        "{err:?}"
    );
    let err = p.accelerations(0.0, &[0.0, 0.0], &[0.0, f64::INFINITY], &[0.0]);
    assert!(
        matches!(&err, Err(Error::NonFiniteValue { name, .. }) if name == "velocity `theta2`"),
        "{err:?}"
    );
    let err = p.accelerations(f64::NAN, &[0.0, 0.0], &[0.0, 0.0], &[0.0]);
    assert!(
        matches!(&err, Err(Error::NonFiniteValue { name, .. }) if name == "time `t`"),
        "{err:?}"
    );
    let err = p.accelerations(0.0, &[0.0], &[0.0, 0.0], &[0.0]);
    assert!(
        matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "coordinate vector q",
                ..
            })
        ),
        "{err:?}"
    );
    let err = p.accelerations(0.0, &[0.0, 0.0], &[0.0, 0.0], &[]);
    assert!(
        matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "input vector u",
                ..
            })
        ),
        "{err:?}"
    );
}
