//! Nonlinear simulation of derived models (reference case MEIR-DP-LAGRANGE): against an independent
//! fixed-step RK4 of the hand-coded equations, energy conservation, the small-amplitude limit.

mod models;

use eom::{Direction, Event};
use eom::{DormandPrince, Error, Lagrangian, simulate};
use models::*;

const DP: DoublePendulum = DoublePendulum {
    m: 1.0,
    l1: 1.0,
    l2: 1.0,
    g: 9.81,
};

/// the reference case's equations of motion, hand-coded, as ẏ = g(y) with y = [θ1, θ2, θ1', θ2'].
fn hand_rhs(y: [f64; 4], f: f64) -> [f64; 4] {
    let DoublePendulum { m, l1, l2, g } = DP;
    let (s, c) = (y[1] - y[0]).sin_cos();
    let (a11, a12, a22) = (m * l1 * l1, m * l1 * l2 / 2.0 * c, m * l2 * l2 / 3.0);
    let b1 = f * l1 * y[0].cos() - m * g * l1 * y[0].sin() + m * l1 * l2 / 2.0 * y[3] * y[3] * s;
    let b2 =
        f * l2 * y[1].cos() - m * g * l2 / 2.0 * y[1].sin() - m * l2 * l1 / 2.0 * y[2] * y[2] * s;
    let det = a11 * a22 - a12 * a12;
    [
        y[2],
        y[3],
        (b1 * a22 - a12 * b2) / det,
        (a11 * b2 - a12 * b1) / det,
    ]
}

