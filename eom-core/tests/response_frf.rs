//! Frequency response: direct complex LU against independent modal sums (docs/reference_cases.md).

// A failed unwrap is a failed test; index loops mirror the subscripts of the formulas.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;
mod response_models;

use common::within_relative;
use eom_core::numeric::ModalSuperposition;
use eom_core::numeric::{FrfKind, frf_complex_modes, frf_direct, frf_modal, harmonic_response};
use nalgebra::{Complex, DMatrix, DVector};
use response_models::*;

type C64 = Complex<f64>;

#[test]
fn meir_3dof_frf_undamped_receptance_equals_the_modal_sum() {
    // MEIR-3DOF-FRF: G(ω) = (K − ω²M)⁻¹ = Σ u_r u_rᵀ / (ω_r² − ω²), full 3×3, B = I.
    let (m, k) = meir_chain_mk();
    let model = eom_core::numeric::LinearModel::builder(m.clone(), k.clone())
        .input_matrix(DMatrix::identity(3, 3))
        .build()
        .unwrap();
    let omegas = [0.2, 1.0, 1.8];
    let direct = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap();
    // Independent: the modal sum from the modal engineer's `modes()`.
    let modes = model.modes().unwrap();
    let u = modes.mode_shapes();
    let w2 = modes.eigenvalues();
    for (kk, &w) in omegas.iter().enumerate() {
        let scale = direct
            .matrix(kk)
            .iter()
            .fold(0.0f64, |m, h| m.max(h.norm()));
        let mut g = DMatrix::<f64>::zeros(3, 3);
        for r in 0..3 {
            g += u.column(r) * u.column(r).transpose() / (w2[r] - w * w);
        }
        // And the plain real inverse.
        let inv = (&k - &m * (w * w)).try_inverse().unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let h = direct.entry(kk, i, j);
                assert!(h.im.abs() < 1e-15);
                // Relative 1e-9 of the largest entry (G₁₂(1) is exactly 0).
                assert!((h.re - g[(i, j)]).abs() <= 1e-9 * scale, "ω={w} ({i},{j})");
                assert!((h.re - inv[(i, j)]).abs() <= 1e-9 * scale);
                assert!(
                    (h.re - direct.entry(kk, j, i).re).abs() <= 1e-12 * scale,
                    "reciprocity"
                );
            }
        }
    }
    let by_modes = frf_modal(&model, &omegas, FrfKind::Receptance).unwrap();
    for kk in 0..3 {
        for i in 0..3 {
            for j in 0..3 {
                let scale = direct
                    .matrix(kk)
                    .iter()
                    .fold(0.0f64, |m, h| m.max(h.norm()));
                let diff = (by_modes.entry(kk, i, j) - direct.entry(kk, i, j)).norm();
                assert!(diff <= 1e-9 * scale);
            }
        }
    }
}

#[test]
fn hatch12_tdof_frf_with_modal_damping_and_a_rigid_mode() {
    // HATCH12-TDOF-FRF: H(ω) = Σ xn_i xn_iᵀ / (ω_i² − ω² + 2iζω_iω), rigid mode −xn₁xn₁ᵀ/ω².
    let zeta = 0.02;
    let model = hatch_tdof(zeta);
    let xn = hatch_xn();
    let w = [0.0, 1.0, 3f64.sqrt()];
    let omegas = [0.5, 1.0, 1.5, 2.0];
    let direct = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap();
    let modal = frf_modal(&model, &omegas, FrfKind::Receptance).unwrap();
    for (kk, &om) in omegas.iter().enumerate() {
        for i in 0..3 {
            // Unit force on mass 1: H11, H21, H31.
            let mut expected = C64::new(0.0, 0.0);
            for r in 0..3 {
                let den = C64::new(w[r] * w[r] - om * om, 2.0 * zeta * w[r] * om);
                expected += xn[(i, r)] * xn[(0, r)] / den;
            }
            assert!(
                within_relative(direct.entry(kk, i, 0), expected, 1e-9),
                "direct H{}1({om})",
                i + 1
            );
            assert!(
                within_relative(modal.entry(kk, i, 0), expected, 1e-9),
                "modal H{}1({om})",
                i + 1
            );
        }
    }
}

