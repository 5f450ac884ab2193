//! Time response: closed-form modal superposition, exact discretization, Dormand–Prince and
//! Newmark against each other and against the closed forms printed in the reference cases.

// A failed unwrap is a failed test; index loops mirror the subscripts of the formulas.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod response_models;

use eom_core::Error;
use eom_core::numeric::{DormandPrince, LinearModel, TimeResponse};
use eom_core::numeric::{
    Hold, Load, ModalStepper, ModalSuperposition, Newmark, NewmarkScheme, simulate_dormand_prince,
    simulate_exact,
};
use nalgebra::{Complex, DMatrix, DVector};
use response_models::*;

const HATCH_TIMES: [f64; 6] = [0.0, 0.5, 1.0, 2.0, 5.0, 10.0];
const HATCH_F: [f64; 3] = [1.0, 0.0, -2.0];
const HATCH_Z0: [f64; 3] = [0.0, -1.0, 1.0];
const HATCH_V0: [f64; 3] = [-1.0, 2.0, -2.0];

fn max_diff(a: &TimeResponse, b: &TimeResponse) -> f64 {
    let mut d = 0.0f64;
    for (x, y) in a
        .displacements
        .iter()
        .zip(&b.displacements)
        .chain(a.velocities.iter().zip(&b.velocities))
    {
        for (p, q) in x.iter().zip(y) {
            d = d.max((p - q).abs());
        }
    }
    d
}

/// Samples a response on a grid at the given times (which must be grid points).
fn at_times(r: &TimeResponse, times: &[f64]) -> TimeResponse {
    let idx: Vec<usize> = times
        .iter()
        .map(|t| r.times.iter().position(|s| (s - t).abs() < 1e-9).unwrap())
        .collect();
    TimeResponse {
        coordinates: r.coordinates.clone(),
        times: times.to_vec(),
        displacements: idx.iter().map(|&k| r.displacements[k].clone()).collect(),
        velocities: idx.iter().map(|&k| r.velocities[k].clone()).collect(),
        modal: None,
    }
}

fn report(
    label: &str,
    closed: &TimeResponse,
    exact: &TimeResponse,
    tight: &TimeResponse,
    ode45: &TimeResponse,
) {
    println!(
        "{label}: closed vs exact {:.1e}, vs DP(1e-13) {:.1e}, vs DP(ode45 defaults) {:.1e}",
        max_diff(closed, exact),
        max_diff(closed, tight),
        max_diff(closed, ode45)
    );
}

fn hatch_three_ways(zeta: f64) -> (TimeResponse, TimeResponse, TimeResponse, TimeResponse) {
    let model = hatch_tdof(zeta);
    let closed = ModalSuperposition::new(&model)
        .unwrap()
        .response(&HATCH_Z0, &HATCH_V0, &[Load::step(HATCH_F)], &HATCH_TIMES)
        .unwrap();
    let exact = simulate_exact(&model, &HATCH_Z0, &HATCH_V0, 0.5, 20, Hold::Zero, |_, u| {
        u.copy_from_slice(&HATCH_F)
    })
    .unwrap();
    let tight = simulate_dormand_prince(
        &model,
        &DormandPrince::new().rtol(1e-13).atol(1e-13),
        &HATCH_Z0,
        &HATCH_V0,
        |_, u| u.copy_from_slice(&HATCH_F),
        0.0,
        &HATCH_TIMES,
    )
    .unwrap();
    let ode45 = simulate_dormand_prince(
        &model,
        &DormandPrince::new(),
        &HATCH_Z0,
        &HATCH_V0,
        |_, u| u.copy_from_slice(&HATCH_F),
        0.0,
        &HATCH_TIMES,
    )
    .unwrap();
    (closed, at_times(&exact, &HATCH_TIMES), tight, ode45)
}

