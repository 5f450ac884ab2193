//! Errors of the modal, damping and state-space API: each is a value that names what failed.

use eom_core::Error;
use eom_core::numeric::{LinearModel, RayleighDamping};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};

fn chain() -> LinearModel {
    LinearModel::new(
        DMatrix::from_diagonal(&dvector![1.0, 1.0, 2.0]),
        dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0],
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn mass_not_positive_definite_names_the_coordinate() {
    let err = LinearModel::builder(
        dmatrix![1.0, 0.0, 0.0; 0.0, 2.0, 0.0; 0.0, 0.0, -1.0],
        DMatrix::identity(3, 3),
    )
    .coordinates(["x", "y", "theta"])
    .build();
    match err {
        Err(e @ Error::NotPositiveDefinite { matrix: "mass", .. }) => {
            assert!(
                matches!(&e, Error::NotPositiveDefinite { coordinate, .. } if coordinate == "theta")
            );
            assert!(
                e.to_string()
                    .contains("mass matrix is not positive definite"),
                "{e}"
            );
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
    // A dense, indefinite mass matrix: the second pivot fails.
    let err = LinearModel::new(dmatrix![1.0, 2.0; 2.0, 1.0], DMatrix::identity(2, 2));
    assert!(
        matches!(&err, Err(Error::NotPositiveDefinite { coordinate, .. }) if coordinate == "q2"),
        "{err:?}"
    );
}

#[test]
fn sizes_that_disagree() {
    let model = chain();
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    let short = dvector![1.0, 1.0];
    assert!(matches!(
        modes.participation_factors(&short),
        Err(Error::DimensionMismatch {
            matrix: "influence vector",
            expected: (3, 1),
            found: (2, 1)
        })
    ));
    assert!(matches!(
        model.rayleigh_quotient(&short),
        Err(Error::DimensionMismatch {
            matrix: "trial vector",
            ..
        })
    ));
    assert!(matches!(
        modes.damping_matrix(&short),
        Err(Error::DimensionMismatch {
            matrix: "damping ratio vector",
            ..
        })
    ));
    assert!(matches!(
        model.with_modal_damping(&dvector![0.1, 0.1, 0.1, 0.1]),
        Err(Error::DimensionMismatch { .. })
    ));
    let reduction = LinearModel::new(DMatrix::identity(2, 2), dmatrix![1.0, -1.0; -1.0, 1.0])
        .and_then(|m| m.rigid_body_reduction())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(
        reduction.expand(&short),
        Err(Error::DimensionMismatch {
            matrix: "reduced coordinate vector",
            ..
        })
    ));
    assert!(matches!(
        LinearModel::new(DMatrix::identity(3, 3), DMatrix::identity(2, 2)),
        Err(Error::DimensionMismatch {
            matrix: "stiffness",
            ..
        })
    ));
}

#[test]
fn non_finite_entries() {
    let model = chain();
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(
        model.rayleigh_quotient(&dvector![1.0, f64::NAN, 0.0]),
        Err(Error::NonFinite {
            matrix: "trial vector",
            row: 1,
            ..
        })
    ));
    assert!(matches!(
        modes.participation_factors(&dvector![1.0, 0.0, f64::INFINITY]),
        Err(Error::NonFinite {
            matrix: "influence vector",
            row: 2,
            ..
        })
    ));
    assert!(matches!(
        modes.damping_matrix(&dvector![0.0, f64::NAN, 0.0]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        LinearModel::new(
            dmatrix![1.0, 0.0; 0.0, f64::INFINITY],
            DMatrix::identity(2, 2)
        ),
        Err(Error::NonFinite {
            matrix: "mass",
            row: 1,
            col: 1,
            ..
        })
    ));
    assert!(matches!(
        RayleighDamping::from_two_modes((f64::INFINITY, 0.1), (2.0, 0.1)),
        Err(Error::NonFiniteValue { .. })
    ));
}

#[test]
fn no_convergence_when_the_reduced_problem_overflows() {
    // Finite inputs whose weighted stiffness L⁻¹ K L⁻ᵀ overflows to infinity: the eigensolver
    // cannot produce a finite decomposition, which is reported as NoConvergence instead of
    // NaN frequencies.
    let model = LinearModel::new(
        DMatrix::identity(2, 2) * 1e-300,
        dmatrix![2.0, -1.0; -1.0, 2.0] * 1e300,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let err = model.modes();
    assert!(
        matches!(
            err,
            Err(Error::NoConvergence {
                method: "symmetric eigensolver",
                ..
            })
        ),
        "{err:?}"
    );
    let err = model.complex_modes();
    assert!(
        matches!(
            err,
            Err(Error::NoConvergence {
                method: "non-symmetric eigensolver",
                ..
            })
        ),
        "{err:?}"
    );
    let message = model
        .modes()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("did not converge"), "{message}");
}

#[test]
fn zero_and_singular_inputs() {
    let model = chain();
    assert_eq!(
        model.rayleigh_quotient(&DVector::zeros(3)),
        Err(Error::ZeroVector {
            vector: "trial vector"
        })
    );
    let free = LinearModel::new(DMatrix::identity(2, 2), dmatrix![1.0, -1.0; -1.0, 1.0])
        .unwrap_or_else(|e| panic!("{e}"));
    let err = free.flexibility();
    assert!(
        matches!(
            err,
            Err(Error::SingularMatrix {
                matrix: "stiffness",
                ..
            })
        ),
        "{err:?}"
    );
    let message = err.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("rigid-body"), "{message}");
}

#[test]
fn unstable_equilibrium_is_reported_not_hidden() {
    // An inverted pendulum coupled to a stable one: K indefinite.
    let model = LinearModel::new(DMatrix::identity(2, 2), dmatrix![-1.0, 0.0; 0.0, 4.0])
        .unwrap_or_else(|e| panic!("{e}"));
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    assert!(!modes.is_stable());
    assert_eq!(modes.unstable_modes(), 1);
    assert!((modes.eigenvalues()[0] + 1.0).abs() < 1e-15);
    assert!(modes.natural_frequencies()[0].is_nan());
    assert!((modes.natural_frequencies()[1] - 2.0).abs() < 1e-15);
    assert!((modes.divergence_rates()[0] - 1.0).abs() < 1e-15);
    assert!(modes.divergence_rates()[1].abs() <= 0.0);
    assert_eq!(modes.rigid_body_modes(), 0);
    assert!(matches!(
        modes.damping_matrix(&dvector![0.1, 0.1]),
        Err(Error::InvalidArgument { .. })
    ));
    // The state matrix shows the same instability: a real eigenvalue +1.
    let complex = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
    assert!(
        complex
            .eigenvalues()
            .iter()
            .any(|l| (l.re - 1.0).abs() < 1e-12 && l.im == 0.0)
    );
}