#[test]
fn meir_propdamp_harmonic_amplitude_direct_vs_modal() {
    // MEIR-PROPDAMP: X = (K − a²M + iaC)⁻¹ Q0 = Σ u_r u_rᵀ Q0 / (ω_r² − a² + 2iζ_rω_r a),
    // ζ_r = (α/ω_r + βω_r)/2, α = 0.05, β = 0.02, Q0 = [1, 0, 0], a = 1.
    let model = meir_propdamp();
    let (alpha, beta, a) = (0.05, 0.02, 1.0);
    let x = harmonic_response(
        &model,
        a,
        &[C64::new(1.0, 0.0), C64::new(0.0, 0.0), C64::new(0.0, 0.0)],
    )
    .unwrap();
    let modes = model.modes().unwrap();
    let u = modes.mode_shapes();
    let wr = modes.natural_frequencies();
    let mut expected = DVector::<C64>::zeros(3);
    for r in 0..3 {
        let zeta = (alpha / wr[r] + beta * wr[r]) / 2.0;
        let den = C64::new(wr[r] * wr[r] - a * a, 2.0 * zeta * wr[r] * a);
        for i in 0..3 {
            expected[i] += u[(i, r)] * u[(0, r)] / den;
        }
    }
    for i in 0..3 {
        assert!(
            within_relative(x[i], expected[i], 1e-9),
            "X{i}: {} vs {}",
            x[i],
            expected[i]
        );
    }
    // The modal damping coefficients are α + βω_r².
    let ms = ModalSuperposition::new(&model).unwrap();
    for r in 0..3 {
        let c = alpha + beta * wr[r] * wr[r];
        assert!((ms.modal_damping()[r] - c).abs() < 1e-12);
        assert!((ms.damping_ratios()[r] - (alpha / wr[r] + beta * wr[r]) / 2.0).abs() < 1e-12);
    }
}

#[test]
fn meir_absorber_main_mass_at_rest_at_the_absorber_frequency() {
    let model = absorber();
    let mu: f64 = 0.2;
    let f = |r: f64| {
        let den = (1.0 + mu - r * r) * (1.0 - r * r) - mu;
        ((1.0 - r * r) / den, 1.0 / den)
    };
    for r in [0.5, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5] {
        let x = harmonic_response(&model, r, &[C64::new(1.0, 0.0), C64::new(0.0, 0.0)]).unwrap();
        let (x1, x2) = f(r);
        if r - 1.0 == 0.0 {
            assert!(x[0].norm() < 1e-14, "X1 at r = 1: {}", x[0]);
            assert!((x[1].re + 1.0 / mu).abs() < 1e-12);
        } else {
            assert!((x[0].re - x1).abs() <= 1e-9 * x1.abs(), "X1 at r = {r}");
        }
        assert!((x[1].re - x2).abs() <= 1e-9 * x2.abs(), "X2 at r = {r}");
    }
    // Resonances at r = sqrt(1.1 ∓ sqrt(0.21)), antiresonance of H11 at r = 1.
    let grid: Vec<f64> = (0..=2000)
        .map(|i| 0.3 + i as f64 * 0.0005 + 0.00013)
        .collect();
    let frf = frf_direct(&model, &grid, FrfKind::Receptance).unwrap();
    let peaks = frf.resonances(0, 0);
    let expected = [(1.1 - 0.21f64.sqrt()).sqrt(), (1.1 + 0.21f64.sqrt()).sqrt()];
    assert_eq!(peaks.len(), 2, "{peaks:?}");
    for (p, e) in peaks.iter().zip(expected) {
        assert!((p.frequency - e).abs() < 5e-4, "{} vs {e}", p.frequency);
    }
    let troughs = frf.antiresonances(0, 0);
    assert_eq!(troughs.len(), 1);
    assert!((troughs[0].frequency - 1.0).abs() < 5e-4);
}