#[test]
fn hatch12_tdof_cf_z0_closed_form_exact_and_integrator_agree() {
    let (closed, exact, tight, ode45) = hatch_three_ways(0.0);
    report("HATCH12-TDOF-CF-Z0", &closed, &exact, &tight, &ode45);
    let (s2, s3, s6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
    for (k, &t) in HATCH_TIMES.iter().enumerate() {
        // The explicit physical closed forms printed in the reference cases.
        let (c1, s1) = (t.cos(), t.sin());
        let (c3, sn3) = ((s3 * t).cos(), (s3 * t).sin());
        let drift = -t * t / 6.0 - t / 3.0;
        let z = [
            drift + 13.0 / 9.0 - 2.0 * c1 + 0.5 * s1 + 5.0 / 9.0 * c3 - 7.0 * s3 / 18.0 * sn3,
            drift + 1.0 / 9.0 - 10.0 / 9.0 * c3 + 7.0 * s3 / 9.0 * sn3,
            drift - 14.0 / 9.0 + 2.0 * c1 - 0.5 * s1 + 5.0 / 9.0 * c3 - 7.0 * s3 / 18.0 * sn3,
        ];
        // Principal coordinates (Hatch's xn signs).
        let zp = [
            -t * t / (2.0 * s3) - t / s3,
            3.0 * s2 / 2.0 - 2.0 * s2 * c1 + s2 / 2.0 * s1,
            -s6 / 18.0 + 5.0 * s6 / 9.0 * c3 - 7.0 * s2 / 6.0 * sn3,
        ];
        let modal = closed.modal.as_ref().unwrap();
        for i in 0..3 {
            assert!(
                (closed.displacements[k][i] - z[i]).abs() < 1e-10,
                "z{} at t = {t}",
                i + 1
            );
            assert!(
                (modal.principal[k][i] - zp[i]).abs() < 1e-10,
                "zp{} at t = {t}",
                i + 1
            );
            let sum: f64 = (0..3).map(|r| modal.per_mode[r][k][i]).sum();
            assert!(
                (sum - z[i]).abs() < 1e-10,
                "per-mode contributions sum to z"
            );
        }
        // Centre of mass: −t²/6 − t/3.
        let com: f64 = closed.displacements[k].iter().sum::<f64>() / 3.0;
        assert!((com - drift).abs() < 1e-10);
    }
    assert!(
        max_diff(&closed, &exact) < 1e-9,
        "closed vs exact: {:e}",
        max_diff(&closed, &exact)
    );
    assert!(
        max_diff(&closed, &tight) < 1e-9,
        "closed vs DP tight: {:e}",
        max_diff(&closed, &tight)
    );
    assert!(
        max_diff(&closed, &ode45) < 2e-2,
        "closed vs ode45 defaults: {:e}",
        max_diff(&closed, &ode45)
    );
}

#[test]
fn hatch12_tdof_z002_damped_modes_three_ways() {
    let zeta = 0.02;
    let (closed, exact, tight, ode45) = hatch_three_ways(zeta);
    report("HATCH12-TDOF-Z002", &closed, &exact, &tight, &ode45);
    // the reference case's damped modal step-plus-IC solution for modes 2 and 3, with the constants of
    // HATCH12-TDOF-LOADS.
    let (s2, s3, s6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
    let fp = [-1.0 / s3, 3.0 / s2, -1.0 / s6];
    let x0 = [0.0, -1.0 / s2, 3.0 / s6];
    let v0 = [-1.0 / s3, 1.0 / s2, -7.0 / s6];
    let w = [0.0, 1.0, s3];
    let modal = closed.modal.as_ref().unwrap();
    for (k, &t) in HATCH_TIMES.iter().enumerate() {
        assert!((modal.principal[k][0] - (fp[0] * t * t / 2.0 + v0[0] * t)).abs() < 1e-10);
        for r in 1..3 {
            let wd = w[r] * (1.0 - zeta * zeta).sqrt();
            let st = fp[r] / (w[r] * w[r]);
            let zp = st
                + (-zeta * w[r] * t).exp()
                    * ((x0[r] - st) * (wd * t).cos()
                        + (v0[r] + zeta * w[r] * (x0[r] - st)) / wd * (wd * t).sin());
            assert!(
                (modal.principal[k][r] - zp).abs() < 1e-10,
                "zp{} at t = {t}",
                r + 1
            );
        }
    }
    // Book-code typo check: driving mode 3 with b1 (= Fp1) instead of b3 changes it for t > 0.
    let r = 2;
    let wd = w[r] * (1.0 - zeta * zeta).sqrt();
    let wrong = |t: f64| {
        let st = fp[0] / (w[r] * w[r]);
        st + (-zeta * w[r] * t).exp()
            * ((x0[r] - st) * (wd * t).cos()
                + (v0[r] + zeta * w[r] * (x0[r] - st)) / wd * (wd * t).sin())
    };
    assert!((wrong(5.0) - modal.principal[4][2]).abs() > 1e-2);
    assert!(
        max_diff(&closed, &exact) < 1e-9,
        "closed vs exact: {:e}",
        max_diff(&closed, &exact)
    );
    assert!(
        max_diff(&closed, &tight) < 1e-9,
        "closed vs DP tight: {:e}",
        max_diff(&closed, &tight)
    );
    assert!(
        max_diff(&closed, &ode45) < 2e-2,
        "closed vs ode45 defaults: {:e}",
        max_diff(&closed, &ode45)
    );
}

#[test]
fn meir_3dof_ic_free_response() {
    let model = meir_chain();
    let times = [0.0, 1.0, 2.5, 5.0, 10.0];
    let ms = ModalSuperposition::new(&model).unwrap();
    let closed = ms
        .response(&[1.0, 2.0, 3.0], &[0.0; 3], &[], &times)
        .unwrap();
    // Slide values (6e-5): q(t) = Σ a_r cos(ω_r t).
    let a = [
        [1.2812261, 2.3841131, 2.7696292],
        [-0.4132024, -0.1049954, 0.1407637],
        [0.1319763, -0.2791176, 0.0896070],
    ];
    let w = [0.3730873, 1.3213245, 2.0285235];
    for (k, &t) in times.iter().enumerate() {
        for i in 0..3 {
            let q: f64 = (0..3).map(|r| a[r][i] * (w[r] * t).cos()).sum();
            assert!(
                (closed.displacements[k][i] - q).abs() < 6e-5,
                "q{} at t = {t}",
                i + 1
            );
        }
    }
    // η(0) = Uᵀ M q(0) = [4.7610112, −0.4705200, −0.3337413] (same signs as the reference).
    let eta0 = &closed.modal.as_ref().unwrap().principal[0];
    for (e, x) in eta0.iter().zip([4.7610112, -0.4705200, -0.3337413]) {
        assert!((e.abs() - f64::abs(x)).abs() < 1e-6);
    }
    // Exact discretization and Dormand–Prince (1e-10 / tight).
    let exact = at_times(
        &simulate_exact(
            &model,
            &[1.0, 2.0, 3.0],
            &[0.0; 3],
            0.5,
            20,
            Hold::Zero,
            |_, _| {},
        )
        .unwrap(),
        &times,
    );
    assert!(max_diff(&closed, &exact) < 1e-10);
    let dp = simulate_dormand_prince(
        &model,
        &DormandPrince::new().rtol(1e-13).atol(1e-14),
        &[1.0, 2.0, 3.0],
        &[0.0; 3],
        |_, _| {},
        0.0,
        &times,
    )
    .unwrap();
    assert!(
        max_diff(&closed, &dp) < 1e-10,
        "{:e}",
        max_diff(&closed, &dp)
    );
    // Section 7.10: q(0) = a u_s excites only mode s.
    let u = ms.mode_shapes().clone();
    let q0: Vec<f64> = u.column(1).iter().map(|v| 0.7 * v).collect();
    let single = ms.response(&q0, &[0.0; 3], &[], &[3.0]).unwrap();
    let m = single.modal.unwrap();
    assert!(m.principal[0][0].abs() < 1e-12 && m.principal[0][2].abs() < 1e-12);
    assert!((m.principal[0][1] - 0.7 * (ms.natural_frequencies()[1] * 3.0).cos()).abs() < 1e-12);
}

/// MEIR-EX712 ramp Q2 = t u(t) − (t − 4) u(t − 4) by the complex modes, computed here from
/// the biorthonormal eigenvectors.
fn ex712_by_complex_modes(model: &LinearModel, t: f64) -> Vec<f64> {
    let modes = model.complex_modes().unwrap();
    let x = modes.right_eigenvectors();
    let y = modes.left_eigenvectors();
    let b = DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.5]).map(|v| Complex::new(v, 0.0));
    let ramp = |l: Complex<f64>, s: f64| ((l * s).exp() - 1.0 - l * s) / (l * l);
    let mut out = DVector::<Complex<f64>>::zeros(4);
    for r in 0..4 {
        let l = modes.eigenvalues()[r];
        let mut g = ramp(l, t);
        if t > 4.0 {
            g -= ramp(l, t - 4.0);
        }
        let yb = (y.column(r).transpose() * &b)[(0, 0)];
        out += x.column(r) * (yb * g);
    }
    out.iter().map(|c| c.re).collect()
}

