//! Regressions of issue 17, "never a silent wrong number": each test is a case that used to
//! return a plausible but wrong number (or panic) and must now be right or a named error.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use eom_core::Error;
use eom_core::numeric::{
    DormandPrince, FrfKind, Hold, LinearModel, Load, ModalSuperposition, Newmark,
    frf_complex_modes, frf_direct, frf_modal, harmonic_response, simulate_exact,
};
use nalgebra::{Complex, DMatrix, dmatrix, dvector};

// ── Rigid-body modes decided by the rounding level, not by a fixed fraction of max ω² ──────

#[test]
fn a_stiff_diagonal_spring_is_not_a_rigid_body_mode() {
    let model = LinearModel::new(DMatrix::identity(2, 2), dmatrix![1.0, 0.0; 0.0, 1e10]).unwrap();
    let modes = model.modes().unwrap();
    assert_eq!(modes.rigid_body_modes(), 0);
    let w = modes.natural_frequencies();
    assert!(
        (w[0] - 1.0).abs() < 1e-15 && (w[1] - 1e5).abs() < 1e-10,
        "{w}"
    );
    // The flexibility exists, and is diag(1, 1e-10).
    let a = model.flexibility().unwrap();
    assert!((a[(0, 0)] - 1.0).abs() < 1e-15 && (a[(1, 1)] - 1e-10).abs() < 1e-25);
}

#[test]
fn a_stiff_link_next_to_a_soft_spring_keeps_its_soft_mode() {
    // Ground —k=1— m₁ —k=1e10— m₂ (unit masses): the pair moves as one on the soft spring,
    // ω₁² = 1/2 to O(1e-10), and vibrates against itself at ω₂² ≈ 2e10.
    let model = LinearModel::builder(
        DMatrix::identity(2, 2),
        dmatrix![1.0 + 1e10, -1e10; -1e10, 1e10],
    )
    .damping(dmatrix![0.01, 0.0; 0.0, 0.0])
    .input_matrix(dmatrix![1.0; 0.0])
    .build()
    .unwrap();
    let modes = model.modes().unwrap();
    assert_eq!(modes.rigid_body_modes(), 0);
    assert!(
        (modes.eigenvalues()[0] - 0.5).abs() < 1e-5,
        "{}",
        modes.eigenvalues()
    );
    // The static response to a unit force is K⁻¹ [1, 0] = [1, 1] (to 1e-10), and the frequency
    // response at ω → 0 tends to it — to the accuracy its reported condition allows: the stiff
    // link makes κ ≈ 4e10, so about six digits.
    let frf = frf_direct(&model, &[1e-6], FrfKind::Receptance).unwrap();
    let kappa = frf.conditions[0];
    assert!(kappa > 1e10 && kappa < 1e11, "κ = {kappa:e}");
    let h = frf.entry(0, 1, 0);
    assert!(
        (h - 1.0).norm() <= 10.0 * kappa * f64::EPSILON,
        "{h} (κ = {kappa:e})"
    );
    // The complex modes exist (no undamped rigid-body mode makes A defective).
    assert!(model.complex_modes().is_ok());
}

#[test]
fn repeated_frequencies_are_judged_against_the_modes_themselves() {
    // ω² = 1 and 1.001 are distinct modes even next to a stiff one at 1e10: modal damping must
    // not rotate them into each other (their shapes would stop being modes).
    let model = LinearModel::builder(
        DMatrix::identity(3, 3),
        DMatrix::from_diagonal(&dvector![1.0, 1.001, 1e10]),
    )
    .damping(dmatrix![0.1, 0.05, 0.0; 0.05, 0.2, 0.0; 0.0, 0.0, 1.0])
    .build()
    .unwrap();
    let modal = model.modal_damping().unwrap();
    let u = modal.modes().mode_shapes();
    let w2 = modal.modes().eigenvalues();
    for r in 0..3 {
        let residual =
            (model.stiffness() * u.column(r) - model.mass() * u.column(r) * w2[r]).amax();
        assert!(
            residual <= 1e-12 * w2[r].max(1.0),
            "mode {r}: ‖K u − ω² M u‖ = {residual:e}"
        );
    }
}

#[test]
fn light_damping_next_to_heavy_damping_is_kept() {
    // C = β K with ω² = 1 and 1e10: c₁ = β = 1e-3 is 1e-10 of c₂ but no rounding; the free
    // decay of mode 1 over 1000 s is e^{−c₁ t / 2} = e^{−1/2}, not 1.
    let k = DMatrix::from_diagonal(&dvector![1.0, 1e10]);
    let model = LinearModel::builder(DMatrix::identity(2, 2), k.clone())
        .damping(&k * 1e-3)
        .build()
        .unwrap();
    let modal = ModalSuperposition::new(&model).unwrap();
    assert!((modal.modal_damping()[0] - 1e-3).abs() < 1e-18);
    let t = 1000.0;
    let r = modal.response(&[1.0, 0.0], &[0.0, 0.0], &[], &[t]).unwrap();
    let (sigma, wd) = (0.5e-3, (1.0 - 0.25e-6f64).sqrt());
    let expected = (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin());
    assert!(
        (r.displacements[0][0] - expected).abs() < 1e-10,
        "{} vs {expected}",
        r.displacements[0][0]
    );
}

// ── The matrix exponential of stiff systems ────────────────────────────────────────────────

