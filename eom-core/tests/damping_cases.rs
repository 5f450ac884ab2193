//! Reference cases (docs/reference_cases.md) for damping and complex modes: MEIR-PROPDAMP, MEIR-EX712
//! (eigen and biorthogonality parts), HATCH12-TDOF-Z002 (modal damping matrix, state
//! eigenvalues). Expected values are the reference numbers or closed forms computed here.

// Index loops mirror the subscripts of the formulas.
// The 20-digit reference eigenvalues are kept as printed (f64 rounds them).
#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

mod common;

use common::*;
use eom_core::Error;
use eom_core::numeric::{LinearModel, Output, RayleighDamping};
use nalgebra::{Complex, DMatrix, DVector, dmatrix, dvector};

/// ω² of MEIR-3DOF-EIG (k = m = 1): roots of λ³ − 6λ² + 8λ − 1, by the trigonometric formula.
fn chain_3dof_eigenvalues() -> [f64; 3] {
    let a = 2.0 * (4.0_f64 / 3.0).sqrt();
    let (p, q) = (-4.0_f64, -1.0_f64);
    let phi = ((3.0 * q / (2.0 * p)) * (3.0_f64 / 4.0).sqrt()).acos() / 3.0;
    let mut roots: Vec<f64> = (0..3)
        .map(|k| 2.0 + a * (phi - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos())
        .collect();
    roots.sort_by(f64::total_cmp);
    [roots[0], roots[1], roots[2]]
}

fn build(m: DMatrix<f64>, c: DMatrix<f64>, k: DMatrix<f64>) -> LinearModel {
    LinearModel::builder(m, k)
        .damping(c)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn meir_propdamp_rayleigh_damping_on_the_3dof_chain() {
    let (alpha, beta) = (0.05, 0.02);
    let undamped = LinearModel::new(
        DMatrix::from_diagonal(&dvector![1.0, 1.0, 2.0]),
        dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rayleigh = RayleighDamping { alpha, beta };
    let c = rayleigh.damping_matrix(&undamped);
    close_matrix(
        &c,
        &dmatrix![0.09, -0.02, 0.0; -0.02, 0.11, -0.04; 0.0, -0.04, 0.14],
        1e-15,
        "C = αM + βK",
    );
    let model = undamped
        .with_rayleigh_damping(rayleigh)
        .unwrap_or_else(|e| panic!("{e}"));
    close_matrix(
        model.damping(),
        &c,
        0.0,
        "with_rayleigh_damping sets C = αM + βK",
    );
    assert!(
        model
            .is_proportionally_damped()
            .unwrap_or_else(|e| panic!("{e}"))
    );
    let modal = model.modal_damping().unwrap_or_else(|e| panic!("{e}"));
    assert!(modal.is_proportional());
    let w2 = chain_3dof_eigenvalues();
    let ucu = modal.modal_damping_matrix();
    let zeta = modal.damping_ratios();
    for r in 0..3 {
        let w = w2[r].sqrt();
        close_relative(
            ucu[(r, r)],
            alpha + beta * w2[r],
            1e-9,
            "diag UᵀCU = α + βω²",
        );
        close_relative(zeta[r], (alpha / w + beta * w) / 2.0, 1e-9, "ζ_r");
        close_relative(rayleigh.damping_ratio(w), zeta[r], 1e-9, "ζ(ω_r)");
        for s in 0..3 {
            if s != r {
                close(ucu[(r, s)], 0.0, 1e-14, "off-diagonal UᵀCU");
            }
        }
    }
    // State eigenvalues −ζω ± iω√(1 − ζ²), ascending |λ| = ω, positive imaginary part first.
    let modes = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
    for r in 0..3 {
        let w = w2[r].sqrt();
        let z = (alpha / w + beta * w) / 2.0;
        let (re, im) = (-z * w, w * (1.0 - z * z).sqrt());
        for (k, sign) in [(2 * r, 1.0), (2 * r + 1, -1.0)] {
            let lambda = modes.eigenvalues()[k];
            close_relative(lambda.re, re, 1e-9, "Re λ");
            close_relative(lambda.im, sign * im, 1e-9, "Im λ");
            close_relative(modes.natural_frequencies()[k], w, 1e-9, "|λ|");
            close_relative(modes.damping_ratios()[k], z, 1e-9, "ζ from λ");
            close_relative(modes.damped_frequencies()[k], sign * im, 1e-9, "ω_d");
        }
    }
    // α, β back from two (ω, ζ) pairs.
    let (w1, w3) = (w2[0].sqrt(), w2[2].sqrt());
    let fitted = RayleighDamping::from_two_modes(
        (w1, rayleigh.damping_ratio(w1)),
        (w3, rayleigh.damping_ratio(w3)),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    close_relative(fitted.alpha, alpha, 1e-12, "α");
    close_relative(fitted.beta, beta, 1e-12, "β");
}

#[test]
fn rayleigh_from_two_modes_rejects_bad_pairs() {
    assert!(matches!(
        RayleighDamping::from_two_modes((1.0, 0.02), (1.0, 0.05)),
        Err(Error::InvalidArgument {
            argument: "ω₂", ..
        })
    ));
    assert!(matches!(
        RayleighDamping::from_two_modes((-1.0, 0.02), (2.0, 0.05)),
        Err(Error::InvalidArgument {
            argument: "ω₁", ..
        })
    ));
    assert!(matches!(
        RayleighDamping::from_two_modes((1.0, f64::NAN), (2.0, 0.05)),
        Err(Error::NonFiniteValue { .. })
    ));
    // Closed form against a direct solve: ζ_i = α/(2ω_i) + βω_i/2.
    let r =
        RayleighDamping::from_two_modes((2.0, 0.03), (7.0, 0.05)).unwrap_or_else(|e| panic!("{e}"));
    close(r.damping_ratio(2.0), 0.03, 1e-15, "ζ1");
    close(r.damping_ratio(7.0), 0.05, 1e-15, "ζ2");
}

fn ex712() -> LinearModel {
    LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 2.0], dmatrix![5.0, -4.0; -4.0, 4.0])
        .damping(dmatrix![1.6, -0.8; -0.8, 0.8])
        .input_matrix(DMatrix::identity(2, 2))
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn meir_ex712_state_space_and_complex_modes() {
    let model = ex712();
    assert!(
        !model
            .is_proportionally_damped()
            .unwrap_or_else(|e| panic!("{e}"))
    );
    // C M⁻¹ K = [[9.6, −8], [−5.6, 4.8]] is not symmetric: relative defect well above tolerance.
    let cmk = model.damping()
        * model.mass().clone().try_inverse().unwrap_or_default()
        * model.stiffness();
    close_matrix(&cmk, &dmatrix![9.6, -8.0; -5.6, 4.8], 1e-14, "C M⁻¹ K");
    assert!(
        model
            .proportional_damping_defect()
            .unwrap_or_else(|e| panic!("{e}"))
            > 0.1
    );
    let ss = model.state_space().unwrap_or_else(|e| panic!("{e}"));
    let a = dmatrix![
        0.0, 0.0, 1.0, 0.0;
        0.0, 0.0, 0.0, 1.0;
        -5.0, 4.0, -1.6, 0.8;
        2.0, -2.0, 0.4, -0.4
    ];
    close_matrix(ss.a(), &a, 1e-15, "A");
    close_matrix(
        ss.b(),
        &dmatrix![0.0, 0.0; 0.0, 0.0; 1.0, 0.0; 0.0, 0.5],
        1e-15,
        "B",
    );
    close_matrix(
        ss.c(),
        &dmatrix![1.0, 0.0, 0.0, 0.0; 0.0, 1.0, 0.0, 0.0],
        0.0,
        "C",
    );
    assert_eq!(ss.d().shape(), (2, 2));
    let modes = ss.complex_modes().unwrap_or_else(|e| panic!("{e}"));
    // 20-digit reference eigenvalues, ascending |λ|, positive imaginary part first.
    let expected = [
        Complex::new(-0.110_403_617_478_488_407_19, 0.538_224_562_849_862_464_03),
        Complex::new(-0.110_403_617_478_488_407_19, -0.538_224_562_849_862_464_03),
        Complex::new(-0.889_596_382_521_511_592_81, 2.415_343_661_364_314_098_5),
        Complex::new(-0.889_596_382_521_511_592_81, -2.415_343_661_364_314_098_5),
    ];
    for (k, e) in expected.iter().enumerate() {
        let gap = (modes.eigenvalues()[k] - e).norm();
        assert!(
            gap <= 1e-12,
            "λ{k}: {} vs {e} (gap {gap:e})",
            modes.eigenvalues()[k]
        );
    }
    let w = modes.natural_frequencies();
    let zeta = modes.damping_ratios();
    close(w[0], 0.5494312, 1e-7, "|λ| slow");
    close(w[2], 2.5739593, 1e-7, "|λ| fast");
    close(zeta[0], 0.20094166, 1e-8, "ζ slow");
    close(zeta[2], 0.345614, 1e-6, "ζ fast");
    // det(sI − A) = s⁴ + 2s³ + 7.32s² + 2s + 2: expand ∏(s − λ_k).
    let mut poly = vec![Complex::new(1.0, 0.0)];
    for lambda in modes.eigenvalues().iter() {
        let mut next = vec![Complex::new(0.0, 0.0); poly.len() + 1];
        for (i, c) in poly.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * lambda;
        }
        poly = next;
    }
    for (c, e) in poly.iter().zip([1.0, 2.0, 7.32, 2.0, 2.0]) {
        close(c.re, e, 1e-12, "characteristic polynomial coefficient");
        close(c.im, 0.0, 1e-12, "imaginary part of a coefficient");
    }
    // Biorthonormality and diagonalization.
    let x = modes.right_eigenvectors();
    let y = modes.left_eigenvectors();
    let ac = a.map(|v| Complex::new(v, 0.0));
    let lambda = DMatrix::from_diagonal(modes.eigenvalues());
    close_complex_matrix(
        &(y.transpose() * x),
        &DMatrix::identity(4, 4),
        1e-12,
        "Yᵀ X = I",
    );
    close_complex_matrix(&(y.transpose() * &ac * x), &lambda, 1e-12, "Yᵀ A X = Λ");
    close_complex_matrix(&(&ac * x), &(x * &lambda), 1e-12, "A X = X Λ");
    close_complex_matrix(&(x * &lambda * y.transpose()), &ac, 1e-12, "A = X Λ Yᵀ");
    // Conjugate pairs: the partner vectors are exact conjugates.
    for k in [0, 2] {
        assert_eq!(x.column(k + 1), x.column(k).map(|z| z.conj()));
    }
    // Unit right vectors.
    for k in 0..4 {
        close(x.column(k).norm(), 1.0, 1e-14, "‖x‖");
    }
}

#[test]
fn output_selection_of_displacements_and_velocities() {
    let model = ex712();
    let ss = model
        .state_space_with_outputs(&[Output::Velocity(1), Output::Displacement(0)])
        .unwrap_or_else(|e| panic!("{e}"));
    close_matrix(
        ss.c(),
        &dmatrix![0.0, 0.0, 0.0, 1.0; 1.0, 0.0, 0.0, 0.0],
        0.0,
        "C",
    );
    assert_eq!(ss.states(), ["q1", "q2", "dot(q1)", "dot(q2)"]);
    assert_eq!(ss.order(), 4);
    let err = model.state_space_with_outputs(&[Output::Velocity(2)]);
    assert!(matches!(err, Err(Error::InvalidArgument { .. })), "{err:?}");
}

#[test]
fn hatch12_tdof_z002_modal_damping_and_rigid_body_defect() {
    let model = LinearModel::new(
        DMatrix::identity(3, 3),
        dmatrix![1.0, -1.0, 0.0; -1.0, 2.0, -1.0; 0.0, -1.0, 1.0],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let zeta = 0.02;
    let damped = model
        .with_modal_damping(&dvector![0.0, zeta, zeta])
        .unwrap_or_else(|e| panic!("{e}"));
    close_matrix(
        damped.damping(),
        &dmatrix![
            0.0315470, -0.0230940, -0.0084530;
            -0.0230940, 0.0461880, -0.0230940;
            -0.0084530, -0.0230940, 0.0315470
        ],
        1e-7,
        "C = M xn diag(0, 2ζω2, 2ζω3) xnᵀ M (reference digits)",
    );
    // Closed form: xn columns of Hatch eq. 9.2.
    let (s2, s3, s6) = (2.0_f64.sqrt(), 3.0_f64.sqrt(), 6.0_f64.sqrt());
    let u2 = dvector![1.0 / s2, 0.0, -1.0 / s2];
    let u3 = dvector![1.0 / s6, -2.0 / s6, 1.0 / s6];
    let exact = &u2 * u2.transpose() * (2.0 * zeta) + &u3 * u3.transpose() * (2.0 * zeta * s3);
    close_matrix(damped.damping(), &exact, 1e-14, "C (closed form)");
    // The rigid-body mode is undamped: A has a Jordan block at 0.
    match damped.complex_modes() {
        Err(Error::DefectiveStateMatrix {
            rigid_body_modes,
            real,
            ..
        }) => {
            assert_eq!(rigid_body_modes, 1);
            assert!(real.abs() < 1e-6);
        }
        other => panic!("expected a defective state matrix, got {other:?}"),
    }
    // Removing the rigid-body mode leaves the damped elastic modes:
    // −ζω ± iω√(1 − ζ²) with ω = 1, √3.
    let reduced = damped
        .rigid_body_reduction()
        .unwrap_or_else(|e| panic!("{e}"));
    let modes = reduced
        .model()
        .complex_modes()
        .unwrap_or_else(|e| panic!("{e}"));
    let expected = [(-0.02, 0.99979998), (-0.03464102, 1.73170436)];
    for (r, (re, im)) in expected.iter().enumerate() {
        let w = if r == 0 { 1.0 } else { s3 };
        for (k, sign) in [(2 * r, 1.0), (2 * r + 1, -1.0)] {
            let lambda = modes.eigenvalues()[k];
            close(lambda.re, *re, 1e-8, "Re λ (reference digits)");
            close(lambda.im, sign * im, 1e-8, "Im λ (reference digits)");
            close(lambda.re, -zeta * w, 1e-12, "Re λ = −ζω");
            close(
                lambda.im,
                sign * w * (1.0 - zeta * zeta).sqrt(),
                1e-12,
                "Im λ = ±ω√(1−ζ²)",
            );
        }
    }
}

#[test]
fn critically_damped_mode_is_reported_as_defective() {
    // m = k = 1, c = 2: λ = −1 twice with one eigenvector.
    let model = build(dmatrix![1.0], dmatrix![2.0], dmatrix![1.0]);
    match model.complex_modes() {
        Err(
            e @ Error::DefectiveStateMatrix {
                rigid_body_modes: 0,
                ..
            },
        ) => {
            assert!(e.to_string().contains("critically damped"), "{e}");
        }
        other => panic!("expected a defective state matrix, got {other:?}"),
    }
    // Slightly under- and over-damped are fine.
    for c in [1.9, 2.1] {
        let model = build(dmatrix![1.0], dmatrix![c], dmatrix![1.0]);
        let modes = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
        let product = modes.eigenvalues()[0] * modes.eigenvalues()[1];
        close(product.re, 1.0, 1e-12, "λ1 λ2 = k/m");
        close(
            (modes.eigenvalues()[0] + modes.eigenvalues()[1]).re,
            -c,
            1e-12,
            "λ1 + λ2 = −c/m",
        );
    }
}

#[test]
fn repeated_damped_modes_are_biorthonormalized() {
    // Two identical, uncoupled damped oscillators: every eigenvalue is double (semisimple).
    let model = build(
        DMatrix::identity(2, 2),
        DMatrix::identity(2, 2) * 0.1,
        DMatrix::identity(2, 2) * 4.0,
    );
    let modes = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
    let x = modes.right_eigenvectors();
    let y = modes.left_eigenvectors();
    close_complex_matrix(
        &(y.transpose() * x),
        &DMatrix::identity(4, 4),
        1e-12,
        "Yᵀ X = I",
    );
    let a = model
        .state_space()
        .unwrap_or_else(|e| panic!("{e}"))
        .a()
        .map(|v| Complex::new(v, 0.0));
    let lambda = DMatrix::from_diagonal(modes.eigenvalues());
    close_complex_matrix(&(x * &lambda * y.transpose()), &a, 1e-12, "A = X Λ Yᵀ");
    let _ = DVector::<f64>::zeros(0);
}