#[test]
fn meir_ex712_ramp_by_complex_modes_and_matrix_exponential() {
    let model = ex712();
    let times = [
        0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0, 40.0,
    ];
    let q2 = |t: f64| if t < 4.0 { t } else { 4.0 };
    let input = |t: f64, u: &mut [f64]| {
        u[0] = 0.0;
        u[1] = q2(t);
    };
    // FOH is exact for a piecewise-linear input with its kink on the grid.
    let exact = simulate_exact(&model, &[0.0; 2], &[0.0; 2], 0.5, 80, Hold::First, input).unwrap();
    let mut stepper = ModalStepper::new(&model, 0.5, Hold::First).unwrap();
    stepper.set_state(&[0.0; 4]).unwrap();
    let mut modal_states = vec![vec![0.0; 4]];
    for k in 0..80 {
        stepper
            .advance(&[0.0, q2(k as f64 * 0.5)], &[0.0, q2((k + 1) as f64 * 0.5)])
            .unwrap();
        modal_states.push(stepper.physical_state());
    }
    for &t in &times {
        let k = (t / 0.5f64).round() as usize;
        let reference = ex712_by_complex_modes(&model, t);
        let x = exact.state(k);
        for i in 0..4 {
            assert!(
                (x[i] - reference[i]).abs() < 1e-9,
                "x{i} at t = {t}: {} vs {}",
                x[i],
                reference[i]
            );
            assert!(
                (modal_states[k][i] - reference[i]).abs() < 1e-9,
                "modal stepper x{i} at t = {t}"
            );
        }
    }
    // Dormand–Prince at tight tolerance, across the kink (output at 4 s splits nothing, so
    // integrate the two smooth pieces separately).
    let dp = simulate_dormand_prince(
        &model,
        &DormandPrince::new().rtol(1e-12).atol(1e-14),
        &[0.0; 2],
        &[0.0; 2],
        input,
        0.0,
        &[4.0],
    )
    .unwrap();
    let ref4 = ex712_by_complex_modes(&model, 4.0);
    for i in 0..4 {
        assert!((dp.state(0)[i] - ref4[i]).abs() < 1e-9);
    }
    // Settles at K⁻¹ [0, 4]ᵀ = [4, 5].
    let late = ex712_by_complex_modes(&model, 250.0);
    assert!((late[0] - 4.0).abs() < 1e-9 && (late[1] - 5.0).abs() < 1e-9);
    let exact_late =
        simulate_exact(&model, &[0.0; 2], &[0.0; 2], 0.5, 500, Hold::First, input).unwrap();
    let last = exact_late.displacements.last().unwrap();
    assert!(
        (last[0] - 4.0).abs() < 1e-9 && (last[1] - 5.0).abs() < 1e-9,
        "{last:?}"
    );
}