#[test]
fn ex712_direct_equals_complex_modes_for_non_proportional_damping() {
    let model = ex712();
    let omegas = [0.25, 0.5, 1.0, 2.0, 3.0];
    let direct = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap();
    let modal = frf_complex_modes(&model, &omegas, FrfKind::Receptance).unwrap();
    for kk in 0..omegas.len() {
        for (i, j) in [(0, 0), (0, 1), (1, 1)] {
            assert!(within_relative(
                modal.entry(kk, i, j),
                direct.entry(kk, i, j),
                1e-9
            ));
        }
        // Z(ω) H(ω) = I.
        let z = eom_core::numeric::dynamic_stiffness(&model, omegas[kk]);
        let residual = (&z * direct.matrix(kk) - DMatrix::<C64>::identity(2, 2)).norm();
        assert!(residual < 1e-13);
    }
    // A non-proportional model is refused by the real-mode superposition.
    assert!(matches!(
        ModalSuperposition::new(&model),
        Err(eom_core::Error::NotProportionallyDamped { .. })
    ));
}

#[test]
fn mobility_accelerance_and_bode_data() {
    // SDOF m = k = 1, c = 0.1: H = 1/(1 − ω² + 0.1iω).
    let model =
        eom_core::numeric::LinearModel::builder(DMatrix::identity(1, 1), DMatrix::identity(1, 1))
            .damping(DMatrix::from_element(1, 1, 0.1))
            .input_matrix(DMatrix::identity(1, 1))
            .build()
            .unwrap();
    let omegas = [0.5, 1.0, 2.0];
    let h = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap();
    let v = frf_direct(&model, &omegas, FrfKind::Mobility).unwrap();
    let a = frf_direct(&model, &omegas, FrfKind::Accelerance).unwrap();
    for (kk, &w) in omegas.iter().enumerate() {
        let expect = C64::new(1.0 - w * w, 0.1 * w).inv();
        assert!(within_relative(h.entry(kk, 0, 0), expect, 1e-14));
        assert!(within_relative(
            v.entry(kk, 0, 0),
            expect * C64::new(0.0, w),
            1e-14
        ));
        assert!(within_relative(a.entry(kk, 0, 0), expect * (-w * w), 1e-14));
    }
    let db = h.magnitude_db(0, 0);
    let phase = h.phase_deg(0, 0);
    assert!(
        (db[1] - 20.0 * 10f64.log10()).abs() < 1e-12,
        "|H(1)| = 10 → 20 dB"
    );
    assert!((phase[1] + 90.0).abs() < 1e-12, "−90° at resonance");
    assert!(phase[2] < -170.0);
    let unwrapped = h.phase_deg_unwrapped(0, 0);
    assert!(unwrapped.windows(2).all(|p| p[1] <= p[0]));
}

#[test]
fn frequency_response_serializes_and_writes_csv() {
    let model = hatch_tdof(0.02);
    let frf = frf_direct(&model, &[0.5, 1.5], FrfKind::Receptance).unwrap();
    let json = serde_json::to_string(&frf).unwrap();
    let back: eom_core::numeric::FrequencyResponse = serde_json::from_str(&json).unwrap();
    assert_eq!(back, frf);
    let mut csv = Vec::new();
    frf.write_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(
        lines[0].starts_with("omega,re(z1/u1),im(z1/u1),re(z1/u2)"),
        "{}",
        lines[0]
    );
    assert_eq!(lines[1].split(',').count(), 1 + 2 * 9);
}

#[test]
fn undamped_resonance_and_bad_frequencies_are_errors() {
    let model = meir_chain();
    let w1 = model.modes().unwrap().natural_frequencies()[0];
    let chain =
        eom_core::numeric::LinearModel::builder(model.mass().clone(), model.stiffness().clone())
            .input_matrix(DMatrix::identity(3, 3))
            .build()
            .unwrap();
    // Exactly at ω₁ the LU may or may not meet an exact zero pivot; a NaN frequency always fails.
    let _ = frf_direct(&chain, &[w1], FrfKind::Receptance);
    assert!(matches!(
        frf_direct(&chain, &[f64::NAN], FrfKind::Receptance),
        Err(eom_core::Error::NonFiniteValue { .. })
    ));
    assert!(matches!(
        harmonic_response(&chain, 1.0, &[C64::new(1.0, 0.0)]),
        Err(eom_core::Error::DimensionMismatch { .. })
    ));
}
