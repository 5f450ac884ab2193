//! The linearized matrices of the test models, symbolic and numeric, against hand derivations
//! (reference cases MEIR-DP-LAGRANGE, MEIR-3DOF-EIG, MEIR-TORSION-RBM).

mod models;

use eom::nalgebra::{DMatrix, dmatrix};
use eom::{Error, Lagrangian, LinearModel};
use models::*;

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> bool {
    a.shape() == b.shape()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
}

fn linearize<M: Lagrangian>(m: &M) -> LinearModel {
    m.linearize().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn double_pendulum_matches_the_slides() {
    let dp = DoublePendulum {
        m: 2.0,
        l1: 0.5,
        l2: 1.2,
        g: 9.81,
    };
    let lin = linearize(&dp);
    let (m, l1, l2, g) = (dp.m, dp.l1, dp.l2, dp.g);
    let mass = dmatrix![m * l1 * l1, m * l1 * l2 / 2.0; m * l1 * l2 / 2.0, m * l2 * l2 / 3.0];
    let stiffness = dmatrix![m * g * l1, 0.0; 0.0, m * g * l2 / 2.0];
    assert!(close(lin.mass(), &mass, 1e-15), "{}", lin.mass());
    assert!(
        close(lin.stiffness(), &stiffness, 1e-15),
        "{}",
        lin.stiffness()
    );
    assert!(close(lin.input_matrix(), &dmatrix![l1; l2], 1e-15));
    assert!(lin.is_undamped());
    assert_eq!(lin.coordinates(), ["theta1", "theta2"]);
    assert_eq!(lin.inputs(), ["f"]);
    assert_eq!(DoublePendulum::DOF, 2);
    assert_eq!(DoublePendulum::PARAMETERS, ["m", "l1", "l2", "g"]);
}

#[test]
fn double_pendulum_frequencies_for_equal_lengths() {
    // the reference cases: m = 1, g = 9.81, L1 = L2 = 1 gives ω² = [6.2892014, 91.8107986]; check
    // det(K − ω² M) = 0 at both from the generated matrices.
    let lin = linearize(&DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    });
    for w2 in [6.289_201_4, 91.810_798_6] {
        let d = (lin.stiffness() - lin.mass() * w2).determinant();
        let scale = lin.stiffness().determinant();
        assert!((d / scale).abs() < 1e-7, "det = {d} at ω² = {w2}");
    }
}

#[test]
fn chain_written_as_springs_gives_the_slide_matrices() {
    let lin = linearize(&Chain3 { m: 1.5, k: 4.0 });
    assert!(close(
        lin.mass(),
        &(dmatrix![1.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 2.0] * 1.5),
        1e-15
    ));
    assert!(close(
        lin.stiffness(),
        &(dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0] * 4.0),
        1e-15
    ));
}

#[test]
fn torsional_free_free_system() {
    let lin = linearize(&Torsion3 {
        i1: 1.0,
        i2: 2.0,
        i3: 3.0,
        k1: 1.0,
        k2: 2.0,
    });
    assert!(close(
        lin.mass(),
        &DMatrix::from_diagonal(&eom::nalgebra::dvector![1.0, 2.0, 3.0]),
        1e-15
    ));
    assert!(close(
        lin.stiffness(),
        &dmatrix![1.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0],
        1e-15
    ));
    // The rigid-body mode: K [1, 1, 1] = 0.
    let ones = eom::nalgebra::dvector![1.0, 1.0, 1.0];
    assert!((lin.stiffness() * ones).amax() < 1e-15);
}

#[test]
fn rotating_frame_is_gyroscopic_and_softened() {
    let (m, omega, kx, ky) = (2.0, 0.7, 5.0, 9.0);
    let lin = linearize(&RotatingFrame { m, omega, kx, ky });
    assert!(
        close(
            lin.gyroscopic(),
            &dmatrix![0.0, -2.0 * m * omega; 2.0 * m * omega, 0.0],
            1e-15
        ),
        "{}",
        lin.gyroscopic()
    );
    assert!(
        close(
            lin.stiffness(),
            &dmatrix![kx - m * omega * omega, 0.0; 0.0, ky - m * omega * omega],
            1e-15
        ),
        "{}",
        lin.stiffness()
    );
    assert!(close(lin.damping(), &DMatrix::zeros(2, 2), 0.0));
    assert!(close(lin.mass(), &(DMatrix::identity(2, 2) * m), 1e-15));
}

#[test]
fn upright_pendulum_has_negative_stiffness() {
    let (m, l, g) = (1.5, 0.8, 9.81);
    let lin = linearize(&InvertedPendulum { m, l, g });
    assert!(
        close(lin.stiffness(), &dmatrix![-m * g * l], 1e-15),
        "{}",
        lin.stiffness()
    );
    assert!(close(lin.mass(), &dmatrix![m * l * l], 1e-15));
}

#[test]
fn hanging_spring_linearizes_at_its_static_deflection() {
    let hs = HangingSpring {
        m: 2.0,
        k: 50.0,
        g: 9.81,
        c: 0.3,
    };
    assert!(
        (hs.equilibrium().unwrap_or_else(|e| panic!("{e}"))[0] - 2.0 * 9.81 / 50.0).abs() < 1e-15
    );
    let lin = linearize(&hs);
    assert!(close(lin.stiffness(), &dmatrix![50.0], 1e-15));
    assert!(close(lin.damping(), &dmatrix![0.3], 1e-15));
    // Base excitation through the spring: B = k.
    assert!(close(lin.input_matrix(), &dmatrix![50.0], 1e-15));
}

#[test]
fn a_wrong_equilibrium_is_an_error_naming_the_coordinate() {
    let err = WrongEquilibrium {
        m: 2.0,
        k: 50.0,
        g: 9.81,
    }
    .linearize();
    match err {
        Err(Error::NotAnEquilibrium {
            coordinate,
            residual,
            ..
        }) => {
            assert_eq!(coordinate, "x");
            // f = −k x + m g at x = 2 m g / k is −m g.
            assert!((residual + 2.0 * 9.81).abs() < 1e-12, "{residual}");
        }
        other => panic!("expected NotAnEquilibrium, got {other:?}"),
    }
}

#[test]
fn follower_force_is_circulatory() {
    let lin = linearize(&FollowerForce {
        m: 1.0,
        k: 3.0,
        p: 0.4,
    });
    // f1 = −k q1 + p q2, so K + H = [[k, −p], [0, k]]: K = [[k, −p/2], [−p/2, k]], H = [[0, −p/2], [p/2, 0]].
    assert!(close(
        lin.stiffness(),
        &dmatrix![3.0, -0.2; -0.2, 3.0],
        1e-15
    ));
    assert!(close(
        lin.circulatory(),
        &dmatrix![0.0, -0.2; 0.2, 0.0],
        1e-15
    ));
}

#[test]
fn non_finite_parameters_are_named() {
    let err = Chain3 {
        m: f64::NAN,
        k: 1.0,
    }
    .linearize();
    assert!(
        matches!(&err, Err(Error::NonFiniteValue { name, .. }) if name.contains('m')),
        "{err:?}"
    );
}