fn sdof(k: f64, c: f64) -> LinearModel {
    LinearModel::builder(DMatrix::identity(1, 1), DMatrix::from_element(1, 1, k))
        .damping(DMatrix::from_element(1, 1, c))
        .input_matrix(DMatrix::identity(1, 1))
        .build()
        .unwrap()
}

#[test]
fn critically_damped_single_mode_matches_its_closed_form() {
    // x'' + 4x' + 4x = F, ω = 2, ζ = 1: x = F/4 + (A + B t) e^{−2t}, A = x0 − F/4, B = v0 + 2A.
    let (x0, v0, f) = (1.0, -3.0, 2.0);
    let model = sdof(4.0, 4.0);
    let times: Vec<f64> = (0..=20).map(|k| k as f64 * 0.25).collect();
    let closed = ModalSuperposition::new(&model)
        .unwrap()
        .response(&[x0], &[v0], &[Load::step([f])], &times)
        .unwrap();
    let exact =
        simulate_exact(&model, &[x0], &[v0], 0.25, 20, Hold::Zero, |_, u| u[0] = f).unwrap();
    assert!((ModalSuperposition::new(&model).unwrap().damping_ratios()[0] - 1.0).abs() < 1e-15);
    for (k, &t) in times.iter().enumerate() {
        let a = x0 - f / 4.0;
        let b = v0 + 2.0 * a;
        let x = f / 4.0 + (a + b * t) * (-2.0 * t).exp();
        let v = (b - 2.0 * (a + b * t)) * (-2.0 * t).exp();
        assert!((closed.displacements[k][0] - x).abs() < 1e-13, "t = {t}");
        assert!((closed.velocities[k][0] - v).abs() < 1e-13);
        assert!((exact.displacements[k][0] - x).abs() < 1e-12);
    }
}

