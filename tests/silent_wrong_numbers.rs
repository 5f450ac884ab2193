//! Regressions of issue 17, "never a silent wrong number", through the generated code: the
//! energy `simulate` monitors for a gyroscopic model, and `equilibrium(solve(...))` at a
//! degenerate equilibrium.

use eom::{DormandPrince, Lagrangian, RuntimeModel, lagrangian, simulate};

/// A mass in a plane turning at `w`, seen from the turning frame, on springs k (along x) and
/// 2k (along y): T has Coriolis terms (linear in the velocities) and centrifugal ones (free of
/// them).
#[lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * ((dot(x) - w * y).powi(2) + (dot(y) + w * x).powi(2)),
    potential = k / 2.0 * (x.powi(2) + 2.0 * y.powi(2)),
)]
struct RotatingFrame {
    m: f64,
    w: f64,
    k: f64,
}

const ROTATING_FRAME: &str = "coordinates(x, y), \
    kinetic = m / 2.0 * ((dot(x) - w * y).powi(2) + (dot(y) + w * x).powi(2)), \
    potential = k / 2.0 * (x.powi(2) + 2.0 * y.powi(2))";

#[test]
fn simulate_monitors_the_conserved_jacobi_integral_of_a_rotating_frame() {
    let model = RotatingFrame {
        m: 1.0,
        w: 1.5,
        k: 4.0,
    };
    let times: Vec<f64> = (0..=100).map(|i| 0.1 * f64::from(i)).collect();
    let tight = DormandPrince::new().rtol(1e-11).atol(1e-13);
    let run = simulate(&model, &tight, &[1.0, 0.0], &[0.0, 0.5], &times, |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    // T + V is not conserved along the exact motion; h = T₂ − T₀ + V is, to the tolerance.
    let e0 = run.energy[0];
    let swing = run
        .energy
        .iter()
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    assert!(swing > 0.1, "T + V changes by {swing}");
    assert!(run.energy_drift() < 1e-9, "drift {:e}", run.energy_drift());
    // h by hand at the start: m/2 |q̇|² − m w²/2 |q|² + V.
    let h0 = run.jacobi_integral[0];
    assert!(
        (h0 - (0.125 - 1.125 + 2.0)).abs() <= 4.0 * f64::EPSILON,
        "h = {h0}"
    );
}

#[test]
fn the_generated_jacobi_integral_is_the_runtime_s_to_the_bit() {
    let (m, w, k) = (1.3, 0.7, 2.9);
    let generated = RotatingFrame { m, w, k };
    let runtime = RuntimeModel::new(ROTATING_FRAME, &["m", "w", "k"])
        .and_then(|model| model.nonlinear(&[m, w, k]))
        .unwrap_or_else(|e| panic!("{e}"));
    for (q, dq) in [
        ([0.1, -0.2], [0.3, 0.4]),
        ([-1.5, 0.25], [-0.75, 2.0]),
        ([0.0, 0.0], [1.0, 0.0]),
    ] {
        let a = generated
            .jacobi_integral(&q, &dq)
            .unwrap_or_else(|e| panic!("{e}"));
        let b = runtime
            .jacobi_integral(&q, &dq)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a.to_bits(), b.to_bits(), "{q:?} {dq:?}");
    }
}

/// A quartic well: f = −4k x³ and its scale 4k |x|³ vanish together at x = 0.
#[lagrangian(
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k * x.powi(4),
    equilibrium(solve(x = 1.0)),
)]
struct QuarticWell {
    m: f64,
    k: f64,
}

#[test]
fn a_quartic_well_s_equilibrium_is_solved_and_linearized() {
    let model = QuarticWell { m: 1.0, k: 1.0 };
    let q = model.equilibrium().unwrap_or_else(|e| panic!("{e}"));
    assert!(q[0].abs() <= 1e-11, "x = {}", q[0]);
    // Linearized there: no stiffness (12 k x² at rounding level), one rigid-body mode.
    let linear = model.linearize().unwrap_or_else(|e| panic!("{e}"));
    assert!(linear.stiffness()[(0, 0)].abs() <= 1e-20);
    assert!((linear.mass()[(0, 0)] - 1.0).abs() <= f64::EPSILON);
}