/// Classical RK4 with a fixed step: an integrator independent of the one under test.
fn rk4(mut y: [f64; 4], f: f64, t_end: f64, steps: usize) -> [f64; 4] {
    let h = t_end / steps as f64;
    let add = |a: [f64; 4], b: [f64; 4], s: f64| {
        [
            a[0] + s * b[0],
            a[1] + s * b[1],
            a[2] + s * b[2],
            a[3] + s * b[3],
        ]
    };
    for _ in 0..steps {
        let k1 = hand_rhs(y, f);
        let k2 = hand_rhs(add(y, k1, h / 2.0), f);
        let k3 = hand_rhs(add(y, k2, h / 2.0), f);
        let k4 = hand_rhs(add(y, k3, h), f);
        for i in 0..4 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    y
}

#[test]
fn double_pendulum_swings_wide_like_the_hand_coded_equations() {
    // the reference cases: y0 = [0.8, −0.4, 0, 1], F = 0 and F = 2, y at t = 1 s and 2 s, 1e-6 absolute.
    let tight = DormandPrince::new().rtol(1e-12).atol(1e-12);
    for f in [0.0, 2.0] {
        let sim = simulate(
            &DP,
            &tight,
            &[0.8, -0.4],
            &[0.0, 1.0],
            &[0.0, 1.0, 2.0],
            |_, u| u[0] = f,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for (k, t) in [(1, 1.0), (2, 2.0)] {
            let reference = rk4([0.8, -0.4, 0.0, 1.0], f, t, 40_000);
            let got = [
                sim.coordinates[k][0],
                sim.coordinates[k][1],
                sim.velocities[k][0],
                sim.velocities[k][1],
            ];
            for i in 0..4 {
                assert!(
                    (got[i] - reference[i]).abs() < 1e-6,
                    "F = {f}, t = {t}: {got:?} vs RK4 {reference:?}"
                );
            }
        }
    }
}

#[test]
fn energy_is_conserved_without_force() {
    let tight = DormandPrince::new().rtol(1e-12).atol(1e-12);
    let times: Vec<f64> = (0..=50).map(|k| k as f64 * 0.1).collect();
    let sim = simulate(&DP, &tight, &[0.8, -0.4], &[0.0, 1.0], &times, |_, u| {
        u[0] = 0.0
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(sim.energy_drift() < 1e-9, "drift {}", sim.energy_drift());
    assert!(
        sim.energy[0] > 1.0,
        "a wide swing has energy {}",
        sim.energy[0]
    );
}

#[test]
fn small_amplitude_motion_oscillates_at_the_first_natural_frequency() {
    let lin = DP.linearize().unwrap_or_else(|e| panic!("{e}"));
    let modes = lin.modes().unwrap_or_else(|e| panic!("{e}"));
    let w1 = modes.natural_frequencies()[0];
    let shape = modes.mode_shapes().column(0).into_owned();
    let a = 1e-3 / shape.amax();
    let q0 = [a * shape[0], a * shape[1]];
    let tight = DormandPrince::new().rtol(1e-12).atol(1e-14);
    let mut events = [Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling)];
    let sol = tight
        .solve_with_events(
            |t, y, dy| {
                dy[..2].copy_from_slice(&y[2..]);
                let acc = DP
                    .accelerations(t, &y[..2], &y[2..], &[0.0])
                    .unwrap_or_else(|e| panic!("{e}"));
                dy[2..].copy_from_slice(acc.as_slice());
            },
            0.0,
            &[q0[0], q0[1], 0.0, 0.0],
            12.0,
            &[],
            &mut events,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let crossings: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
    assert!(crossings.len() >= 3, "{crossings:?}");
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let w = 2.0 * std::f64::consts::PI / period;
    assert!(
        ((w - w1) / w1).abs() < 1e-4,
        "nonlinear ω = {w}, linear ω1 = {w1}"
    );
}

#[test]
fn linear_and_nonlinear_responses_converge_as_the_amplitude_shrinks() {
    let lin = DP.linearize().unwrap_or_else(|e| panic!("{e}"));
    let modes = lin.modes().unwrap_or_else(|e| panic!("{e}"));
    let (u, w) = (modes.mode_shapes().clone(), modes.natural_frequencies());
    let tight = DormandPrince::new().rtol(1e-12).atol(1e-15);
    let times: Vec<f64> = (0..=30).map(|k| k as f64 * 0.1).collect();
    let mut previous = f64::INFINITY;
    for amplitude in [0.2, 0.05, 0.0125, 0.003125] {
        let q0 = eom::nalgebra::dvector![amplitude, -0.5 * amplitude];
        // Linear free response: q(t) = Σ u_r (u_rᵀ M q0) cos ω_r t.
        let eta0 = u.transpose() * lin.mass() * &q0;
        let sim = simulate(&DP, &tight, q0.as_slice(), &[0.0, 0.0], &times, |_, x| {
            x[0] = 0.0
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let mut worst: f64 = 0.0;
        for (k, &t) in times.iter().enumerate() {
            let linear = (0..2).fold(eom::nalgebra::DVector::zeros(2), |acc, r| {
                acc + u.column(r) * (eta0[r] * (w[r] * t).cos())
            });
            worst = worst.max((&sim.coordinates[k] - linear).amax() / amplitude);
        }
        // The relative gap shrinks like the amplitude squared (a factor 16 per step here).
        assert!(
            worst < previous / 8.0,
            "amplitude {amplitude}: relative gap {worst}, previous {previous}"
        );
        previous = worst;
    }
    assert!(previous < 1e-3, "{previous}");
}

#[test]
fn five_link_pendulum_derives_simulates_and_conserves_energy() {
    let p = FiveLink {
        m: 0.5,
        l: 0.4,
        g: 9.81,
    };
    let lin = p.linearize().unwrap_or_else(|e| panic!("{e}"));
    let modes = lin.modes().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(modes.len(), 5);
    assert!(modes.is_stable());
    let tight = DormandPrince::new().rtol(1e-11).atol(1e-12);
    let times: Vec<f64> = (0..=20).map(|k| k as f64 * 0.1).collect();
    let sim = simulate(
        &p,
        &tight,
        &[0.5, 0.3, -0.2, 0.4, -0.6],
        &[0.0, 1.0, 0.0, -1.0, 0.5],
        &times,
        |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        sim.energy_drift() < 1e-8 * sim.energy[0].abs().max(1.0),
        "drift {}",
        sim.energy_drift()
    );
}

#[test]
fn a_singular_mass_matrix_during_a_run_is_reported() {
    let p = DegenerateMass {
        m: 1.0,
        j: 0.1,
        k: 0.0,
    };
    // θ starts at π/2 exactly: M(q) is singular at the first evaluation.
    let err = simulate(
        &p,
        &DormandPrince::new(),
        &[0.0, std::f64::consts::FRAC_PI_2],
        &[0.0, 0.0],
        &[0.0, 1.0],
        |_, _| {},
    );
    assert!(
        matches!(&err, Err(Error::SingularMassMatrix { coordinate, .. }) if coordinate == "x"),
        "{err:?}"
    );
    let err = simulate(
        &DP,
        &DormandPrince::new(),
        &[0.0, f64::NAN],
        &[0.0, 0.0],
        &[0.0, 1.0],
        |_, _| {},
    );
    assert!(
        matches!(&err, Err(Error::NonFiniteValue { name, .. }) if name == "coordinate `theta2`"),
        "{err:?}"
    );
}