#[test]
fn overdamped_single_mode_matches_its_closed_form() {
    // x'' + 10x' + 4x = 0 (ζ = 2.5): x = A e^{s1 t} + B e^{s2 t}, s = −5 ± √21.
    let (x0, v0) = (0.5, 2.0);
    let model = sdof(4.0, 10.0);
    let (s1, s2) = (-5.0 + 21f64.sqrt(), -5.0 - 21f64.sqrt());
    let a = (v0 - s2 * x0) / (s1 - s2);
    let b = (s1 * x0 - v0) / (s1 - s2);
    let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.5).collect();
    let closed = ModalSuperposition::new(&model)
        .unwrap()
        .response(&[x0], &[v0], &[], &times)
        .unwrap();
    for (k, &t) in times.iter().enumerate() {
        let x = a * (s1 * t).exp() + b * (s2 * t).exp();
        let v = a * s1 * (s1 * t).exp() + b * s2 * (s2 * t).exp();
        assert!((closed.displacements[k][0] - x).abs() < 1e-13, "t = {t}");
        assert!((closed.velocities[k][0] - v).abs() < 1e-13);
    }
    // Ramp on the overdamped mode: particular (F/k)(t − c/k) plus homogeneous, vs DP.
    let ramp = ModalSuperposition::new(&model)
        .unwrap()
        .response(&[0.0], &[0.0], &[Load::ramp([3.0])], &times[1..])
        .unwrap();
    let dp = simulate_dormand_prince(
        &model,
        &DormandPrince::new().rtol(1e-12).atol(1e-14),
        &[0.0],
        &[0.0],
        |t, u| u[0] = 3.0 * t,
        0.0,
        &times[1..],
    )
    .unwrap();
    assert!(max_diff(&ramp, &dp) < 1e-9, "{:e}", max_diff(&ramp, &dp));
}

