//! The calls of the numeric API as a user makes them: loads per input through B (and per
//! coordinate when asked), the modal loads and initial conditions, the FRF functions with one
//! signature, damping replaced in one call, the flexibility from K alone, and readable `Display`.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use eom_core::Error;
use eom_core::numeric::{
    FrfKind, LinearModel, Load, ModalSuperposition, RayleighDamping, flexibility,
    frf_complex_modes, frf_direct, frf_modal,
};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};

/// A 3-mass chain on springs to ground, C = 0.05 M + 0.02 K, two inputs: a force on mass 1 and
/// a pair of opposite forces on masses 2 and 3.
fn chain() -> LinearModel {
    let m = DMatrix::from_diagonal(&dvector![1.0, 1.0, 2.0]);
    let k = dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0];
    LinearModel::builder(m.clone(), k.clone())
        .damping(&m * 0.05 + &k * 0.02)
        .input_matrix(dmatrix![1.0, 0.0; 0.0, 1.0; 0.0, -1.0])
        .coordinates(["x1", "x2", "x3"])
        .inputs(["f", "pair"])
        .build()
        .unwrap()
}

#[test]
fn loads_go_through_the_input_matrix() {
    let model = chain();
    let modal = ModalSuperposition::new(&model).unwrap();
    let times = [0.0, 0.7, 2.0, 9.0];
    let u = [0.4, -1.5];
    let force: Vec<f64> = (model.input_matrix() * DVector::from_column_slice(&u))
        .iter()
        .copied()
        .collect();
    for (by_input, by_force) in [
        (Load::step(u), Load::step(force.clone()).on_coordinates()),
        (Load::ramp(u), Load::ramp(force.clone()).on_coordinates()),
        (
            Load::harmonic(u, 1.3, 0.2).starting_at(0.5),
            Load::harmonic(force.clone(), 1.3, 0.2)
                .starting_at(0.5)
                .on_coordinates(),
        ),
    ] {
        let a = modal
            .response(&[0.0; 3], &[0.0; 3], &[by_input], &times)
            .unwrap();
        let b = modal
            .response(&[0.0; 3], &[0.0; 3], &[by_force], &times)
            .unwrap();
        for (p, q) in a.displacements.iter().zip(&b.displacements) {
            for (x, y) in p.iter().zip(q) {
                close(*x, *y, 1e-14, "per input vs B u per coordinate");
            }
        }
    }
    // The per-input amplitudes must match the inputs, the per-coordinate ones the coordinates.
    assert!(matches!(
        modal.response(&[0.0; 3], &[0.0; 3], &[Load::step(force.clone())], &times),
        Err(Error::DimensionMismatch {
            matrix: "load vector",
            expected: (2, 1),
            ..
        })
    ));
    assert!(matches!(
        modal.response(
            &[0.0; 3],
            &[0.0; 3],
            &[Load::step(u).on_coordinates()],
            &times
        ),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn modal_loads_and_initial_conditions() {
    let model = chain();
    let modal = ModalSuperposition::new(&model).unwrap();
    let u = modal.mode_shapes().clone();
    let b = model.input_matrix();
    close_matrix(
        modal.modal_input_matrix(),
        &(u.transpose() * b),
        1e-15,
        "UᵀB",
    );
    let p = modal.modal_load(&Load::step([2.0, 1.0])).unwrap();
    let expected = u.transpose() * b * dvector![2.0, 1.0];
    for r in 0..3 {
        close(p[r], expected[r], 1e-15, "Uᵀ B a");
    }
    let p = modal
        .modal_load(&Load::step([1.0, 0.0, 3.0]).on_coordinates())
        .unwrap();
    let expected = modal
        .modes()
        .modal_forces(&dvector![1.0, 0.0, 3.0])
        .unwrap();
    for r in 0..3 {
        close(p[r], expected[r], 0.0, "Uᵀ F");
    }
    // η(0) = Uᵀ M q(0) inverts q = U η, and the response starts there.
    let (q0, dq0) = ([1.0, -2.0, 0.5], [0.0, 0.3, 0.0]);
    let (eta0, deta0) = modal.modal_initial_conditions(&q0, &dq0).unwrap();
    let back = &u * &eta0;
    for i in 0..3 {
        close(back[i], q0[i], 1e-14, "U η(0) = q(0)");
    }
    let eta = modal
        .modes()
        .modal_coordinates(&DVector::from_column_slice(&dq0))
        .unwrap();
    for r in 0..3 {
        close(eta[r], deta0[r], 1e-15, "η̇(0) = Uᵀ M q̇(0)");
    }
    let response = modal.response(&q0, &dq0, &[], &[0.0]).unwrap();
    let principal = &response.modal.as_ref().unwrap().principal[0];
    for r in 0..3 {
        close(principal[r], eta0[r], 1e-15, "η at t = 0");
    }
    assert!(matches!(
        modal.modal_initial_conditions(&[1.0], &dq0),
        Err(Error::DimensionMismatch {
            matrix: "initial displacement",
            ..
        })
    ));
}

#[test]
fn the_three_frf_functions_take_the_same_arguments() {
    let model = chain();
    let omegas = [0.1, 0.9, 1.7, 3.0];
    let direct = frf_direct(&model, &omegas, FrfKind::Mobility).unwrap();
    let modal = frf_modal(&model, &omegas, FrfKind::Mobility).unwrap();
    let complex = frf_complex_modes(&model, &omegas, FrfKind::Mobility).unwrap();
    let reused = ModalSuperposition::new(&model)
        .unwrap()
        .frequency_response(&omegas, FrfKind::Mobility)
        .unwrap();
    for other in [&modal, &complex, &reused] {
        assert_eq!(other.inputs, ["f", "pair"]);
        assert_eq!(other.coordinates, ["x1", "x2", "x3"]);
        for k in 0..omegas.len() {
            for i in 0..3 {
                for j in 0..2 {
                    assert!(within_relative(
                        other.entry(k, i, j),
                        direct.entry(k, i, j),
                        1e-10
                    ));
                }
            }
        }
    }
}

#[test]
fn damping_is_replaced_in_one_call() {
    let model = chain();
    let c = dmatrix![0.3, -0.1, 0.0; -0.1, 0.2, 0.0; 0.0, 0.0, 0.1];
    let damped = model.with_damping(c.clone()).unwrap();
    close_matrix(damped.damping(), &c, 0.0, "C");
    assert_eq!(damped.mass(), model.mass());
    assert_eq!(damped.stiffness(), model.stiffness());
    assert_eq!(damped.input_matrix(), model.input_matrix());
    assert_eq!(damped.coordinates(), model.coordinates());
    assert_eq!(damped.inputs(), model.inputs());
    assert!(matches!(
        model.with_damping(dmatrix![1.0, 2.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0]),
        Err(Error::NotSymmetric {
            matrix: "damping",
            ..
        })
    ));
    assert!(matches!(
        model.with_damping(DMatrix::identity(2, 2)),
        Err(Error::DimensionMismatch {
            matrix: "damping",
            ..
        })
    ));
    // Rayleigh from two (ω, ζ) pairs, in one call.
    let rayleigh = RayleighDamping::from_two_modes((0.5, 0.02), (2.0, 0.05)).unwrap();
    let damped = model.with_rayleigh_damping(rayleigh).unwrap();
    let expected = model.mass() * rayleigh.alpha + model.stiffness() * rayleigh.beta;
    close_matrix(damped.damping(), &expected, 0.0, "αM + βK");
    let ratios = damped.modal_damping().unwrap().damping_ratios();
    let w = damped.modes().unwrap().natural_frequencies();
    for r in 0..3 {
        close_relative(ratios[r], rayleigh.damping_ratio(w[r]), 1e-10, "ζ(ω_r)");
    }
    assert!(matches!(
        model.with_rayleigh_damping(RayleighDamping {
            alpha: f64::NAN,
            beta: 0.0
        }),
        Err(Error::NonFiniteValue { .. })
    ));
    // Modal damping replaces C the same way.
    let modal = model
        .with_modal_damping(&dvector![0.01, 0.02, 0.03])
        .unwrap();
    let zeta = modal.modal_damping().unwrap().damping_ratios();
    close(zeta[1], 0.02, 1e-12, "ζ₂");
    assert_eq!(modal.inputs(), model.inputs());
}

#[test]
fn flexibility_needs_only_the_stiffness() {
    let k = dmatrix![3.0, -2.0; -2.0, 2.0];
    let a = flexibility(&k).unwrap();
    close_matrix(&(&a * &k), &DMatrix::identity(2, 2), 1e-15, "A K = I");
    assert!(matches!(
        flexibility(&dmatrix![1.0, 2.0; 0.0, 1.0]),
        Err(Error::NotSymmetric { .. })
    ));
    assert!(matches!(
        flexibility(&DMatrix::identity(2, 3)),
        Err(Error::NotSquare { .. })
    ));
    assert!(matches!(
        flexibility(&dmatrix![1.0, -1.0; -1.0, 1.0]),
        Err(Error::SingularMatrix { .. })
    ));
}

#[test]
fn models_and_modes_print_readably() {
    let model = chain();
    let text = model.to_string();
    assert!(!text.contains("VecStorage"), "{text}");
    assert!(
        text.starts_with("LinearModel: 3 coordinates (x1, x2, x3), 2 inputs (f, pair)"),
        "{text}"
    );
    assert!(text.contains("G = 0") && text.contains("H = 0"), "{text}");
    assert!(text.contains("pair") && text.contains("0.09"), "{text}");
    let modes = model.modes().unwrap();
    let text = format!("{modes:.4}");
    assert!(
        text.starts_with("Modes: 3 of 3 coordinates (x1, x2, x3), 0 rigid-body, 0 unstable"),
        "{text}"
    );
    // ω₁ = 0.3730873 to 4 digits.
    assert!(text.contains("0.3731"), "{text}");
    assert!(text.contains("mode 3"), "{text}");
    let complex = model.complex_modes().unwrap();
    let text = complex.to_string();
    assert!(text.starts_with("Complex modes: 6 eigenvalues"), "{text}");
    assert!(!text.contains("VecStorage"), "{text}");
    println!("{model}\n{modes}\n{complex}");
}
