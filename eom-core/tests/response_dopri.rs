//! Dormand–Prince 5(4): accuracy, SciPy-compatible step counts, dense output, events, errors.

// A failed unwrap is a failed test; index loops mirror the subscripts of the formulas.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use eom_core::Error;
use eom_core::numeric::LinearModel;
use eom_core::numeric::{Direction, DormandPrince, Event, simulate_dormand_prince};
use nalgebra::DMatrix;

/// MEIR-3DOF-EIG chain with Rayleigh damping C = 0.05 M + 0.02 K.
fn damped_chain() -> LinearModel {
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1.0, 2.0]));
    let k = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 3.0, -2.0, 0.0, -2.0, 2.0]);
    let c = &m * 0.05 + &k * 0.02;
    LinearModel::builder(m, k).damping(c).build().unwrap()
}

#[test]
fn takes_scipy_rk45_accepted_steps_on_the_damped_chain() {
    let model = damped_chain();
    let solver = DormandPrince::new().rtol(1e-8).atol(1e-10);
    let form = model.state_space().unwrap().a().clone();
    let sol = solver
        .solve(
            |_t, x, dx| {
                for i in 0..6 {
                    dx[i] = (0..6).map(|j| form[(i, j)] * x[j]).sum();
                }
            },
            0.0,
            &[1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
            10.0,
            &[],
        )
        .unwrap();
    // From SciPy 1.17.1, solve_ivp(method="RK45", rtol=1e-8, atol=1e-10) on this problem
    // (scripts/compare_rk45.py): 194 accepted steps, 1220 right-hand-side evaluations, and
    // this final state.
    let scipy_steps = 194usize;
    let scipy_final = [
        -1.0712233487031246,
        -1.6848452928811841,
        -1.778214492440902,
        0.2782874460007957,
        0.7187590017827522,
        0.2704214282506436,
    ];
    let diff = sol.stats.accepted_steps.abs_diff(scipy_steps) as f64 / scipy_steps as f64;
    assert!(
        diff <= 0.02,
        "accepted {} vs SciPy {scipy_steps}",
        sol.stats.accepted_steps
    );
    for (a, b) in sol.final_state.iter().zip(scipy_final) {
        assert!((a - b).abs() < 1e-10, "{a} vs {b}");
    }
    println!("{:?}", sol.stats);
}

#[test]
fn ode45_defaults_take_scipy_steps_too() {
    let model = damped_chain();
    let sol = simulate_dormand_prince(
        &model,
        &DormandPrince::new(),
        &[1.0, 2.0, 3.0],
        &[0.0; 3],
        |_, _| {},
        0.0,
        &[10.0],
    )
    .unwrap();
    // SciPy 1.17.1 at its (= ode45's) defaults: final q = [-1.0720558956328772, ...].
    let scipy_q = [
        -1.0720558956328772,
        -1.6824777060588039,
        -1.7790397355659244,
    ];
    for (a, b) in sol.displacements[0].iter().zip(scipy_q) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn harmonic_oscillator_at_tight_tolerance_and_dense_output() {
    let times: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
    let sol = DormandPrince::new()
        .rtol(1e-11)
        .atol(1e-13)
        .solve(
            |_t, y, dy| {
                dy[0] = y[1];
                dy[1] = -y[0];
            },
            0.0,
            &[1.0, 0.0],
            10.0,
            &times,
        )
        .unwrap();
    assert_eq!(sol.times, times);
    for (t, y) in sol.times.iter().zip(&sol.states) {
        assert!(
            (y[0] - t.cos()).abs() < 1e-9 && (y[1] + t.sin()).abs() < 1e-9,
            "t = {t}"
        );
    }
    // Dense output at ode45 defaults stays within the solver's accuracy between steps.
    let coarse = DormandPrince::new()
        .solve(
            |_t, y, dy| {
                dy[0] = y[1];
                dy[1] = -y[0];
            },
            0.0,
            &[1.0, 0.0],
            10.0,
            &times,
        )
        .unwrap();
    assert!(coarse.stats.accepted_steps < 40);
    for (t, y) in coarse.times.iter().zip(&coarse.states) {
        assert!((y[0] - t.cos()).abs() < 2e-2, "t = {t}");
    }
}

#[test]
fn integrates_backwards() {
    let sol = DormandPrince::new()
        .rtol(1e-10)
        .atol(1e-12)
        .solve(|_t, y, dy| dy[0] = y[0], 1.0, &[1.0], 0.0, &[0.5, 0.0])
        .unwrap();
    assert!((sol.states[1][0] - (-1.0f64).exp()).abs() < 1e-10);
}

#[test]
fn locates_zero_crossings_and_stops_at_a_terminal_event() {
    let rhs = |_t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = -y[0];
    };
    let mut events = [Event::new(|_t, y| y[0])];
    let sol = DormandPrince::new()
        .rtol(1e-10)
        .atol(1e-12)
        .solve_with_events(rhs, 0.0, &[1.0, 0.0], 10.0, &[], &mut events)
        .unwrap();
    let crossings: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
    let expected: Vec<f64> = (0..3)
        .map(|k| std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI)
        .collect();
    assert_eq!(crossings.len(), 3, "{crossings:?}");
    for (a, b) in crossings.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    // Only rising crossings of y0 (at 3π/2), terminal: the run stops there.
    let mut events = [Event::new(|_t, y| y[0])
        .direction(Direction::Rising)
        .terminal(true)];
    let sol = DormandPrince::new()
        .rtol(1e-10)
        .atol(1e-12)
        .solve_with_events(
            rhs,
            0.0,
            &[1.0, 0.0],
            10.0,
            &[1.0, 4.0, 5.0, 9.0],
            &mut events,
        )
        .unwrap();
    assert_eq!(sol.terminated_by, Some(0));
    assert!((sol.final_time - expected[1]).abs() < 1e-9);
    assert_eq!(
        sol.times,
        vec![1.0, 4.0],
        "outputs after the terminal event are not produced"
    );
    assert!(sol.final_state[0].abs() < 1e-9);
}

#[test]
fn long_runs_hold_only_the_requested_output() {
    let sol = DormandPrince::new()
        .solve(
            |_t, y, dy| {
                dy[0] = y[1];
                dy[1] = -y[0];
            },
            0.0,
            &[1.0, 0.0],
            1e5,
            &[1.0, 5e4, 1e5],
        )
        .unwrap();
    assert!(sol.stats.accepted_steps > 10_000);
    assert_eq!(sol.times.len(), 3);
    assert_eq!(sol.states.len(), 3);
}

#[test]
fn step_size_underflow_is_an_error() {
    // y' = y², y(0) = 1 blows up at t = 1.
    let err = DormandPrince::new()
        .solve(|_t, y, dy| dy[0] = y[0] * y[0], 0.0, &[1.0], 2.0, &[])
        .unwrap_err();
    match err {
        Error::StepSizeUnderflow { t, h } => assert!(t > 0.99 && t < 1.0 && h < 1e-13, "{t} {h}"),
        other => panic!("{other}"),
    }
}

#[test]
fn step_budget_exhausted_is_an_error() {
    let err = DormandPrince::new()
        .max_steps(50)
        .solve(
            |_t, y, dy| {
                dy[0] = y[1];
                dy[1] = -y[0];
            },
            0.0,
            &[1.0, 0.0],
            1e4,
            &[],
        )
        .unwrap_err();
    assert!(
        matches!(err, Error::StepBudgetExhausted { steps: 50, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("budget of 50 steps"));
}

#[test]
fn non_finite_state_is_an_error() {
    let err = DormandPrince::new()
        .solve(
            |t, y, dy| dy[0] = if t > 0.5 { f64::NAN } else { -y[0] },
            0.0,
            &[1.0],
            1.0,
            &[],
        )
        .unwrap_err();
    match err {
        Error::NonFiniteState { t, component } => {
            assert_eq!(component, 0);
            assert!(t > 0.4 && t <= 1.0);
        }
        other => panic!("{other}"),
    }
    let err = DormandPrince::new()
        .solve(|_t, _y, _dy| {}, 0.0, &[f64::NAN], 1.0, &[])
        .unwrap_err();
    assert!(matches!(err, Error::NonFiniteValue { .. }));
}

#[test]
fn mismatched_dimensions_and_bad_grids_are_errors() {
    let model = damped_chain();
    let err = simulate_dormand_prince(
        &model,
        &DormandPrince::new(),
        &[1.0, 2.0],
        &[0.0; 3],
        |_, _| {},
        0.0,
        &[1.0],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::DimensionMismatch {
                matrix: "initial displacement",
                expected: (3, 1),
                found: (2, 1)
            }
        ),
        "{err}"
    );
    let err = DormandPrince::new()
        .atol_per_component(vec![1e-6; 3])
        .solve(|_t, _y, _dy| {}, 0.0, &[1.0, 2.0], 1.0, &[])
        .unwrap_err();
    assert!(matches!(err, Error::DimensionMismatch { .. }));
    let err = DormandPrince::new()
        .solve(|_t, _y, _dy| {}, 0.0, &[1.0], 1.0, &[0.5, 0.2])
        .unwrap_err();
    assert!(matches!(err, Error::InvalidTimeGrid { .. }), "{err}");
    let err = DormandPrince::new()
        .solve(|_t, _y, _dy| {}, 0.0, &[1.0], 1.0, &[2.0])
        .unwrap_err();
    assert!(matches!(err, Error::InvalidTimeGrid { .. }), "{err}");
}