#[test]
fn harmonic_loads_including_undamped_resonance_and_a_rigid_mode() {
    // x'' + x = cos t from rest: x = t sin t / 2.
    let model = sdof(1.0, 0.0);
    let times = [0.0, 1.0, 3.0, 10.0];
    let r = ModalSuperposition::new(&model)
        .unwrap()
        .response(&[0.0], &[0.0], &[Load::harmonic([1.0], 1.0, 0.0)], &times)
        .unwrap();
    for (k, &t) in times.iter().enumerate() {
        assert!((r.displacements[k][0] - t * t.sin() / 2.0).abs() < 1e-13);
        assert!((r.velocities[k][0] - (t.sin() + t * t.cos()) / 2.0).abs() < 1e-13);
    }
    // Hatch tdof with ζ = 0.02: harmonic + ramp + delayed step, closed form vs DP (rigid mode
    // under a ramp grows as t³).
    let model = hatch_tdof(0.02);
    let loads = [
        Load::harmonic([0.3, 0.0, 0.0], 1.3, 0.4),
        Load::ramp([0.0, 0.1, 0.0]),
        Load::step([0.0, 0.0, -1.0]).starting_at(2.0),
    ];
    let times = [0.0, 1.0, 2.0, 3.5, 7.0];
    let closed = ModalSuperposition::new(&model)
        .unwrap()
        .response(&HATCH_Z0, &HATCH_V0, &loads, &times)
        .unwrap();
    let input = |t: f64, u: &mut [f64]| {
        u[0] = 0.3 * (1.3 * t + 0.4).cos();
        u[1] = 0.1 * t;
        u[2] = if t >= 2.0 { -1.0 } else { 0.0 };
    };
    // The step at t = 2 is a discontinuity: integrate up to it, then restart.
    let solver = DormandPrince::new().rtol(1e-13).atol(1e-14);
    let first = simulate_dormand_prince(
        &model,
        &solver,
        &HATCH_Z0,
        &HATCH_V0,
        |t, u| {
            input(t, u);
            u[2] = 0.0;
        },
        0.0,
        &[0.0, 1.0, 2.0],
    )
    .unwrap();
    let second = simulate_dormand_prince(
        &model,
        &solver,
        &first.displacements[2],
        &first.velocities[2],
        |t, u| input(t, u),
        2.0,
        &[3.5, 7.0],
    )
    .unwrap();
    for k in 0..3 {
        for i in 0..3 {
            assert!((closed.displacements[k][i] - first.displacements[k][i]).abs() < 1e-9);
        }
    }
    for k in 0..2 {
        for i in 0..3 {
            assert!(
                (closed.displacements[k + 3][i] - second.displacements[k][i]).abs() < 1e-9,
                "t = {}",
                times[k + 3]
            );
        }
    }
}

#[test]
fn modal_stepper_equals_dense_exact_discretization() {
    let model = meir_propdamp();
    let input = |t: f64, u: &mut [f64]| {
        u[0] = (0.7 * t).sin();
        u[1] = 0.0;
        u[2] = 0.2 * t;
    };
    for hold in [Hold::Zero, Hold::First] {
        let dense = simulate_exact(
            &model,
            &[1.0, 0.0, -1.0],
            &[0.0, 0.5, 0.0],
            0.1,
            200,
            hold,
            input,
        )
        .unwrap();
        let mut stepper = ModalStepper::new(&model, 0.1, hold).unwrap();
        stepper.set_state(&[1.0, 0.0, -1.0, 0.0, 0.5, 0.0]).unwrap();
        let (mut u0, mut u1) = ([0.0; 3], [0.0; 3]);
        for k in 0..200 {
            input(k as f64 * 0.1, &mut u0);
            input((k + 1) as f64 * 0.1, &mut u1);
            stepper.advance(&u0, &u1).unwrap();
        }
        let x = stepper.physical_state();
        let y = dense.state(200);
        for i in 0..6 {
            assert!((x[i] - y[i]).abs() < 1e-10, "{hold:?} x{i}");
        }
    }
    // ZOH vs FOH differ for a varying input; FOH converges to DP as h → 0.
    let dp = simulate_dormand_prince(
        &model,
        &DormandPrince::new().rtol(1e-12).atol(1e-14),
        &[1.0, 0.0, -1.0],
        &[0.0, 0.5, 0.0],
        input,
        0.0,
        &[20.0],
    )
    .unwrap();
    let foh = simulate_exact(
        &model,
        &[1.0, 0.0, -1.0],
        &[0.0, 0.5, 0.0],
        0.01,
        2000,
        Hold::First,
        input,
    )
    .unwrap();
    assert!((foh.state(2000)[0] - dp.state(0)[0]).abs() < 1e-5);
    // Proportional damping takes the real-mode path, which also steps rigid-body modes
    // (where A is defective and complex modes do not exist).
    let hatch = hatch_tdof(0.02);
    let mut stepper = ModalStepper::new(&hatch, 0.5, Hold::First).unwrap();
    assert!(stepper.uses_real_modes());
    let x0: Vec<f64> = HATCH_Z0.iter().chain(&HATCH_V0).copied().collect();
    stepper.set_state(&x0).unwrap();
    for _ in 0..20 {
        stepper.advance(&HATCH_F, &HATCH_F).unwrap();
    }
    let dense = simulate_exact(
        &hatch,
        &HATCH_Z0,
        &HATCH_V0,
        0.5,
        20,
        Hold::First,
        |_, u| u.copy_from_slice(&HATCH_F),
    )
    .unwrap();
    let x = stepper.physical_state();
    for i in 0..6 {
        assert!((x[i] - dense.state(20)[i]).abs() < 1e-10, "x{i}");
        assert!((stepper.state_component(i).unwrap() - x[i]).abs() < 1e-12);
    }
    assert!(
        !ModalStepper::new(&ex712(), 0.5, Hold::First)
            .unwrap()
            .uses_real_modes()
    );
    // A free-free chain with one damper between masses 1 and 2 (non-proportional) keeps an
    // undamped rigid-body mode: A is defective, and the complex path says so.
    let free = LinearModel::builder(DMatrix::identity(3, 3), hatch.stiffness().clone())
        .damping(DMatrix::from_row_slice(
            3,
            3,
            &[0.1, -0.1, 0.0, -0.1, 0.1, 0.0, 0.0, 0.0, 0.0],
        ))
        .build()
        .unwrap();
    let err = ModalStepper::new(&free, 0.1, Hold::Zero).err();
    assert!(
        matches!(err, Some(Error::DefectiveStateMatrix { .. })),
        "{err:?}"
    );
}

