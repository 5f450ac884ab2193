//! Runtime errors of derived models: each names what failed, and reads as a sentence.

mod models;

use eom::{DormandPrince, Error, Lagrangian, RuntimeModel, simulate};
use models::*;

#[test]
fn a_kinetic_energy_missing_a_velocity_is_named_at_linearization() {
    let err = MissingVelocity { m: 1.0, k: 1.0 }.linearize();
    match &err {
        Err(
            e @ Error::NotPositiveDefinite {
                matrix: "mass",
                coordinate,
                ..
            },
        ) => {
            assert_eq!(coordinate, "y");
            let text = e.to_string();
            assert!(
                text.contains("`y`") && text.contains("does the kinetic energy miss that velocity"),
                "{text}"
            );
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
    // And in the nonlinear equations, at any configuration.
    let err = MissingVelocity { m: 1.0, k: 1.0 }.accelerations(0.0, &[0.1, 0.2], &[0.0, 0.0], &[]);
    assert!(
        matches!(&err, Err(Error::SingularMassMatrix { coordinate, .. }) if coordinate == "y"),
        "{err:?}"
    );
}

#[test]
fn every_runtime_error_of_a_derived_model_reads_as_a_sentence() {
    let errors: Vec<Error> = vec![
        WrongEquilibrium {
            m: 2.0,
            k: 50.0,
            g: 9.81,
        }
        .linearize()
        .err(),
        Chain3 {
            m: f64::INFINITY,
            k: 1.0,
        }
        .linearize()
        .err(),
        NoEquilibrium { m: 1.0, g: 9.81 }.equilibrium().err(),
        DegenerateMass {
            m: 1.0,
            j: 0.1,
            k: 1.0,
        }
        .accelerations(0.0, &[0.0, std::f64::consts::FRAC_PI_2], &[0.0, 0.0], &[])
        .err(),
        DoublePendulum {
            m: 1.0,
            l1: 1.0,
            l2: 1.0,
            g: 9.81,
        }
        .energy(&[0.0], &[0.0, 0.0])
        .err(),
        simulate(
            &DoublePendulum {
                m: 1.0,
                l1: 1.0,
                l2: 1.0,
                g: 9.81,
            },
            &DormandPrince::new().max_steps(3),
            &[0.5, 0.0],
            &[0.0, 0.0],
            &[0.0, 10.0],
            |_, u| u[0] = 0.0,
        )
        .err(),
    ]
    .into_iter()
    .map(|e| e.unwrap_or_else(|| panic!("an expected error did not happen")))
    .collect();
    let expected = [
        "the declared equilibrium is not an equilibrium: the generalized force on `x`",
        "parameter `m` is inf; it must be finite",
        "Newton's method for the equilibrium",
        "the mass matrix is singular at q = [0.0, 1.5707963267948966]: no acceleration can be found for `x`",
        "the coordinate vector q must be 2×1 to match the model, but it is 1×1",
        "the integrator used its budget of 3 steps",
    ];
    for (e, start) in errors.iter().zip(expected) {
        let text = e.to_string();
        assert!(text.contains(start), "{text:?} should contain {start:?}");
        // A sentence: no Debug formatting of the enum leaks into it.
        assert!(!text.contains('{') && !text.contains("Error::"), "{text}");
        // And the type is a std::error::Error.
        let _: &dyn std::error::Error = e;
    }
}

#[test]
fn a_kinetic_energy_beyond_quadratic_in_the_velocities_is_an_error() {
    // M = ∂²T/∂q̇² = m + 12 a q̇²: no mass matrix M(q) exists. The macro rejects the same text at
    // the term at fault, `dot(x).powi(4)` (tests/ui/energy/kinetic_not_quadratic.rs), with the
    // same sentence; column 58 is where that term starts.
    let text = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2) + a * dot(x).powi(4), potential = k / 2.0 * x.powi(2)";
    match RuntimeModel::new(text, &["m", "a", "k"]) {
        // Like every derivation error at run time, the sentence ends with the text it is about.
        Err(Error::Derivation { message }) => assert_eq!(
            message,
            "the kinetic energy must be at most quadratic in the velocities (T = ½ q̇ᵀ M(q) q̇ + terms linear in q̇ + terms free of q̇), but its mass matrix M = ∂²T/∂q̇∂q̇ depends on `dot(x)` (at `dot (x) . powi (4)`, line 1, column 58)"
        ),
        other => panic!("expected an error naming `dot(x)`, got {other:?}"),
    }
    // The second velocity of two, through a cubic term.
    let text = "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)) + a * x * dot(y).powi(3)";
    let err = RuntimeModel::new(text, &["m", "a"])
        .err()
        .map(|e| e.to_string());
    assert!(
        err.as_deref()
            .is_some_and(|e| e.contains("depends on `dot(y)` (at `")),
        "{err:?}"
    );
    // Terms linear in the velocities (gyroscopic) and free of them (centrifugal) are fine.
    let text = "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)) + a * (x * dot(y) - y * dot(x)) + a * x.powi(2)";
    assert!(RuntimeModel::new(text, &["m", "a"]).is_ok());
}