#[test]
fn exact_discretization_of_a_stiff_oscillator_follows_the_cosine() {
    // M = 1, K = 1e12 (ω = 1e6), x(0) = 1: x(t) = cos(ω t).
    let model = LinearModel::new(dmatrix![1.0], dmatrix![1e12]).unwrap();
    let r = simulate_exact(&model, &[1.0], &[0.0], 1e-4, 1000, Hold::Zero, |_, _| {}).unwrap();
    let x = r.displacements[1000][0];
    assert!(
        (x - (1e5f64).cos()).abs() < 1e-7,
        "after 1000 steps of 1e-4: {x}"
    );
    let r = simulate_exact(&model, &[1.0], &[0.0], 1.0, 1, Hold::First, |_, _| {}).unwrap();
    let x = r.displacements[1][0];
    assert!((x - (1e6f64).cos()).abs() < 1e-8, "one step of 1 s: {x}");
}

// ── Resonance and NaN loads: a named error, never 1e15 or NaN ──────────────────────────────

#[test]
fn the_frequency_response_exactly_at_an_undamped_resonance_is_an_error() {
    let model = LinearModel::builder(dmatrix![1.0], dmatrix![3.0])
        .input_matrix(dmatrix![1.0])
        .build()
        .unwrap();
    let w = model.modes().unwrap().natural_frequencies()[0];
    for result in [
        frf_direct(&model, &[w], FrfKind::Receptance),
        frf_modal(&model, &[w], FrfKind::Receptance),
    ] {
        assert!(
            matches!(result, Err(Error::InvalidArgument { value, .. }) if value.to_bits() == w.to_bits()),
            "{result:?}"
        );
    }
    let x = harmonic_response(&model, w, &[Complex::new(1.0, 0.0)]);
    assert!(matches!(x, Err(Error::InvalidArgument { .. })), "{x:?}");
    // Also for a 3-DOF chain at its computed first frequency.
    let chain = LinearModel::builder(
        DMatrix::from_diagonal(&dvector![1.0, 1.0, 2.0]),
        dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0],
    )
    .input_matrix(DMatrix::identity(3, 3))
    .build()
    .unwrap();
    let w1 = chain.modes().unwrap().natural_frequencies()[0];
    assert!(matches!(
        frf_direct(&chain, &[0.5, w1], FrfKind::Receptance),
        Err(Error::InvalidArgument { .. })
    ));
    // The complex-mode route of a lightly damped model stays well defined there.
    assert!(
        frf_complex_modes(
            &chain
                .with_modal_damping(&dvector![0.01, 0.01, 0.01])
                .unwrap(),
            &[w1],
            FrfKind::Receptance
        )
        .is_ok()
    );
}

#[test]
fn a_nan_load_is_a_named_error() {
    let model = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
        .input_matrix(dmatrix![1.0])
        .build()
        .unwrap();
    let modal = ModalSuperposition::new(&model).unwrap();
    for load in [
        Load::step([f64::NAN]),
        Load::ramp([f64::INFINITY]),
        Load::harmonic([f64::NAN], 1.0, 0.0),
    ] {
        let r = modal.response(&[0.0], &[0.0], &[load], &[1.0]);
        assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
    }
    let r = modal.response(&[f64::NAN], &[0.0], &[], &[1.0]);
    assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
}

// ── Degenerate sizes: an error or the right answer, never a panic ──────────────────────────

#[test]
fn an_empty_model_is_rejected_by_the_builder() {
    let empty = LinearModel::new(DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
    assert!(
        matches!(empty, Err(Error::InvalidArgument { .. })),
        "{empty:?}"
    );
}

#[test]
fn a_model_without_rigid_body_modes_reduces_to_itself() {
    for n in [1, 2] {
        let model = LinearModel::new(DMatrix::identity(n, n), DMatrix::identity(n, n)).unwrap();
        let reduction = model.rigid_body_reduction().unwrap();
        assert_eq!(reduction.model(), &model);
        assert_eq!(reduction.constraint_matrix(), &DMatrix::identity(n, n));
        assert!(reduction.eliminated_coordinates().is_empty());
    }
    // A model that is all rigid body has nothing left: a named error.
    let free = LinearModel::new(DMatrix::identity(1, 1), DMatrix::zeros(1, 1)).unwrap();
    assert!(matches!(
        free.rigid_body_reduction(),
        Err(Error::InvalidArgument { .. })
    ));
}

// ── Messages that say what is wrong ────────────────────────────────────────────────────────

#[test]
fn integrator_settings_say_what_they_must_be() {
    let run = |solver: DormandPrince| {
        solver
            .solve(|_, y, dy| dy[0] = -y[0], 0.0, &[1.0], 1.0, &[])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    for (message, expected) in [
        (run(DormandPrince::new().rtol(-1.0)), "non-negative"),
        (run(DormandPrince::new().atol(-1.0)), "non-negative"),
        (run(DormandPrince::new().max_step(-1.0)), "positive"),
        (run(DormandPrince::new().first_step(0.0)), "nonzero"),
    ] {
        assert!(message.contains(expected), "{message}");
        assert!(!message.contains("must be finite"), "{message}");
    }
    let message = run(DormandPrince::new().rtol(f64::NAN));
    assert!(message.contains("finite"), "{message}");
    let model = LinearModel::new(dmatrix![1.0], dmatrix![1.0]).unwrap();
    let message = Newmark::default()
        .simulate(&model, &[0.0], &[0.0], -0.1, 3, |_, _| {})
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("positive"), "{message}");
}