#[test]
fn newmark_average_acceleration_and_hht_converge_at_second_order() {
    let model = meir_propdamp();
    let input = |t: f64, u: &mut [f64]| {
        u[0] = (0.7 * t).sin();
        u[1] = 0.0;
        u[2] = 0.0;
    };
    let reference = simulate_exact(
        &model,
        &[1.0, 2.0, 3.0],
        &[0.0; 3],
        0.01,
        1000,
        Hold::First,
        input,
    )
    .unwrap();
    let qref = reference.displacements[1000].clone();
    for scheme in [
        NewmarkScheme::average_acceleration(),
        NewmarkScheme::hht(-0.1).unwrap(),
    ] {
        let err = |h: f64, steps: usize| {
            let r = Newmark::new(scheme)
                .simulate(&model, &[1.0, 2.0, 3.0], &[0.0; 3], h, steps, input)
                .unwrap();
            let q = r.displacements.last().unwrap();
            q.iter()
                .zip(&qref)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (err(0.1, 100), err(0.05, 200));
        assert!(e1 < 5e-2, "{scheme:?}: {e1}");
        let order = (e1 / e2).log2();
        assert!(
            (1.8..2.3).contains(&order),
            "{scheme:?}: observed order {order}"
        );
    }
    assert!(matches!(
        NewmarkScheme::hht(0.2),
        Err(Error::InvalidArgument { .. })
    ));
    // Average acceleration conserves the energy of an undamped model exactly (to rounding).
    let chain = meir_chain();
    let r = Newmark::default()
        .simulate(&chain, &[1.0, 2.0, 3.0], &[0.0; 3], 0.3, 3000, |_, _| {})
        .unwrap();
    let energy = |k: usize| {
        let q = DVector::from_column_slice(&r.displacements[k]);
        let v = DVector::from_column_slice(&r.velocities[k]);
        0.5 * (v.dot(&(chain.mass() * &v)) + q.dot(&(chain.stiffness() * &q)))
    };
    assert!((energy(3000) - energy(0)).abs() < 1e-10 * energy(0));
}

#[test]
fn dimension_and_grid_errors_are_named() {
    let model = meir_propdamp();
    assert!(matches!(
        simulate_exact(&model, &[1.0], &[0.0; 3], 0.1, 10, Hold::Zero, |_, _| {}),
        Err(Error::DimensionMismatch {
            matrix: "initial displacement",
            ..
        })
    ));
    assert!(matches!(
        simulate_exact(
            &model,
            &[0.0; 3],
            &[0.0; 3],
            -0.1,
            10,
            Hold::Zero,
            |_, _| {}
        ),
        Err(Error::InvalidTimeGrid { .. })
    ));
    let mut stepper = ModalStepper::new(&model, 0.1, Hold::Zero).unwrap();
    assert!(matches!(
        stepper.advance(&[1.0], &[1.0]),
        Err(Error::DimensionMismatch {
            matrix: "input vector u_k",
            ..
        })
    ));
    let ms = ModalSuperposition::new(&model).unwrap();
    assert!(matches!(
        ms.response(&[0.0; 3], &[0.0; 3], &[Load::step([1.0, 2.0])], &[1.0]),
        Err(Error::DimensionMismatch {
            matrix: "load vector",
            ..
        })
    ));
    assert!(matches!(
        ms.response(&[0.0; 3], &[0.0; 3], &[], &[-1.0]),
        Err(Error::InvalidTimeGrid { .. })
    ));
    assert!(matches!(
        Newmark::default().simulate(&model, &[0.0; 3], &[0.0; 3], 0.1, 10, |t, u| u[0] =
            if t > 0.5 { f64::NAN } else { 0.0 }),
        Err(Error::NonFiniteState { .. })
    ));
}

#[test]
fn time_response_serializes_and_writes_csv() {
    let model = hatch_tdof(0.02);
    let r = ModalSuperposition::new(&model)
        .unwrap()
        .response(&HATCH_Z0, &HATCH_V0, &[Load::step(HATCH_F)], &[0.0, 0.5])
        .unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: TimeResponse = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let csv = r.to_csv_string();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(
        lines[0].starts_with("t,z1,z2,z3,dz1,dz2,dz3,eta1,eta2,eta3,z1@mode1"),
        "{}",
        lines[0]
    );
    assert_eq!(lines[1].split(',').count(), 1 + 6 + 3 + 9);
    let row: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    for (a, b) in row[..7].iter().zip([0.0, 0.0, -1.0, 1.0, -1.0, 2.0, -2.0]) {
        assert!((a - b).abs() < 1e-14, "{}", lines[1]);
    }
}

#[test]
fn meir_ex712_peaks_and_the_pulse_reading() {
    let model = ex712();
    // Peaks of q1 and q2 over 0…40 on a 1e-3 grid: exact FOH stepping vs the complex-mode
    // formula evaluated on the same grid.
    let h = 1e-3;
    let steps = 40_000;
    let q2 = |t: f64| if t < 4.0 { t } else { 4.0 };
    let exact = simulate_exact(
        &model,
        &[0.0; 2],
        &[0.0; 2],
        h,
        steps,
        Hold::First,
        |t, u| {
            u[0] = 0.0;
            u[1] = q2(t);
        },
    )
    .unwrap();
    for i in 0..2 {
        let (k_max, q_max) = exact
            .displacements
            .iter()
            .enumerate()
            .map(|(k, q)| (k, q[i]))
            .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        let t_max = k_max as f64 * h;
        // The formula at the exact peak's grid neighbours: the peak is a local maximum there.
        let at = |t: f64| ex712_by_complex_modes(&model, t)[i];
        assert!((at(t_max) - q_max).abs() < 1e-9);
        assert!(at(t_max) >= at(t_max - h) && at(t_max) >= at(t_max + h));
        println!("EX712 peak of q{}: {q_max:.7} at t = {t_max:.3}", i + 1);
    }
    // Alternative reading Q2 = u(t) − u(t − 4): ZOH is exact for a step input held on the grid.
    let pulse = simulate_exact(&model, &[0.0; 2], &[0.0; 2], 0.5, 20, Hold::Zero, |t, u| {
        u[0] = 0.0;
        u[1] = if t < 4.0 { 1.0 } else { 0.0 };
    })
    .unwrap();
    let modes = model.complex_modes().unwrap();
    let b = DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.5]).map(|v| Complex::new(v, 0.0));
    let step = |l: Complex<f64>, s: f64| ((l * s).exp() - 1.0) / l;
    for t in [1.0, 2.0, 4.0, 6.0, 10.0] {
        let mut x = DVector::<Complex<f64>>::zeros(4);
        for r in 0..4 {
            let l = modes.eigenvalues()[r];
            let mut g = step(l, t);
            if t > 4.0 {
                g -= step(l, t - 4.0);
            }
            let yb = (modes.left_eigenvectors().column(r).transpose() * &b)[(0, 0)];
            x += modes.right_eigenvectors().column(r) * (yb * g);
        }
        let k = (t / 0.5f64).round() as usize;
        for i in 0..4 {
            assert!(
                (pulse.state(k)[i] - x[i].re).abs() < 1e-9,
                "pulse x{i} at t = {t}"
            );
        }
    }
}
